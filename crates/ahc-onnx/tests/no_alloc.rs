//! `forward_into` with a sized `Scratch` does not allocate (the 50 Hz robot loop).
//!
//! A counting global allocator: the count is per thread, so other tests running at the same
//! time do not disturb it.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ahc_onnx::{Activation, Scratch};
use common::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialized thread local,
// which allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn forward_into_allocates_nothing() {
    for experts in [None, Some(K)] {
        let s = spec(1, experts, Activation::Elu, D, &HIDDEN, A);
        let x = rows(2, &s, 10);
        let mut scratch = Scratch::new(&s);
        let mut action = vec![0.0; A];
        let before = allocations();
        for row in x.chunks_exact(D) {
            s.forward_into(row, &mut scratch, &mut action)
                .expect("valid");
        }
        assert_eq!(
            allocations() - before,
            0,
            "experts {experts:?}: allocations in the loop"
        );
        // The counter works: `forward` allocates its result and scratch.
        let before = allocations();
        let _ = s.forward(&x[..D]);
        assert!(allocations() > before, "the counting allocator saw nothing");
    }
}

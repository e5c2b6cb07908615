//! The runtime on hand-made states: episode start, history, input checks, allocation.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ahc_deploy::{Bundle, PolicyRuntime, RawState, export_bundle};
use ahc_env::EnvConfig;
use ahc_sim::NUM_JOINTS;
use common::{random_student, temp_dir};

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

fn bundle(tag: &str) -> Bundle {
    let dir = temp_dir(tag);
    let b = export_bundle(random_student(3), &EnvConfig::walk(), &dir).expect("export");
    std::fs::remove_dir_all(&dir).expect("clean up");
    b
}

/// Standing in the default pose, slightly perturbed by `k`.
fn state(b: &Bundle, k: f64) -> RawState {
    let q = b.sidecar.default_q();
    RawState {
        base_quat: [1.0, 0.0, 0.0, 0.0],
        base_ang_vel: [0.1 * k, 0.0, -0.2 * k],
        q: std::array::from_fn(|i| q[i] + 0.01 * k * i as f64),
        qd: [0.3 * k; NUM_JOINTS],
    }
}

#[test]
fn first_step_fills_the_history_then_it_shifts() {
    let b = bundle("history");
    let mut rt = PolicyRuntime::new(&b);
    let cmd = [0.5, 0.0, 0.2];
    rt.step(&state(&b, 1.0), cmd).expect("step");
    let row = rt.input_row().to_vec();
    let obs = &row[690..];
    for k in 0..10 {
        assert_eq!(
            &row[k * 69..(k + 1) * 69],
            obs,
            "history slot {k} after the first step"
        );
    }
    // Gravity upright, command scaled (2, 2, 0.25), last action zero.
    assert_eq!(&obs[3..9], &[0.0, 0.0, -1.0, 1.0, 0.0, 0.05]);
    assert!(obs[49..69].iter().all(|&a| a == 0.0));
    let first_action = *rt.action();
    rt.step(&state(&b, 2.0), cmd).expect("step");
    let row2 = rt.input_row();
    assert_eq!(&row2[..9 * 69], &row[69..690], "history shifted by one");
    assert_eq!(
        &row2[9 * 69..690],
        &row2[690..],
        "newest history entry = obs"
    );
    assert_eq!(
        &row2[690 + 49..],
        &first_action[..],
        "last action in the obs"
    );
    // Targets decode the action: default_q + 0.25 a.
    let q0 = b.sidecar.default_q();
    for i in 0..NUM_JOINTS {
        let want = q0[i] + 0.25 * f64::from(rt.action()[i]);
        assert_eq!(rt.targets()[i], want, "joint {i}");
    }
    // A reset starts over: same state -> same first action as a fresh runtime.
    rt.reset();
    rt.step(&state(&b, 1.0), cmd).expect("step");
    assert_eq!(rt.action(), &first_action);
    assert_eq!(rt.steps(), 1);
}

#[test]
fn bad_states_are_named() {
    let b = bundle("bad-input");
    let mut rt = PolicyRuntime::new(&b);
    let mut s = state(&b, 1.0);
    s.q[3] = f64::NAN;
    let e = rt.step(&s, [0.0; 3]).expect_err("NaN").to_string();
    assert_eq!(e, "policy input: q[3] = NaN: must be finite");
    let mut s = state(&b, 1.0);
    s.base_quat = [2.0, 0.0, 0.0, 0.0];
    let e = rt.step(&s, [0.0; 3]).expect_err("norm 2").to_string();
    assert!(e.contains("base_quat (norm) = 2"), "{e}");
    let e = rt
        .step(&state(&b, 1.0), [0.0, f64::INFINITY, 0.0])
        .expect_err("inf")
        .to_string();
    assert!(e.contains("command[1] = inf"), "{e}");
    assert_eq!(rt.steps(), 0, "failed steps do not count");
}

#[test]
fn steps_allocate_nothing() {
    let b = bundle("no-alloc");
    let mut rt = PolicyRuntime::new(&b);
    let states: Vec<RawState> = (0..20).map(|k| state(&b, f64::from(k))).collect();
    let before = ALLOCATIONS.with(Cell::get);
    for s in &states {
        rt.step(s, [0.3, 0.0, 0.0]).expect("step");
    }
    assert_eq!(
        ALLOCATIONS.with(Cell::get) - before,
        0,
        "allocations in 20 steps"
    );
    // The counter works.
    let before = ALLOCATIONS.with(Cell::get);
    let _ = rt.input_row().to_vec();
    assert!(ALLOCATIONS.with(Cell::get) > before);
}

//! Ctrl-C and `kill` on a deployment: SIGINT and SIGTERM switch the robot to damping and end the
//! loops (a few damping commands are still published, see [`crate::run`]) instead of killing
//! the process with the motors holding their last targets.
//!
//! The handler only stores to an atomic flag (async-signal-safe); a watcher thread turns the
//! flag into [`Control::stop`] and [`Control::shutdown`]. A second signal while the first is
//! being handled exits at once (status 130).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use crate::runner::Control;

const SIGINT: i32 = 2;
const SIGTERM: i32 = 15;

/// Signals received since [`stop_on_signals`] was called.
static RECEIVED: AtomicUsize = AtomicUsize::new(0);

unsafe extern "C" {
    /// POSIX `signal(2)` from the C library (handlers as addresses).
    fn signal(signum: i32, handler: usize) -> usize;
    fn _exit(status: i32) -> !;
}

extern "C" fn on_signal(_signum: i32) {
    if RECEIVED.fetch_add(1, Ordering::SeqCst) >= 1 {
        // SAFETY: `_exit` is async-signal-safe.
        unsafe { _exit(130) }
    }
}

/// Installs the SIGINT and SIGTERM handlers and a watcher that stops `control` on the first
/// signal.
pub fn stop_on_signals(control: Control) {
    for s in [SIGINT, SIGTERM] {
        // SAFETY: the handler is an `extern "C"` function that only touches an atomic (and
        // calls `_exit` on a second signal), which is async-signal-safe.
        unsafe {
            signal(s, on_signal as *const () as usize);
        }
    }
    std::thread::spawn(move || {
        loop {
            if RECEIVED.load(Ordering::SeqCst) > 0 {
                eprintln!("[ahc-g1] signal received: damping, then shutting down");
                control.stop();
                control.shutdown();
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    });
}

/// Signals received since start (0 until Ctrl-C or `kill`).
pub fn signals_received() -> usize {
    RECEIVED.load(Ordering::SeqCst)
}

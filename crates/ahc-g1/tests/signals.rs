//! SIGINT on a deployment: the watcher installed by `stop_on_signals` stops and shuts down the
//! `Control` (damping, then the loops end) instead of the process dying.

use std::time::{Duration, Instant};

unsafe extern "C" {
    fn raise(sig: i32) -> i32;
}

#[test]
fn sigint_requests_damping_and_shutdown() {
    let control = ahc_g1::Control::new();
    ahc_g1::stop_on_signals(control.clone());
    assert_eq!(ahc_g1::signals::signals_received(), 0);
    assert!(!control.is_shutdown_requested());
    // SAFETY: raising SIGINT in this process; the handler installed above catches it.
    assert_eq!(unsafe { raise(2) }, 0);
    let t0 = Instant::now();
    while !control.is_shutdown_requested() {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "no shutdown within 2 s"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(ahc_g1::signals::signals_received(), 1);
    assert!(control.is_stop_requested(), "damping was requested too");
}

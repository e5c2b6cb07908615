//! MuJoCo's messages go to stderr (prefixed `mujoco:`) instead of a `MUJOCO_LOG.TXT` in the
//! working folder. Instability warnings are also handled as divergences (see `divergence.rs`).

use mujoco_rs::prelude::*;

fn to_stderr(message: &MjLogMessage) {
    // Info and debug messages (compile times and the like) are noise on a terminal.
    if matches!(
        message.level(),
        MjtLogLevel::mjLOG_WARNING | MjtLogLevel::mjLOG_ERROR
    ) {
        eprintln!("mujoco: {:?}: {}", message.level(), message.subject());
    }
}

/// Routes MuJoCo's log to stderr.
///
/// # Safety
/// No other thread may use MuJoCo while this runs: call it first thing in `main`.
pub unsafe fn route_to_stderr() {
    // SAFETY: forwarded to the caller.
    unsafe { set_log_handler(to_stderr) };
}

//! Timestamped lines on stderr: every mode transition, every rejected LowState (the first
//! [`REJECT_LOG_FULL`] in full, then one line per [`REJECT_LOG_EVERY`] with the count).

/// Rejections logged one by one before throttling.
pub const REJECT_LOG_FULL: u64 = 20;
/// After that, one line per this many rejections.
pub const REJECT_LOG_EVERY: u64 = 500;

/// Writes `[ahc-g1 t=12.3456s] msg` to stderr; `t` is the runtime's clock [s].
pub fn log(t: f64, msg: &str) {
    eprintln!("[ahc-g1 t={t:.4}s] {msg}");
}

/// Whether the `n`-th rejection (1-based) gets a line.
pub fn log_rejection(n: u64) -> bool {
    n <= REJECT_LOG_FULL || n.is_multiple_of(REJECT_LOG_EVERY)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejections_are_throttled_after_the_first_ones() {
        let logged: Vec<u64> = (1..=1000).filter(|&n| log_rejection(n)).collect();
        assert_eq!(logged.len(), 20 + 2);
        assert_eq!(logged[20..], [500, 1000]);
    }
}

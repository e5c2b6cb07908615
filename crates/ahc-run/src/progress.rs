//! A one-line progress report on stderr: `label  it/total  rate  ETA`, redrawn in place on a
//! terminal and printed every `every` iterations otherwise (CI logs stay readable).

use std::io::{IsTerminal, Write};
use std::time::Instant;

pub struct Progress {
    label: String,
    total: u64,
    start: Instant,
    start_iteration: u64,
    tty: bool,
    every: u64,
}

impl Progress {
    /// Counts from `start_iteration` (a resumed run) to `total`.
    pub fn new(label: &str, start_iteration: u64, total: u64) -> Self {
        let tty = std::io::stderr().is_terminal();
        Self {
            label: label.into(),
            total,
            start: Instant::now(),
            start_iteration,
            tty,
            every: (total / 20).max(1),
        }
    }

    /// Seconds per iteration so far and the estimated seconds left.
    pub fn eta(&self, iteration: u64) -> (f64, f64) {
        let done = iteration.saturating_sub(self.start_iteration).max(1) as f64;
        let per = self.start.elapsed().as_secs_f64() / done;
        (per, per * self.total.saturating_sub(iteration) as f64)
    }

    /// Reports `iteration` (1-based count of finished iterations) with a short status text.
    pub fn update(&self, iteration: u64, status: &str) {
        if !self.tty && !iteration.is_multiple_of(self.every) && iteration != self.total {
            return;
        }
        let (per, left) = self.eta(iteration);
        let line = format!(
            "{} {iteration}/{} [{:.2} s/it, ETA {}] {status}",
            self.label,
            self.total,
            per,
            fmt_duration(left)
        );
        let mut err = std::io::stderr();
        if self.tty {
            let _ = write!(err, "\r\x1b[2K{line}");
            if iteration == self.total {
                let _ = writeln!(err);
            }
        } else {
            let _ = writeln!(err, "{line}");
        }
    }
}

/// `1h02m`, `3m05s`, `12s`.
pub fn fmt_duration(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(fmt_duration(12.4), "12s");
        assert_eq!(fmt_duration(185.0), "3m05s");
        assert_eq!(fmt_duration(3720.0), "1h02m");
    }
}

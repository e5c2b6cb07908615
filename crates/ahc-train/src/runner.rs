//! The one training loop of every stage (teacher PPO, distillation, fine-tuning), the way
//! rsl_rl's runner takes an algorithm: the stage builds its envs and networks, restores a
//! checkpoint when resuming (`run_setup`), and hands itself to [`run`] as an [`Algorithm`];
//! the loop here does the rest for all of them: the iteration count, metrics.csv rows,
//! progress lines, the checkpoint cadence and the wall-time budget.

use crate::error::Result;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use ahc_run::metrics::Metrics;
use ahc_run::progress::Progress;

/// What one iteration reports to the loop.
#[derive(Clone, Debug, Default)]
pub struct Iteration {
    /// The metrics.csv row (column name -> value; NaN where a value does not exist this
    /// iteration). Ignored on a worker that does not log ([`run`]'s `log` is `None`).
    pub row: BTreeMap<String, f64>,
    /// The progress line's status text.
    pub status: String,
}

/// A training stage as the loop drives it.
pub trait Algorithm {
    /// Runs iteration `it` (0-based): collect, update, and the metrics of it.
    fn iteration(&mut self, it: u64) -> Result<Iteration>;
    /// Saves the checkpoint of the run after `iterations_done` iterations.
    fn save(&mut self, iterations_done: u64) -> Result<()>;
    /// Whether the run stops now, given whether this worker is past the wall-time budget.
    /// Several workers (fine-tuning) must agree, so they stop at the same iteration.
    fn stop(&mut self, late: bool) -> Result<bool> {
        Ok(late)
    }
}

/// Which iterations to run and when to checkpoint.
#[derive(Clone, Copy, Debug)]
pub struct Schedule {
    /// The first iteration to run: 0, or the iteration of the checkpoint resumed from.
    pub start: u64,
    /// The run's total iteration count: the loop ends after iteration `iterations - 1`.
    pub iterations: u64,
    /// A checkpoint after every this many iterations (>= 1), and after the last one.
    pub checkpoint_every: u64,
    /// Stop, with a checkpoint, after the first iteration that ends more than this many seconds
    /// after `started`.
    pub max_seconds: Option<f64>,
    /// When the run's wall time began (the stage's set-up counts against the budget).
    pub started: Instant,
}

/// Runs `alg` over `schedule`; `log` is `Some((run directory, progress label))` on the worker
/// that writes metrics.csv and the progress lines. Returns the number of iterations done.
pub fn run(
    alg: &mut dyn Algorithm,
    schedule: &Schedule,
    log: Option<(&Path, &str)>,
) -> Result<u64> {
    let mut log = match log {
        Some((dir, label)) => Some((
            Metrics::open(dir, schedule.start)?,
            Progress::new(label, schedule.start, schedule.iterations),
        )),
        None => None,
    };
    let mut done = schedule.start;
    for it in schedule.start..schedule.iterations {
        let out = alg.iteration(it)?;
        if let Some((metrics, progress)) = log.as_mut() {
            metrics.log(it, &out.row)?;
            progress.update(it + 1, &out.status);
        }
        done = it + 1;
        let late = schedule
            .max_seconds
            .is_some_and(|s| schedule.started.elapsed().as_secs_f64() > s);
        let stop = alg.stop(late)?;
        if done.is_multiple_of(schedule.checkpoint_every) || done == schedule.iterations || stop {
            alg.save(done)?;
        }
        if stop {
            break;
        }
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records what the loop asked of it.
    #[derive(Default)]
    struct Probe {
        ran: Vec<u64>,
        saved: Vec<u64>,
        stop_after: Option<u64>,
    }

    impl Algorithm for Probe {
        fn iteration(&mut self, it: u64) -> Result<Iteration> {
            self.ran.push(it);
            Ok(Iteration {
                row: BTreeMap::from([("x".to_string(), it as f64)]),
                status: format!("it {it}"),
            })
        }
        fn save(&mut self, done: u64) -> Result<()> {
            self.saved.push(done);
            Ok(())
        }
        fn stop(&mut self, _late: bool) -> Result<bool> {
            Ok(self.stop_after.is_some_and(|n| self.ran.len() as u64 >= n))
        }
    }

    fn schedule(start: u64, iterations: u64, every: u64) -> Schedule {
        Schedule {
            start,
            iterations,
            checkpoint_every: every,
            max_seconds: None,
            started: Instant::now(),
        }
    }

    #[test]
    fn checkpoints_fall_on_the_cadence_and_the_last_iteration() {
        let mut p = Probe::default();
        let done = run(&mut p, &schedule(2, 9, 3), None).unwrap();
        assert_eq!(done, 9);
        assert_eq!(p.ran, (2..9).collect::<Vec<_>>());
        assert_eq!(p.saved, [3, 6, 9]);
    }

    #[test]
    fn a_stop_saves_where_it_stops() {
        let mut p = Probe {
            stop_after: Some(2),
            ..Probe::default()
        };
        assert_eq!(run(&mut p, &schedule(0, 100, 10), None).unwrap(), 2);
        assert_eq!(p.saved, [2]);
    }

    #[test]
    fn a_spent_budget_stops_after_one_iteration_with_a_checkpoint() {
        struct Late(Probe);
        impl Algorithm for Late {
            fn iteration(&mut self, it: u64) -> Result<Iteration> {
                self.0.iteration(it)
            }
            fn save(&mut self, done: u64) -> Result<()> {
                self.0.save(done)
            }
        }
        let mut p = Late(Probe::default());
        let s = Schedule {
            max_seconds: Some(0.0),
            ..schedule(5, 100, 50)
        };
        assert_eq!(run(&mut p, &s, None).unwrap(), 6);
        assert_eq!(p.0.saved, [6]);
    }

    #[test]
    fn the_logging_worker_writes_one_row_per_iteration() {
        let dir = std::env::temp_dir().join(format!("ahc-runner-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = Probe::default();
        run(&mut p, &schedule(0, 4, 2), Some((&dir, "probe"))).unwrap();
        let cols = ahc_run::metrics::read_csv(&dir.join("metrics.csv")).unwrap();
        assert_eq!(cols["iteration"], [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(cols["x"], [0.0, 1.0, 2.0, 3.0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

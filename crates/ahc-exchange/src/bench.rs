//! Timing of the fine-tuning exchange pattern: every rank gathers a gradient of `floats`
//! `f32` to rank 0, then rank 0 broadcasts a parameter vector of the same length.

use std::time::{Duration, Instant};

use crate::error::{ExchangeError, Op};
use crate::exchange::Exchange;
use crate::thread_group::ThreadGroup;

/// Mean wall time of one gather + broadcast round trip of `floats` (at least 1) `f32` over
/// `reps` repetitions (at least 1), after one untimed warm-up round and a barrier. Every rank
/// of the group must call it with the same arguments; each returns its own measurement (rank
/// 0's is the one to report: it waits for every gradient). Every round is checked, else
/// [`ExchangeError::WrongData`] (a fast exchange that loses data is no result): rank 0 must
/// gather each rank's own vector in rank order (compared whole in the warm-up round, by length,
/// first and last value in the timed ones, so the check adds no copy to the timing), and every
/// rank must receive rank 0's parameters.
pub fn bench_roundtrip(
    ex: &mut dyn Exchange,
    floats: usize,
    reps: usize,
) -> Result<Duration, ExchangeError> {
    let (reps, floats) = (reps.max(1), floats.max(1));
    let gradient: Vec<f32> = (0..floats).map(|i| gradient_at(ex.rank(), i)).collect();
    let mut params = vec![0.5f32; floats];
    roundtrip(ex, &gradient, &mut params, 0)?;
    ex.barrier()?;
    let start = Instant::now();
    for round in 1..=reps {
        roundtrip(ex, &gradient, &mut params, round)?;
    }
    Ok(start.elapsed().div_f64(reps as f64))
}

/// Element `i` of rank `rank`'s gradient: distinct per rank and along the vector.
fn gradient_at(rank: usize, i: usize) -> f32 {
    (i % 997) as f32 * 1e-3 + rank as f32
}

/// One gather + broadcast; round 0 (the warm-up) compares every gathered value.
fn roundtrip(
    ex: &mut dyn Exchange,
    gradient: &[f32],
    params: &mut [f32],
    round: usize,
) -> Result<(), ExchangeError> {
    let rank = ex.rank();
    let wrong = |op, detail: String| ExchangeError::WrongData { op, rank, detail };
    let gathered = ex.gather(gradient)?;
    if let Some(all) = &gathered {
        if all.len() != ex.size() {
            return Err(wrong(
                Op::Gather,
                format!("{} vectors from {} ranks", all.len(), ex.size()),
            ));
        }
        let n = gradient.len();
        for (r, g) in all.iter().enumerate() {
            let fits = |i: usize| g[i] == gradient_at(r, i);
            let ok = g.len() == n
                && if round == 0 {
                    (0..n).all(fits)
                } else {
                    fits(0) && fits(n - 1)
                };
            if !ok {
                return Err(wrong(
                    Op::Gather,
                    format!("rank {r}'s vector, round {round}"),
                ));
            }
        }
        // Rank 0 "steps": the new parameters carry data that came through the gather and
        // the round.
        params[0] = all.last().map_or(0.0, |g| g[0]) + round as f32;
    }
    ex.broadcast(params)?;
    let want = (ex.size() - 1) as f32 + round as f32;
    let last = params[params.len() - 1];
    if params[0] != want || (params.len() > 1 && last != 0.5) {
        return Err(wrong(
            Op::Broadcast,
            format!(
                "round {round}: parameters start {} and end {}, expected {want} and 0.5",
                params[0], last
            ),
        ));
    }
    Ok(())
}

/// [`bench_roundtrip`] over a [`ThreadGroup`] of `n` threads (at least 1); rank 0's figure.
pub fn bench_thread_group(n: usize, floats: usize, reps: usize) -> Result<Duration, ExchangeError> {
    let endpoints = ThreadGroup::new(n.max(1));
    let results: Vec<Result<Duration, ExchangeError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = endpoints
            .into_iter()
            .map(|mut ex| scope.spawn(move || bench_roundtrip(&mut ex, floats, reps)))
            .collect();
        handles
            .into_iter()
            .enumerate()
            .map(|(rank, h)| {
                h.join().unwrap_or_else(|panic| {
                    Err(ExchangeError::WorkerPanicked {
                        rank,
                        message: panic_message(&*panic),
                    })
                })
            })
            .collect()
    });
    let mut rank0 = None;
    for (rank, r) in results.into_iter().enumerate() {
        let d = r?;
        if rank == 0 {
            rank0 = Some(d);
        }
    }
    Ok(rank0.unwrap_or_default())
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Local;

    #[test]
    fn bench_checks_every_round_and_measures_a_time_on_every_transport() {
        let local = bench_roundtrip(&mut Local, 10_000, 3).unwrap();
        assert!(local > Duration::ZERO);
        for n in [2, 3] {
            let threads = bench_thread_group(n, 10_000, 3).unwrap();
            assert!(threads > Duration::ZERO && threads < Duration::from_secs(5));
        }
        assert!(bench_thread_group(2, 1, 1).is_ok(), "a single float");
    }

    /// A transport whose broadcast drops the data (its buffers keep what they held).
    struct DroppingBroadcast(Local);

    impl Exchange for DroppingBroadcast {
        fn rank(&self) -> usize {
            0
        }
        fn size(&self) -> usize {
            1
        }
        fn gather(&mut self, local: &[f32]) -> Result<Option<Vec<Vec<f32>>>, ExchangeError> {
            self.0.gather(local)
        }
        fn broadcast(&mut self, buf: &mut [f32]) -> Result<(), ExchangeError> {
            buf.fill(0.0);
            Ok(())
        }
        fn all_reduce_sum(&mut self, buf: &mut [f64]) -> Result<(), ExchangeError> {
            self.0.all_reduce_sum(buf)
        }
        fn gather_f64(&mut self, local: &[f64]) -> Result<Option<Vec<Vec<f64>>>, ExchangeError> {
            self.0.gather_f64(local)
        }
        fn barrier(&mut self) -> Result<(), ExchangeError> {
            self.0.barrier()
        }
    }

    #[test]
    fn a_transport_that_loses_data_is_an_error_not_a_time() {
        let err = bench_roundtrip(&mut DroppingBroadcast(Local), 100, 2).unwrap_err();
        assert!(
            matches!(
                err,
                ExchangeError::WrongData {
                    op: Op::Broadcast,
                    rank: 0,
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("round 0"), "{err}");
    }
}

//! Timing of the fine-tuning exchange pattern: every rank gathers a gradient of `floats`
//! `f32` to rank 0, then rank 0 broadcasts a parameter vector of the same length.

use std::time::{Duration, Instant};

use crate::error::ExchangeError;
use crate::exchange::Exchange;
use crate::thread_group::ThreadGroup;

/// Mean wall time of one gather + broadcast round trip of `floats` `f32` over `reps`
/// repetitions (at least 1), after one untimed warm-up round and a barrier. Every rank of the
/// group must call it with the same arguments; each returns its own measurement (rank 0's is
/// the one to report: it waits for every gradient).
pub fn bench_roundtrip(
    ex: &mut dyn Exchange,
    floats: usize,
    reps: usize,
) -> Result<Duration, ExchangeError> {
    let reps = reps.max(1);
    let rank = ex.rank() as f32;
    let gradient: Vec<f32> = (0..floats)
        .map(|i| (i % 997) as f32 * 1e-3 + rank)
        .collect();
    let mut params = vec![0.5f32; floats];
    roundtrip(ex, &gradient, &mut params)?;
    ex.barrier()?;
    let start = Instant::now();
    for _ in 0..reps {
        roundtrip(ex, &gradient, &mut params)?;
    }
    Ok(start.elapsed().div_f64(reps as f64))
}

fn roundtrip(
    ex: &mut dyn Exchange,
    gradient: &[f32],
    params: &mut [f32],
) -> Result<(), ExchangeError> {
    let gathered = ex.gather(gradient)?;
    if let Some(last) = gathered.as_ref().and_then(|g| g.last()) {
        // Rank 0 "steps": the new parameters carry data that came through the gather.
        params[0] = last.first().copied().unwrap_or(0.0);
    }
    ex.broadcast(params)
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
    fn bench_measures_a_positive_time_on_every_transport() {
        let local = bench_roundtrip(&mut Local, 10_000, 3).unwrap();
        assert!(local > Duration::ZERO);
        let threads = bench_thread_group(2, 10_000, 3).unwrap();
        assert!(threads > Duration::ZERO && threads < Duration::from_secs(5));
    }
}

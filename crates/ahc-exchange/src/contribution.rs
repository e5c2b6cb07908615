//! One round of a thread group: what each rank hands in (`Contribution`), how the last rank
//! to arrive combines them (`combine`, which checks that all ranks called the same operation
//! with the same length), and what each rank takes back (`Outcome::take_for`).
//!
//! Shapes: every vector is `[len]` with the same `len` on all `n` ranks; gathers come back as
//! `[n][len]` in rank order. Sums add in rank order (rank 0 + rank 1 + ...), so a group's
//! result is the same on every run.

use std::sync::Arc;

use crate::error::{ExchangeError, Op};

/// What one rank hands in for one round.
pub(crate) enum Contribution {
    Gather(Vec<f32>),
    /// Rank 0 hands in its data; the others only their buffer's length.
    Broadcast {
        len: usize,
        data: Option<Vec<f32>>,
    },
    AllReduceSum(Vec<f64>),
    GatherF64(Vec<f64>),
    Barrier,
}

impl Contribution {
    fn op(&self) -> Op {
        match self {
            Contribution::Gather(_) => Op::Gather,
            Contribution::Broadcast { .. } => Op::Broadcast,
            Contribution::AllReduceSum(_) => Op::AllReduceSum,
            Contribution::GatherF64(_) => Op::GatherF64,
            Contribution::Barrier => Op::Barrier,
        }
    }

    fn len(&self) -> usize {
        match self {
            Contribution::Gather(v) => v.len(),
            Contribution::Broadcast { len, .. } => *len,
            Contribution::AllReduceSum(v) => v.len(),
            Contribution::GatherF64(v) => v.len(),
            Contribution::Barrier => 0,
        }
    }
}

/// The result of a completed round, kept until every rank has taken its part.
pub(crate) enum Outcome {
    /// Rank 0 takes the vectors (once).
    Gathered(Option<Vec<Vec<f32>>>),
    GatheredF64(Option<Vec<Vec<f64>>>),
    /// Rank 0's data, copied by the other ranks.
    Broadcast(Arc<Vec<f32>>),
    Summed(Arc<Vec<f64>>),
    Done,
    Failed(ExchangeError),
}

/// What one rank gets back from a round.
pub(crate) enum Received {
    Gathered(Option<Vec<Vec<f32>>>),
    GatheredF64(Option<Vec<Vec<f64>>>),
    Values(Arc<Vec<f32>>),
    Sums(Arc<Vec<f64>>),
    Nothing,
}

impl Outcome {
    /// This rank's part: the gathered vectors for rank 0 (None for the others), a shared
    /// handle on broadcast or summed data, or the round's error.
    pub(crate) fn take_for(&mut self, rank: usize) -> Result<Received, ExchangeError> {
        match self {
            Outcome::Gathered(v) => Ok(Received::Gathered(if rank == 0 { v.take() } else { None })),
            Outcome::GatheredF64(v) => Ok(Received::GatheredF64(if rank == 0 {
                v.take()
            } else {
                None
            })),
            Outcome::Broadcast(v) => Ok(Received::Values(Arc::clone(v))),
            Outcome::Summed(v) => Ok(Received::Sums(Arc::clone(v))),
            Outcome::Done => Ok(Received::Nothing),
            Outcome::Failed(e) => Err(e.clone()),
        }
    }
}

/// Combines the contributions of all ranks (index = rank) into the round's outcome.
pub(crate) fn combine(contributions: Vec<Contribution>) -> Outcome {
    let ops: Vec<Op> = contributions.iter().map(Contribution::op).collect();
    if ops.iter().any(|&op| op != ops[0]) {
        return Outcome::Failed(ExchangeError::OpMismatch { ops });
    }
    let op = ops[0];
    let lengths: Vec<usize> = contributions.iter().map(Contribution::len).collect();
    if lengths.iter().any(|&len| len != lengths[0]) {
        return Outcome::Failed(ExchangeError::LengthMismatch { op, lengths });
    }
    match op {
        Op::Gather => Outcome::Gathered(Some(
            contributions
                .into_iter()
                .filter_map(|c| match c {
                    Contribution::Gather(v) => Some(v),
                    _ => None,
                })
                .collect(),
        )),
        Op::GatherF64 => Outcome::GatheredF64(Some(
            contributions
                .into_iter()
                .filter_map(|c| match c {
                    Contribution::GatherF64(v) => Some(v),
                    _ => None,
                })
                .collect(),
        )),
        Op::Broadcast => match contributions.into_iter().next() {
            Some(Contribution::Broadcast {
                data: Some(data), ..
            }) => Outcome::Broadcast(Arc::new(data)),
            // Rank 0 is the source: a round without its data would hand every rank an empty
            // vector.
            _ => Outcome::Failed(ExchangeError::Invariant {
                op,
                detail: "rank 0, the source, contributed no data".into(),
            }),
        },
        Op::AllReduceSum => {
            let mut sum = vec![0.0f64; lengths[0]];
            for c in &contributions {
                if let Contribution::AllReduceSum(v) = c {
                    for (s, x) in sum.iter_mut().zip(v) {
                        *s += x;
                    }
                }
            }
            Outcome::Summed(Arc::new(sum))
        }
        Op::Barrier => Outcome::Done,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_add_element_wise() {
        let mut out = combine(vec![
            Contribution::AllReduceSum(vec![1.0, 2.0]),
            Contribution::AllReduceSum(vec![10.0, -2.5]),
        ]);
        match out.take_for(1) {
            Ok(Received::Sums(s)) => assert_eq!(*s, vec![11.0, -0.5]),
            _ => panic!("expected sums"),
        }
    }

    #[test]
    fn gathered_vectors_go_to_rank_zero_once() {
        let mut out = combine(vec![
            Contribution::Gather(vec![1.0]),
            Contribution::Gather(vec![2.0]),
        ]);
        assert!(matches!(out.take_for(1), Ok(Received::Gathered(None))));
        match out.take_for(0) {
            Ok(Received::Gathered(Some(v))) => assert_eq!(v, vec![vec![1.0], vec![2.0]]),
            _ => panic!("expected rank 0 to receive the gathered vectors"),
        }
    }

    #[test]
    fn mixed_operations_fail_for_every_rank() {
        let mut out = combine(vec![
            Contribution::Gather(vec![]),
            Contribution::Barrier,
            Contribution::Gather(vec![]),
        ]);
        let want = ExchangeError::OpMismatch {
            ops: vec![Op::Gather, Op::Barrier, Op::Gather],
        };
        for rank in 0..3 {
            assert_eq!(out.take_for(rank).err(), Some(want.clone()));
        }
    }

    #[test]
    fn broadcast_length_mismatch_is_detected_from_non_root_lengths() {
        let mut out = combine(vec![
            Contribution::Broadcast {
                len: 2,
                data: Some(vec![1.0, 2.0]),
            },
            Contribution::Broadcast { len: 5, data: None },
        ]);
        assert_eq!(
            out.take_for(0).err(),
            Some(ExchangeError::LengthMismatch {
                op: Op::Broadcast,
                lengths: vec![2, 5]
            })
        );
    }

    #[test]
    fn a_broadcast_without_the_roots_data_fails_every_rank() {
        let mut out = combine(vec![
            Contribution::Broadcast { len: 2, data: None },
            Contribution::Broadcast { len: 2, data: None },
        ]);
        for rank in 0..2 {
            let err = out
                .take_for(rank)
                .err()
                .expect("an error, not an empty vector");
            assert!(
                matches!(
                    err,
                    ExchangeError::Invariant {
                        op: Op::Broadcast,
                        ..
                    }
                ),
                "{err}"
            );
        }
    }
}

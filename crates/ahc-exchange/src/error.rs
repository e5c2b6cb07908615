//! The one error type of every exchange operation. Messages name the operation, the ranks
//! involved and the offending values, e.g. `gather: ranks passed buffers of different lengths
//! (rank 0: 4, rank 1: 3)`.

use std::fmt;

/// Which collective operation an error (or a round of a thread group) belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Gather,
    Broadcast,
    AllReduceSum,
    GatherF64,
    Barrier,
}

impl Op {
    /// Every operation, indexed by [`Op::code`].
    pub const ALL: [Op; 5] = [
        Op::Gather,
        Op::Broadcast,
        Op::AllReduceSum,
        Op::GatherF64,
        Op::Barrier,
    ];

    /// A small integer naming the operation (sent between MPI ranks to check they agree).
    pub fn code(self) -> u64 {
        self as u64
    }

    /// The operation of a code from [`Op::code`]; `None` for an unknown code.
    pub fn from_code(code: u64) -> Option<Op> {
        usize::try_from(code)
            .ok()
            .and_then(|i| Op::ALL.get(i).copied())
    }
}

impl fmt::Display for Op {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Op::Gather => "gather",
            Op::Broadcast => "broadcast",
            Op::AllReduceSum => "all_reduce_sum",
            Op::GatherF64 => "gather_f64",
            Op::Barrier => "barrier",
        })
    }
}

/// Why an exchange operation failed. Every rank taking part in the failed round gets the
/// same error (except [`ExchangeError::PeerGone`], which names the waiting rank).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExchangeError {
    /// Ranks passed buffers of different lengths; `lengths[r]` is rank r's length.
    #[error(
        "{op}: ranks passed buffers of different lengths ({})",
        list_by_rank(lengths)
    )]
    LengthMismatch { op: Op, lengths: Vec<usize> },
    /// Ranks called different operations in the same round; `ops[r]` is rank r's.
    #[error(
        "ranks called different operations in the same round ({})",
        list_by_rank(ops)
    )]
    OpMismatch { ops: Vec<Op> },
    /// A peer's endpoint was dropped (its thread returned or panicked) before this round
    /// completed; the group cannot complete any further round.
    #[error(
        "{op} on rank {rank}: rank {peer} left the group (its endpoint was dropped: the thread ended or panicked)"
    )]
    PeerGone { op: Op, rank: usize, peer: usize },
    /// A thread panicked while holding the group's lock.
    #[error("{op} on rank {rank}: the thread group's lock was poisoned by a panicking thread")]
    Poisoned { op: Op, rank: usize },
    /// The message is larger than an MPI count (a C int) can describe.
    #[error("{op}: {len} elements exceed MPI's element count limit ({max})")]
    TooLarge { op: Op, len: usize, max: usize },
    /// The group's own bookkeeping broke an invariant (a bug in the transport, not in the
    /// caller's use of it).
    #[error("{op}: the exchange broke an invariant ({detail})")]
    Invariant { op: Op, detail: String },
    /// A collective completed but delivered other values than were sent (found by
    /// `bench_roundtrip`, which checks what every round carries).
    #[error("{op} on rank {rank}: wrong data arrived ({detail})")]
    WrongData { op: Op, rank: usize, detail: String },
    /// A worker thread of a helper (e.g. `bench_thread_group`) panicked.
    #[error("worker thread of rank {rank} panicked: {message}")]
    WorkerPanicked { rank: usize, message: String },
    /// MPI could not be set up (already initialized, too low a threading level, ...).
    #[error("MPI: {0}")]
    Mpi(String),
}

fn list_by_rank<T: fmt::Display>(values: &[T]) -> String {
    values
        .iter()
        .enumerate()
        .map(|(rank, v)| format!("rank {rank}: {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_mismatch_names_every_rank_and_length() {
        let e = ExchangeError::LengthMismatch {
            op: Op::Gather,
            lengths: vec![4, 3],
        };
        assert_eq!(
            e.to_string(),
            "gather: ranks passed buffers of different lengths (rank 0: 4, rank 1: 3)"
        );
    }

    #[test]
    fn op_codes_round_trip() {
        for op in Op::ALL {
            assert_eq!(Op::from_code(op.code()), Some(op));
        }
        assert_eq!(Op::from_code(5), None);
    }

    #[test]
    fn op_mismatch_names_each_ranks_op() {
        let e = ExchangeError::OpMismatch {
            ops: vec![Op::Gather, Op::Broadcast],
        };
        assert_eq!(
            e.to_string(),
            "ranks called different operations in the same round (rank 0: gather, rank 1: broadcast)"
        );
    }
}

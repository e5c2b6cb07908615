//! `ThreadGroup`: n exchange endpoints for n threads of one process, over a shared
//! [`Rendezvous`](crate::rendezvous) (std `Mutex` + `Condvar`, no busy waiting).
//!
//! Costs per call: one lock and one wake-up of the group; `gather` copies each rank's
//! vector once (rank 0 receives the copies, no further copy); `broadcast` copies rank 0's
//! buffer once into a shared vector and each other rank copies it out; `all_reduce_sum`
//! sums the n vectors on the last rank to arrive, then each rank copies the sum out.
//!
//! Dropping an endpoint (a thread that returns or panics drops the endpoint it owns) makes
//! the other ranks' pending and later calls return `ExchangeError::PeerGone`.

use std::sync::Arc;

use crate::contribution::{Contribution, Received};
use crate::error::{ExchangeError, Op};
use crate::exchange::Exchange;
use crate::rendezvous::Rendezvous;

/// Builds the endpoints of a thread group.
pub struct ThreadGroup;

impl ThreadGroup {
    /// `n` endpoints, ranks `0..n` in order, to move one into each worker thread. `n = 0`
    /// gives no endpoint.
    #[allow(clippy::new_ret_no_self)]
    pub fn new(n: usize) -> Vec<ThreadExchange> {
        let rendezvous = Arc::new(Rendezvous::new(n));
        (0..n)
            .map(|rank| ThreadExchange {
                rank,
                rendezvous: Arc::clone(&rendezvous),
            })
            .collect()
    }
}

/// One rank's endpoint of a [`ThreadGroup`].
pub struct ThreadExchange {
    rank: usize,
    rendezvous: Arc<Rendezvous>,
}

impl std::fmt::Debug for ThreadExchange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ThreadExchange {{ rank: {}, size: {} }}",
            self.rank,
            self.size()
        )
    }
}

impl ThreadExchange {
    fn meet(&self, op: Op, contribution: Contribution) -> Result<Received, ExchangeError> {
        self.rendezvous.meet(self.rank, op, contribution)
    }
}

impl Drop for ThreadExchange {
    fn drop(&mut self) {
        self.rendezvous.leave(self.rank);
    }
}

impl Exchange for ThreadExchange {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.rendezvous.size()
    }

    fn gather(&mut self, local: &[f32]) -> Result<Option<Vec<Vec<f32>>>, ExchangeError> {
        match self.meet(Op::Gather, Contribution::Gather(local.to_vec()))? {
            Received::Gathered(v) => Ok(v),
            _ => Ok(None),
        }
    }

    fn broadcast(&mut self, buf: &mut [f32]) -> Result<(), ExchangeError> {
        let data = (self.rank == 0).then(|| buf.to_vec());
        let received = self.meet(
            Op::Broadcast,
            Contribution::Broadcast {
                len: buf.len(),
                data,
            },
        )?;
        if let (Received::Values(values), true) = (received, self.rank != 0) {
            buf.copy_from_slice(&values);
        }
        Ok(())
    }

    fn all_reduce_sum(&mut self, buf: &mut [f64]) -> Result<(), ExchangeError> {
        if let Received::Sums(sums) =
            self.meet(Op::AllReduceSum, Contribution::AllReduceSum(buf.to_vec()))?
        {
            buf.copy_from_slice(&sums);
        }
        Ok(())
    }

    fn gather_f64(&mut self, local: &[f64]) -> Result<Option<Vec<Vec<f64>>>, ExchangeError> {
        match self.meet(Op::GatherF64, Contribution::GatherF64(local.to_vec()))? {
            Received::GatheredF64(v) => Ok(v),
            _ => Ok(None),
        }
    }

    fn barrier(&mut self) -> Result<(), ExchangeError> {
        self.meet(Op::Barrier, Contribution::Barrier).map(|_| ())
    }
}

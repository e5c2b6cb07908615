//! The `Exchange` trait: the five collectives the fine-tuning workers need, over any
//! transport (threads in one process, MPI ranks, or a single worker).
//!
//! Rank-0 convention: rank 0 is the main worker. It receives gathers (in rank order, its own
//! vector first) and is the source of broadcasts. Every rank must call the same operations in
//! the same order with buffers of the same length; a mismatch is an error on every rank.

use crate::error::ExchangeError;

/// Collective operations among `size()` workers. Object safe (`&mut dyn Exchange`) and `Send`
/// so an endpoint can be moved into the worker thread that uses it.
pub trait Exchange: Send {
    /// This worker's rank, `0..size()`.
    fn rank(&self) -> usize;

    /// Number of workers in the group.
    fn size(&self) -> usize;

    /// Every rank passes its vector (same length on all ranks, else
    /// [`ExchangeError::LengthMismatch`] naming the lengths); rank 0 gets all of them in rank
    /// order, the other ranks get `None`.
    fn gather(&mut self, local: &[f32]) -> Result<Option<Vec<Vec<f32>>>, ExchangeError>;

    /// Rank 0's `buf` is copied into every rank's `buf` (lengths must match on all ranks).
    fn broadcast(&mut self, buf: &mut [f32]) -> Result<(), ExchangeError>;

    /// Element-wise sum over ranks, the result on every rank (lengths must match).
    fn all_reduce_sum(&mut self, buf: &mut [f64]) -> Result<(), ExchangeError>;

    /// Small scalars (episode counts, metrics) gathered to rank 0 like [`Exchange::gather`].
    fn gather_f64(&mut self, local: &[f64]) -> Result<Option<Vec<Vec<f64>>>, ExchangeError>;

    /// Returns once every rank has called it.
    fn barrier(&mut self) -> Result<(), ExchangeError>;
}

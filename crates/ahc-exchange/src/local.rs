//! `Local`: the group of one. Every operation is a no-op or a copy; used when fine-tuning runs
//! all behaviors in one worker, and as the reference the other transports must agree with.

use crate::error::ExchangeError;
use crate::exchange::Exchange;

/// A group of size 1 (rank 0).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Local;

impl Exchange for Local {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn gather(&mut self, local: &[f32]) -> Result<Option<Vec<Vec<f32>>>, ExchangeError> {
        Ok(Some(vec![local.to_vec()]))
    }

    fn broadcast(&mut self, _buf: &mut [f32]) -> Result<(), ExchangeError> {
        Ok(())
    }

    fn all_reduce_sum(&mut self, _buf: &mut [f64]) -> Result<(), ExchangeError> {
        Ok(())
    }

    fn gather_f64(&mut self, local: &[f64]) -> Result<Option<Vec<Vec<f64>>>, ExchangeError> {
        Ok(Some(vec![local.to_vec()]))
    }

    fn barrier(&mut self) -> Result<(), ExchangeError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_is_rank_zero_of_one_and_returns_its_own_data() {
        let mut ex = Local;
        assert_eq!((ex.rank(), ex.size()), (0, 1));
        assert_eq!(ex.gather(&[1.0, 2.0]).unwrap(), Some(vec![vec![1.0, 2.0]]));
        assert_eq!(ex.gather_f64(&[3.5]).unwrap(), Some(vec![vec![3.5]]));
        let mut buf = [1.0f32, -2.0];
        ex.broadcast(&mut buf).unwrap();
        assert_eq!(buf, [1.0, -2.0]);
        let mut sums = [0.25f64, 4.0];
        ex.all_reduce_sum(&mut sums).unwrap();
        assert_eq!(sums, [0.25, 4.0]);
        ex.barrier().unwrap();
    }
}

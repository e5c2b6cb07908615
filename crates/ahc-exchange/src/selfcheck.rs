//! A fixed exchange sequence with known inputs, run the same way over any transport so
//! their results can be compared bit for bit (threads vs MPI in the tests, and the
//! `ahc-exchange-check` binary under `mpirun`).
//!
//! Inputs of rank r: gather `[r+1, 10(r+1), -r-0.25]` (f32), broadcast from rank 0
//! `[1.5, -2.25, 3, 0.125]` into `[-1; 4]` elsewhere, all-reduce `[r+1, r/2, 0.1(r+1)]` (f64),
//! gather_f64 `[r, r^2+0.5]`, then a barrier.

use crate::error::ExchangeError;
use crate::exchange::Exchange;

/// What one rank received from the sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    pub rank: usize,
    pub size: usize,
    /// `[size][3]` on rank 0, `None` elsewhere.
    pub gathered: Option<Vec<Vec<f32>>>,
    /// `[4]`: rank 0's broadcast values on every rank.
    pub broadcast: Vec<f32>,
    /// `[3]`: the element-wise sum over ranks.
    pub sums: Vec<f64>,
    /// `[size][2]` on rank 0, `None` elsewhere.
    pub gathered_f64: Option<Vec<Vec<f64>>>,
}

/// Rank `rank`'s gather input.
pub fn gather_input(rank: usize) -> Vec<f32> {
    let r = rank as f32;
    vec![r + 1.0, 10.0 * (r + 1.0), -r - 0.25]
}

/// Rank 0's broadcast values.
pub const BROADCAST_VALUES: [f32; 4] = [1.5, -2.25, 3.0, 0.125];

/// Rank `rank`'s all-reduce input.
pub fn sum_input(rank: usize) -> Vec<f64> {
    let r = rank as f64;
    vec![r + 1.0, r / 2.0, 0.1 * (r + 1.0)]
}

/// Rank `rank`'s gather_f64 input.
pub fn gather_f64_input(rank: usize) -> Vec<f64> {
    let r = rank as f64;
    vec![r, r * r + 0.5]
}

/// Runs the sequence on `ex`; every rank of the group must call it.
pub fn run_check(ex: &mut dyn Exchange) -> Result<CheckReport, ExchangeError> {
    let rank = ex.rank();
    let gathered = ex.gather(&gather_input(rank))?;
    let mut broadcast = if rank == 0 {
        BROADCAST_VALUES.to_vec()
    } else {
        vec![-1.0; 4]
    };
    ex.broadcast(&mut broadcast)?;
    let mut sums = sum_input(rank);
    ex.all_reduce_sum(&mut sums)?;
    let gathered_f64 = ex.gather_f64(&gather_f64_input(rank))?;
    ex.barrier()?;
    Ok(CheckReport {
        rank,
        size: ex.size(),
        gathered,
        broadcast,
        sums,
        gathered_f64,
    })
}

impl CheckReport {
    /// One line: rank, size and a 64-bit FNV-1a checksum of the bit patterns of each
    /// result (`none` where the rank receives nothing), then the sums in full.
    pub fn line(&self) -> String {
        let gathered = self
            .gathered
            .as_ref()
            .map(|g| checksum(g.iter().flat_map(|v| bits_f32(v)).chain([g.len() as u64])));
        let gathered_f64 = self
            .gathered_f64
            .as_ref()
            .map(|g| checksum(g.iter().flat_map(|v| bits_f64(v)).chain([g.len() as u64])));
        format!(
            "check rank={} size={} gather={} broadcast={:016x} sums={:016x} gather_f64={} values={:?}",
            self.rank,
            self.size,
            hex_or_none(gathered),
            checksum(bits_f32(&self.broadcast)),
            checksum(bits_f64(&self.sums)),
            hex_or_none(gathered_f64),
            self.sums,
        )
    }
}

fn bits_f32(v: &[f32]) -> Vec<u64> {
    v.iter().map(|x| u64::from(x.to_bits())).collect()
}

fn bits_f64(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn hex_or_none(v: Option<u64>) -> String {
    v.map_or_else(|| "none".into(), |c| format!("{c:016x}"))
}

/// FNV-1a (64 bit) over the little-endian bytes of `words`.
pub fn checksum(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        for b in w.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_nothing_is_the_fnv_offset_and_order_matters() {
        assert_eq!(checksum([]), 0xcbf2_9ce4_8422_2325);
        assert_ne!(checksum([1, 2]), checksum([2, 1]));
    }

    #[test]
    fn local_check_returns_its_own_inputs() {
        let r = run_check(&mut crate::Local).unwrap();
        assert_eq!(r.gathered, Some(vec![vec![1.0, 10.0, -0.25]]));
        assert_eq!(r.broadcast, BROADCAST_VALUES.to_vec());
        assert_eq!(r.sums, vec![1.0, 0.0, 0.1]);
        assert_eq!(r.gathered_f64, Some(vec![vec![0.0, 0.5]]));
        assert!(r.line().starts_with("check rank=0 size=1 gather="));
    }
}

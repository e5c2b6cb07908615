//! Seeded random streams.
//!
//! No global RNG is used anywhere in the crate. Every random decision draws
//! from a [`TerrainRng`] (PCG-64 MCG) whose 128-bit state is derived from a
//! user seed plus a few integers (domain, level, column, env index) through
//! [`mix`], a chain of SplitMix64 finalisers. The same inputs always give the
//! same stream, so the same seed always gives the same terrain and the same
//! curriculum draws, independently of the order in which patches or envs are
//! processed.

use rand::Rng;

/// The generator used for all terrain randomness.
pub type TerrainRng = rand_pcg::Pcg64Mcg;

/// Domain tag for training-grid patches (`a` = level, `b` = column).
pub const DOMAIN_GRID: u64 = 0x6772_6964; // "grid"
/// Domain tag for evaluation patches (`a` = patch index, `b` = 0).
pub const DOMAIN_EVAL: u64 = 0x6576_616c; // "eval"
/// Domain tag for curriculum streams (`a` = env index, `b` = 0).
pub const DOMAIN_CURRICULUM: u64 = 0x6375_7272; // "curr"

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64 finaliser: a bijection on `u64` with good avalanche.
fn finalize(mut z: u64) -> u64 {
    z ^= z >> 30;
    z = z.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z ^= z >> 27;
    z = z.wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Mixes a seed with a domain tag and two indices into one 64-bit key.
pub fn mix(seed: u64, domain: u64, a: u64, b: u64) -> u64 {
    let mut h = finalize(seed.wrapping_add(GOLDEN));
    for x in [domain, a, b] {
        h = finalize(h ^ finalize(x.wrapping_add(GOLDEN)));
    }
    h
}

/// A fresh stream for `(seed, domain, a, b)`.
pub fn stream(seed: u64, domain: u64, a: u64, b: u64) -> TerrainRng {
    let lo = mix(seed, domain, a, b);
    let hi = finalize(lo ^ GOLDEN);
    TerrainRng::new((u128::from(hi) << 64) | u128::from(lo))
}

/// A uniform draw in `[lo, hi]` (`lo` when `hi <= lo`). Always consumes exactly
/// one draw, so later draws do not shift when a range collapses (difficulty 0).
pub fn uniform(rng: &mut TerrainRng, lo: f32, hi: f32) -> f32 {
    let u: f32 = rng.random();
    if hi <= lo {
        return lo;
    }
    (lo + (hi - lo) * u).clamp(lo, hi)
}

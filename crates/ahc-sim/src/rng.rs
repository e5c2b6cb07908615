//! Named, seeded random streams: `(seed, env, purpose) -> generator`. No global RNG anywhere, so a
//! run reproduces with the same seed whatever the thread count (each env owns its streams).

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The generator type used throughout ahc.
pub type Rng = Pcg64Mcg;

/// SplitMix64 finalizer: spreads nearby integers over the whole 64-bit range.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stream for one env and one purpose (a short tag such as `"actions"` or `"reset"`).
pub fn stream(seed: u64, env: usize, purpose: &str) -> Rng {
    let tag = purpose.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let s = mix(mix(mix(seed) ^ env as u64) ^ tag);
    let hi = mix(s ^ 0x5851_F42D_4C95_7F2D);
    Pcg64Mcg::from_seed(((u128::from(hi) << 64) | u128::from(s)).to_le_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(7, 3, "actions").random();
        assert_eq!(a, stream(7, 3, "actions").random::<u64>());
        assert_ne!(a, stream(7, 4, "actions").random::<u64>());
        assert_ne!(a, stream(7, 3, "reset").random::<u64>());
        assert_ne!(a, stream(8, 3, "actions").random::<u64>());
    }
}

//! Unit tests of the crate (one test binary). Helpers to move data in and out of tensors.

mod activation;
mod checkpoint;
mod discriminator;
mod gaussian;
mod normalizer;
mod shapes;
mod training;

use burn::prelude::*;

/// `[rows, cols]` tensor from row-major values.
pub fn t2(values: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    assert_eq!(values.len(), rows * cols);
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
}

/// `[n]` tensor.
pub fn t1(values: &[f32], device: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
}

/// Values of any tensor, row-major.
pub fn vals<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().expect("f32 tensor")
}

/// Asserts `|a - b| <= tol` element-wise, with the index in the message.
pub fn assert_close(a: &[f32], b: &[f32], tol: f32, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol, "{what}[{i}]: {x} vs {y} (tol {tol})");
    }
}

/// A deterministic pseudo-random vector in [-1, 1) (no global RNG, so tests do not depend on
/// burn's seed).
pub fn pseudo_random(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            ((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        })
        .collect()
}

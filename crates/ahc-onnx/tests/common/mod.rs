//! Shared test helpers: seeded random specs and observation rows, and tract as the reference
//! ONNX runtime.

#![allow(dead_code)]

use ahc_onnx::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use tract_onnx::prelude::*;

/// The student's widths: 10 x 69 history ++ 69 current, 20 actions, 2 experts.
pub const D: usize = 759;
pub const A: usize = 20;
pub const K: usize = 2;
pub const HIDDEN: [usize; 2] = [64, 32];

pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// PyTorch's default init, `U(-1/sqrt(in), 1/sqrt(in))` for weights and biases.
pub fn dense(rng: &mut Pcg64, in_dim: usize, out_dim: usize) -> Dense {
    let bound = 1.0 / (in_dim as f32).sqrt();
    let mut draw = |n: usize| (0..n).map(|_| rng.random_range(-bound..bound)).collect();
    Dense {
        in_dim,
        out_dim,
        weight: draw(in_dim * out_dim),
        bias: draw(out_dim),
    }
}

pub fn mlp(
    rng: &mut Pcg64,
    input: usize,
    hidden: &[usize],
    output: usize,
    activation: Activation,
) -> MlpSpec {
    let widths: Vec<usize> = std::iter::once(input)
        .chain(hidden.iter().copied())
        .chain([output])
        .collect();
    let layers = widths.windows(2).map(|w| dense(rng, w[0], w[1])).collect();
    MlpSpec { layers, activation }
}

pub fn normalizer(rng: &mut Pcg64, d: usize) -> Normalizer {
    Normalizer {
        mean: (0..d).map(|_| rng.random_range(-1.0..1.0)).collect(),
        inv_std: (0..d).map(|_| rng.random_range(0.2..3.0)).collect(),
        clip: 5.0,
    }
}

/// A random spec: `experts = None` for a plain MLP, `Some(k)` for a mixture of k.
pub fn spec(
    seed: u64,
    experts: Option<usize>,
    activation: Activation,
    d: usize,
    hidden: &[usize],
    a: usize,
) -> PolicySpec {
    let mut r = rng(seed);
    let normalizer = normalizer(&mut r, d);
    let body = match experts {
        None => Body::Mlp(mlp(&mut r, d, hidden, a, activation)),
        Some(k) => Body::Moe {
            experts: (0..k)
                .map(|_| mlp(&mut r, d, hidden, a, activation))
                .collect(),
            gate: mlp(&mut r, d, hidden, k, activation),
        },
    };
    PolicySpec { normalizer, body }
}

/// `n` rows `[n, D]`: `x = mean + u / inv_std`, `u ~ U(-8, 8)`, so that about 3/8 of the
/// normalized values lie beyond the clip of 5.
pub fn rows(seed: u64, spec: &PolicySpec, n: usize) -> Vec<f32> {
    let mut r = rng(seed);
    let nz = &spec.normalizer;
    (0..n)
        .flat_map(|_| {
            nz.mean
                .iter()
                .zip(&nz.inv_std)
                .map(|(m, s)| m + r.random_range(-8.0f32..8.0) / s)
                .collect::<Vec<_>>()
        })
        .collect()
}

/// How many values of `x` the normalizer clips.
pub fn clipped(spec: &PolicySpec, x: &[f32]) -> usize {
    let nz = &spec.normalizer;
    let d = nz.mean.len();
    x.iter()
        .enumerate()
        .filter(|(i, v)| ((**v - nz.mean[i % d]) * nz.inv_std[i % d]).abs() > nz.clip)
        .count()
}

pub const ACTIVATIONS: [Activation; 3] = [
    Activation::Elu,
    Activation::LeakyRelu { slope: 0.2 },
    Activation::Tanh,
];

/// The ONNX bytes loaded, optimized and made runnable by tract, with the batch left symbolic.
pub fn tract_model(bytes: &[u8]) -> Arc<TypedRunnableModel> {
    let model = tract_onnx::onnx()
        .model_for_read(&mut &bytes[..])
        .expect("tract reads the model");
    model
        .into_optimized()
        .expect("tract optimizes the model")
        .into_runnable()
        .expect("tract plans the model")
}

/// Runs `x [rows, d]`; each output as (shape, values).
pub fn tract_run(
    model: &Arc<TypedRunnableModel>,
    x: &[f32],
    d: usize,
) -> Vec<(Vec<usize>, Vec<f32>)> {
    let input = Tensor::from_shape(&[x.len() / d, d], x).expect("input tensor");
    let outputs = model
        .run(tvec!(input.into_tvalue()))
        .expect("tract runs the model");
    outputs
        .iter()
        .map(|t| {
            (
                t.shape().to_vec(),
                t.to_plain_array_view::<f32>()
                    .expect("f32 output")
                    .iter()
                    .copied()
                    .collect(),
            )
        })
        .collect()
}

/// Largest absolute difference.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

//! The reference forward pass in plain Rust (no burn), as the robot runtime runs it.
//!
//! ```text
//! forward        x [D]      -> action [A]
//! forward_batch  x [B * D]  -> action [B * A]       (rows, row-major)
//! gate_weights   x [B * D]  -> w [B * K]            (MoE only)
//! forward_into   x [D], &mut Scratch -> action [A]  (no allocation once the scratch is sized)
//! ```
//!
//! # Float exactness
//! Everything is f32. A dense layer sums `x[i] * W[i, o]` over `i` in ascending order, then adds
//! the bias; the mixture accumulates `w[k] * mean_k` over `k` in ascending order; the softmax
//! subtracts the row maximum. Rust does not contract `a * b + c` into FMA, and nothing here is
//! threaded, so the same input gives the same bits on the same platform and build; `exp` and
//! `tanh` come from the platform's libm, so another platform may differ in the last ulp.
//! burn's matmul and ONNX runtimes (blocked or SIMD sums, FMA, their own `exp`/`tanh`) are not
//! bit-identical to this: expect agreement to about 1e-6 relative; the tests hold onnxruntime
//! to 1e-5 absolute.

use crate::error::{Error, Result};
use crate::spec::{Activation, Body, Dense, MlpSpec, PolicySpec};

/// Working memory of one forward pass, reusable across calls.
///
/// Sized by `Scratch::new(spec)`; a call with a spec that needs more grows it once (the only
/// allocation). After a MoE forward, `gate()` holds that row's gate weights `[K]`.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    z: Vec<f32>,
    ping: Vec<f32>,
    pong: Vec<f32>,
    expert: Vec<f32>,
    gate: Vec<f32>,
}

impl Scratch {
    /// Buffers sized for `spec`.
    pub fn new(spec: &PolicySpec) -> Self {
        let mut s = Self::default();
        s.fit(spec);
        s
    }

    /// The gate weights `[K]` of the last MoE forward (empty for a plain MLP).
    pub fn gate(&self) -> &[f32] {
        &self.gate
    }

    fn fit(&mut self, spec: &PolicySpec) {
        let hidden = spec.max_width();
        self.z.resize(spec.input_dim(), 0.0);
        self.ping.resize(hidden, 0.0);
        self.pong.resize(hidden, 0.0);
        self.expert.resize(spec.action_dim(), 0.0);
        self.gate.resize(spec.num_experts().unwrap_or(0), 0.0);
    }
}

impl PolicySpec {
    /// One row: `x [D] -> action [A]`.
    ///
    /// # Panics
    /// If `x.len() != D` or the spec's shapes are invalid (`validate` after loading; the
    /// message is the validation error). `forward_into` returns these as errors.
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
        let mut action = vec![0.0; self.action_dim()];
        let mut scratch = Scratch::new(self);
        if let Err(e) = self.forward_into(x, &mut scratch, &mut action) {
            panic!("PolicySpec::forward: {e}");
        }
        action
    }

    /// Rows: `x [B * D] -> action [B * A]`, each row as `forward`.
    ///
    /// # Panics
    /// If `x.len()` is not a multiple of D or the spec's shapes are invalid.
    pub fn forward_batch(&self, x: &[f32]) -> Vec<f32> {
        let (d, a) = (self.input_dim(), self.action_dim());
        let rows = self
            .rows(x)
            .unwrap_or_else(|e| panic!("PolicySpec::forward_batch: {e}"));
        let mut out = vec![0.0; rows * a];
        let mut scratch = Scratch::new(self);
        for (xr, yr) in x.chunks_exact(d).zip(out.chunks_exact_mut(a)) {
            if let Err(e) = self.forward_into(xr, &mut scratch, yr) {
                panic!("PolicySpec::forward_batch: {e}");
            }
        }
        out
    }

    /// Gate weights of rows: `x [B * D] -> w [B * K]`, each row summing to 1; `None` for a
    /// plain MLP.
    ///
    /// # Panics
    /// If `x.len()` is not a multiple of D or the spec's shapes are invalid.
    pub fn gate_weights(&self, x: &[f32]) -> Option<Vec<f32>> {
        let Body::Moe { gate, .. } = &self.body else {
            return None;
        };
        let rows = self
            .rows(x)
            .unwrap_or_else(|e| panic!("PolicySpec::gate_weights: {e}"));
        let k = gate.output_dim();
        let mut out = vec![0.0; rows * k];
        let mut s = Scratch::new(self);
        for (xr, wr) in x
            .chunks_exact(self.input_dim())
            .zip(out.chunks_exact_mut(k))
        {
            self.normalize(xr, &mut s.z);
            mlp_into(gate, &s.z, &mut s.ping, &mut s.pong, wr);
            softmax_in_place(wr);
        }
        Some(out)
    }

    /// One row into `action [A]`, using `scratch`; allocation-free once `scratch` fits the
    /// spec (`Scratch::new(spec)`). Checks the spec's shapes (`O(layers)`) and the lengths.
    pub fn forward_into(&self, x: &[f32], scratch: &mut Scratch, action: &mut [f32]) -> Result<()> {
        self.check_shapes()?;
        let (d, a) = (self.input_dim(), self.action_dim());
        if x.len() != d {
            return Err(Error::Input {
                found: x.len(),
                expected: d.to_string(),
            });
        }
        if action.len() != a {
            return Err(Error::Output {
                found: action.len(),
                expected: a,
            });
        }
        scratch.fit(self);
        let s = scratch;
        self.normalize(x, &mut s.z);
        match &self.body {
            Body::Mlp(mlp) => mlp_into(mlp, &s.z, &mut s.ping, &mut s.pong, action),
            Body::Moe { experts, gate } => {
                mlp_into(gate, &s.z, &mut s.ping, &mut s.pong, &mut s.gate);
                softmax_in_place(&mut s.gate);
                action.fill(0.0);
                for (expert, &w) in experts.iter().zip(&s.gate) {
                    mlp_into(expert, &s.z, &mut s.ping, &mut s.pong, &mut s.expert);
                    for (y, m) in action.iter_mut().zip(&s.expert) {
                        *y += w * m;
                    }
                }
            }
        }
        Ok(())
    }

    /// `z = clamp((x - mean) * inv_std, -clip, clip)`, `[D]`.
    fn normalize(&self, x: &[f32], z: &mut [f32]) {
        let n = &self.normalizer;
        for (((zi, &xi), &m), &s) in z.iter_mut().zip(x).zip(&n.mean).zip(&n.inv_std) {
            *zi = ((xi - m) * s).clamp(-n.clip, n.clip);
        }
    }

    fn rows(&self, x: &[f32]) -> Result<usize> {
        self.check_shapes()?;
        let d = self.input_dim();
        if x.len().is_multiple_of(d) {
            Ok(x.len() / d)
        } else {
            Err(Error::Input {
                found: x.len(),
                expected: format!("a multiple of D = {d}"),
            })
        }
    }
}

/// `input [in] -> out [out]` through every layer; `ping`, `pong` hold the hidden layers.
fn mlp_into(mlp: &MlpSpec, input: &[f32], ping: &mut [f32], pong: &mut [f32], out: &mut [f32]) {
    let last = mlp.layers.len() - 1;
    let (mut cur, mut next) = (ping, pong);
    for (i, layer) in mlp.layers.iter().enumerate() {
        let src: &[f32] = if i == 0 { input } else { &cur[..layer.in_dim] };
        if i == last {
            dense(layer, src, out);
        } else {
            let dst = &mut next[..layer.out_dim];
            dense(layer, src, dst);
            activate(mlp.activation, dst);
            std::mem::swap(&mut cur, &mut next);
        }
    }
}

/// `out[o] = (sum_i x[i] W[i, o]) + b[o]`, `i` ascending.
fn dense(layer: &Dense, x: &[f32], out: &mut [f32]) {
    out.fill(0.0);
    for (&xi, row) in x.iter().zip(layer.weight.chunks_exact(layer.out_dim)) {
        for (o, &w) in out.iter_mut().zip(row) {
            *o += xi * w;
        }
    }
    for (o, &b) in out.iter_mut().zip(&layer.bias) {
        *o += b;
    }
}

fn activate(act: Activation, h: &mut [f32]) {
    match act {
        Activation::Elu => h.iter_mut().for_each(|v| {
            if *v <= 0.0 {
                *v = v.exp() - 1.0;
            }
        }),
        Activation::LeakyRelu { slope } => h.iter_mut().for_each(|v| {
            if *v < 0.0 {
                *v *= slope;
            }
        }),
        Activation::Tanh => h.iter_mut().for_each(|v| *v = v.tanh()),
    }
}

/// `w = exp(l - max l) / sum exp(l - max l)`, in place.
fn softmax_in_place(l: &mut [f32]) {
    let max = l.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for v in l.iter_mut() {
        *v = (*v - max).exp();
        sum += *v;
    }
    for v in l.iter_mut() {
        *v /= sum;
    }
}

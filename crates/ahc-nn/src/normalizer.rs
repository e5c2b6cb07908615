//! Running mean / variance normalizer for observations (plain Rust, f64 statistics).
//!
//! Data are row-major batches `[N, dim]` flattened into `&[f32]`. Statistics are merged batch by
//! batch with Chan et al.'s parallel form of Welford's update, and the variance is the
//! population variance (numpy's default, `ddof = 0`).
//!
//! `normalize` maps `x -> clamp((x - mean) / (sqrt(var) + epsilon), -clip, clip)`, rsl_rl's
//! `EmpiricalNormalization` form: epsilon is added to the std, so a feature that has been
//! constant is divided by `epsilon` (default 1e-2) rather than by ~0.

use serde::{Deserialize, Serialize};

use crate::error::{NnError, Result};

/// Default clip of normalized values.
pub const DEFAULT_CLIP: f32 = 5.0;
/// Default epsilon added to the std.
pub const DEFAULT_EPSILON: f32 = 1e-2;

/// Running per-feature mean and variance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningNorm {
    /// Feature dimension.
    pub dim: usize,
    /// Number of rows seen.
    pub count: f64,
    /// Per-feature mean, `[dim]`.
    pub mean: Vec<f64>,
    /// Per-feature population variance, `[dim]`.
    pub var: Vec<f64>,
    /// Normalized values are clamped to `[-clip, clip]`.
    pub clip: f32,
    /// Added to the std before dividing.
    pub epsilon: f32,
}

impl RunningNorm {
    /// An empty normalizer (mean 0, var 1) of `dim` features with the default clip and epsilon.
    pub fn new(dim: usize) -> Self {
        Self {
            dim,
            count: 0.0,
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            clip: DEFAULT_CLIP,
            epsilon: DEFAULT_EPSILON,
        }
    }

    /// Sets the clip.
    pub fn with_clip(mut self, clip: f32) -> Self {
        self.clip = clip;
        self
    }

    /// Sets the epsilon.
    pub fn with_epsilon(mut self, epsilon: f32) -> Self {
        self.epsilon = epsilon;
        self
    }

    /// Merges a batch of rows (`batch.len()` a multiple of `dim`) into the statistics.
    ///
    /// # Panics
    /// If `batch.len()` is not a multiple of `dim`.
    pub fn update(&mut self, batch: &[f32]) {
        let d = self.dim;
        assert!(
            d > 0 && batch.len().is_multiple_of(d),
            "RunningNorm::update: batch of {} values is not a whole number of rows of dim {d}",
            batch.len()
        );
        let n = batch.len() / d;
        if n == 0 {
            return;
        }
        let nf = n as f64;
        let mut bmean = vec![0.0f64; d];
        for row in batch.chunks_exact(d) {
            for (m, &x) in bmean.iter_mut().zip(row) {
                *m += f64::from(x);
            }
        }
        bmean.iter_mut().for_each(|m| *m /= nf);
        let mut bvar = vec![0.0f64; d];
        for row in batch.chunks_exact(d) {
            for ((v, &x), &m) in bvar.iter_mut().zip(row).zip(&bmean) {
                let e = f64::from(x) - m;
                *v += e * e;
            }
        }
        bvar.iter_mut().for_each(|v| *v /= nf);

        if self.count == 0.0 {
            self.mean = bmean;
            self.var = bvar;
            self.count = nf;
            return;
        }
        let c = self.count;
        let total = c + nf;
        for i in 0..d {
            let delta = bmean[i] - self.mean[i];
            let m2 = self.var[i] * c + bvar[i] * nf + delta * delta * c * nf / total;
            self.mean[i] += delta * nf / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }

    /// Normalizes rows in place (`x.len()` a multiple of `dim`).
    ///
    /// # Panics
    /// If `x.len()` is not a multiple of `dim`.
    pub fn normalize(&self, x: &mut [f32]) {
        self.normalize_floored(x, &[]);
    }

    /// [`normalize`](Self::normalize) with each feature's std taken as at least `floor[i]`
    /// (`floor` empty: no floor, else `dim` values; 0 leaves a feature as it is). A feature
    /// that was constant while the statistics were gathered (a randomized parameter while its
    /// range was narrowed to nothing) is then divided by its floor, not by `epsilon`: a later
    /// deviation reads as its share of the floor instead of a hundred times itself.
    ///
    /// # Panics
    /// If `x.len()` is not a multiple of `dim`, or `floor` is neither empty nor `dim` long.
    pub fn normalize_floored(&self, x: &mut [f32], floor: &[f64]) {
        let d = self.dim;
        assert!(
            d > 0 && x.len().is_multiple_of(d),
            "RunningNorm::normalize: {} values is not a whole number of rows of dim {d}",
            x.len()
        );
        assert!(
            floor.is_empty() || floor.len() == d,
            "RunningNorm::normalize_floored: {} floors for dim {d}",
            floor.len()
        );
        let eps = f64::from(self.epsilon);
        let inv: Vec<f64> = self
            .var
            .iter()
            .enumerate()
            .map(|(i, v)| 1.0 / (v.sqrt().max(floor.get(i).copied().unwrap_or(0.0)) + eps))
            .collect();
        let clip = self.clip;
        for row in x.chunks_exact_mut(d) {
            for ((v, &m), &s) in row.iter_mut().zip(&self.mean).zip(&inv) {
                let z = ((f64::from(*v) - m) * s) as f32;
                *v = z.clamp(-clip, clip);
            }
        }
    }

    /// Features `idx` of the inputs made `k` times larger (`k > 0`), normalized exactly as
    /// before: their mean times `k`, their std `s` set so that `s' + epsilon = k (s +
    /// epsilon)` (floored at 0 when `k < 1` would make it negative, the only inexact case).
    pub fn scale_features(&mut self, idx: impl IntoIterator<Item = usize>, k: f64) {
        assert!(
            k > 0.0 && k.is_finite(),
            "RunningNorm::scale_features: factor {k}"
        );
        let eps = f64::from(self.epsilon);
        for i in idx {
            self.mean[i] *= k;
            let s = (k * (self.var[i].sqrt() + eps) - eps).max(0.0);
            self.var[i] = s * s;
        }
    }

    /// Statistics as `[count, mean_0 .. mean_{d-1}, var_0 .. var_{d-1}]` (`1 + 2 dim` values).
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(1 + 2 * self.dim);
        v.push(self.count);
        v.extend_from_slice(&self.mean);
        v.extend_from_slice(&self.var);
        v
    }

    /// Rebuilds a normalizer of `dim` features from [`to_vec`](Self::to_vec)'s layout, with the
    /// default clip and epsilon.
    pub fn from_vec(dim: usize, state: &[f64]) -> Result<Self> {
        let expected = 1 + 2 * dim;
        if state.len() != expected {
            return Err(NnError::NormalizerState {
                dim,
                expected,
                found: state.len(),
            });
        }
        let mut n = Self::new(dim);
        n.count = state[0];
        n.mean = state[1..1 + dim].to_vec();
        n.var = state[1 + dim..].to_vec();
        Ok(n)
    }
}

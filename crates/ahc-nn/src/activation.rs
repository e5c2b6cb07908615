//! Activation functions with their derivatives, so that a network's input gradient can be
//! written out from ordinary tensor ops (burn 0.22 has no double backward).
//!
//! All functions are element-wise: `[..] -> [..]`.

use burn::prelude::*;
use serde::{Deserialize, Serialize};

/// A hidden-layer activation.
///
/// In TOML: `activation = "elu"`, `activation = "tanh"` or
/// `activation = { leaky_relu = { slope = 0.2 } }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Activation {
    /// `x` for `x > 0`, `exp(x) - 1` otherwise (alpha 1). C1-smooth, so finite differences of
    /// the input gradient are well behaved; its second derivative `exp(x)` (x <= 0) is what
    /// gives the gradient penalty curvature terms.
    Elu,
    /// `x` for `x > 0`, `slope * x` otherwise. Kinked at 0: its second derivative is zero almost
    /// everywhere.
    LeakyRelu {
        /// Slope of the negative side (AMP practice: 0.2).
        slope: f32,
    },
    /// `tanh(x)`.
    Tanh,
}

impl Activation {
    /// `phi(z)`, element-wise.
    pub fn apply<const D: usize>(&self, z: Tensor<D>) -> Tensor<D> {
        match *self {
            Activation::Elu => {
                // exp only of the non-positive part, so that neither the value nor its
                // backward can overflow for large positive pre-activations.
                let positive = z.clone().greater_scalar(0.0);
                let negative = z.clone().clamp_max(0.0).exp().sub_scalar(1.0);
                negative.mask_where(positive, z)
            }
            Activation::LeakyRelu { slope } => {
                burn::tensor::activation::leaky_relu(z, f64::from(slope))
            }
            Activation::Tanh => z.tanh(),
        }
    }

    /// `phi'(z)`, element-wise, written from ordinary ops so that it is differentiable itself.
    pub fn derivative<const D: usize>(&self, z: Tensor<D>) -> Tensor<D> {
        match *self {
            Activation::Elu => {
                let positive = z.clone().greater_scalar(0.0);
                let ones = z.ones_like();
                z.clamp_max(0.0).exp().mask_where(positive, ones)
            }
            Activation::LeakyRelu { slope } => {
                let positive = z.clone().greater_scalar(0.0);
                let ones = z.ones_like();
                z.zeros_like().add_scalar(slope).mask_where(positive, ones)
            }
            Activation::Tanh => {
                let t = z.tanh();
                t.clone().mul(t).neg().add_scalar(1.0)
            }
        }
    }
}

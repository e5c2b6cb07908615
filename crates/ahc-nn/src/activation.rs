//! Activation functions with their derivatives, so that a network's input gradient can be
//! written out from ordinary tensor ops (burn 0.22 has no double backward).
//!
//! All functions are element-wise: `[..] -> [..]`.

use burn::prelude::*;
use burn::tensor::activation::relu;
use serde::{Deserialize, Serialize};

/// A hidden-layer activation.
///
/// In TOML: `activation = "elu"`, `activation = "tanh"` or
/// `activation = { leaky_relu = { slope = 0.2 } }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
                // relu(z) + exp(min(z, 0)) - 1, min(z, 0) written -relu(-z): the same values
                // as the masked form (exp of the non-positive part only, so neither the value
                // nor its backward can overflow), from ops that burn's CPU backend runs at
                // memory speed: a hidden layer's forward + backward costs half the masked
                // form's (`examples/update_profile.rs`, docs/results/throughput.md).
                let positive = relu(z.clone());
                let negative = relu(z.neg()).neg().exp().sub_scalar(1.0);
                positive + negative
            }
            Activation::LeakyRelu { slope } => {
                // relu(z) - slope relu(-z), the same fast ops as ELU's.
                relu(z.clone()) - relu(z.neg()).mul_scalar(slope)
            }
            Activation::Tanh => z.tanh(),
        }
    }

    /// `phi'(z)`, element-wise, written from ordinary ops so that it is differentiable itself.
    pub fn derivative<const D: usize>(&self, z: Tensor<D>) -> Tensor<D> {
        match *self {
            Activation::Elu => {
                // exp(min(z, 0)): 1 for z > 0, exp(z) otherwise.
                relu(z.neg()).neg().exp()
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

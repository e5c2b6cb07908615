//! AMP discriminator with a hand-written input gradient, and the AMP loss / reward helpers.
//!
//! - [`Discriminator::forward`]: window `[B, in]` (5 frames x 20 joints = 100) -> score `[B, 1]`
//! - [`Discriminator::input_grad`]: `d score / d x`, `[B, in]`, written out with ordinary ops
//! - [`Discriminator::gradient_penalty`]: `mean_b ||d score / d x_b||^2`, `[1]`
//! - [`lsgan_loss`]: `0.5 * (mean (d_ref - 1)^2 + mean (d_policy + 1)^2)`, `[1]`
//! - [`style_reward`]: `alpha * max(0, 1 - (d - 1)^2 / 4)` on plain `f32`
//!
//! burn 0.22 has no double backward, so the penalty cannot take autodiff's input gradient and
//! differentiate it again. Instead the input gradient is backpropagated by hand through the
//! `Linear` layers and activation derivatives (see [`Mlp::input_vjp`]); the penalty is then an
//! ordinary expression of the parameters and `penalty.backward()` gives its parameter gradients.

use burn::prelude::*;

use crate::config::NetConfig;
use crate::mlp::Mlp;

/// The AMP style discriminator: an MLP with a linear scalar head.
#[derive(Module, Debug)]
pub struct Discriminator {
    /// `[B, in] -> [B, 1]`; its last layer is the head.
    pub mlp: Mlp,
}

impl Discriminator {
    /// A discriminator of `cfg.disc_hidden` with `cfg.disc_activation` on windows of width
    /// `in_dim` (frames x joints, flattened frame-major).
    pub fn new(cfg: &NetConfig, in_dim: usize, device: &Device) -> Self {
        Self {
            mlp: Mlp::with_activation(in_dim, &cfg.disc_hidden, 1, cfg.disc_activation, device),
        }
    }

    /// Input width.
    pub fn in_dim(&self) -> usize {
        self.mlp.in_dim
    }

    /// Score: `[B, in] -> [B, 1]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.mlp.forward(x)
    }

    /// `d score_b / d x_b` per row: `[B, in] -> [B, in]`, from ordinary ops.
    pub fn input_grad(&self, x: Tensor<2>) -> Tensor<2> {
        let [b, _] = x.dims();
        let ones = Tensor::<2>::ones([b, 1], &x.device()); // [B, 1]
        self.mlp.input_vjp(x, ones) // [B, in]
    }

    /// Gradient penalty `mean_b sum_i (d score_b / d x_bi)^2`, `[1]`. Differentiable with
    /// respect to the parameters (not to `x`; `x` is data).
    pub fn gradient_penalty(&self, x: Tensor<2>) -> Tensor<1> {
        self.input_grad(x).square().sum_dim(1).mean() // [1]
    }

    /// Squared L2 norm of the head's weight, `[1]` (AMP practice puts weight decay on the
    /// head; add `coef * head_l2()` to the loss for that).
    pub fn head_l2(&self) -> Tensor<1> {
        let head = self
            .mlp
            .layers
            .last()
            .expect("an Mlp has at least one layer");
        head.weight.val().square().sum() // [1]
    }
}

/// LSGAN discriminator loss with targets +1 (reference) and -1 (policy):
/// `0.5 * (mean (d_ref - 1)^2 + mean (d_policy + 1)^2)`. `d_ref [B_r, 1]`, `d_policy [B_p, 1]`
/// -> `[1]`.
pub fn lsgan_loss(d_ref: Tensor<2>, d_policy: Tensor<2>) -> Tensor<1> {
    let real = d_ref.sub_scalar(1.0).square().mean(); // [1]
    let fake = d_policy.add_scalar(1.0).square().mean(); // [1]
    (real + fake).mul_scalar(0.5)
}

/// Style reward of one score: `alpha * max(0, 1 - (d - 1)^2 / 4)`.
pub fn style_reward_one(d: f32, alpha: f32) -> f32 {
    alpha * (1.0 - 0.25 * (d - 1.0) * (d - 1.0)).max(0.0)
}

/// Style rewards of a batch of scores (see [`style_reward_one`]).
pub fn style_reward(d: &[f32], alpha: f32) -> Vec<f32> {
    d.iter().map(|&x| style_reward_one(x, alpha)).collect()
}

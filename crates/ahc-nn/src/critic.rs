//! Critics: one value MLP per reward group.
//!
//! - [`Critic`]: `[B, in] -> [B, 1]`
//! - [`Critics`]: N independent critics on the same input, `[B, in] -> [B, N]` (column `i` is
//!   reward group `i`'s value). Parameter names: `critics.{i}.mlp.layers.{j}.*`.

use burn::prelude::*;

use crate::config::NetConfig;
use crate::mlp::Mlp;

/// A state-value network.
#[derive(Module, Debug)]
pub struct Critic {
    /// `[B, in] -> [B, 1]`.
    pub mlp: Mlp,
}

impl Critic {
    /// A critic with `cfg.critic_hidden` on inputs of width `in_dim`.
    pub fn new(cfg: &NetConfig, in_dim: usize, device: &Device) -> Self {
        Self {
            mlp: Mlp::with_activation(in_dim, &cfg.critic_hidden, 1, cfg.activation, device),
        }
    }

    /// `[B, in] -> [B, 1]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.mlp.forward(x)
    }
}

/// N independent critics (the paper's multi-critic: one per reward group).
#[derive(Module, Debug)]
pub struct Critics {
    /// The critics, one per reward group.
    pub critics: Vec<Critic>,
}

impl Critics {
    /// `n` critics of `cfg.critic_hidden` on inputs of width `in_dim`.
    pub fn new(cfg: &NetConfig, in_dim: usize, n: usize, device: &Device) -> Self {
        assert!(n > 0, "Critics: need at least one critic");
        Self {
            critics: (0..n).map(|_| Critic::new(cfg, in_dim, device)).collect(),
        }
    }

    /// Number of critics.
    pub fn len(&self) -> usize {
        self.critics.len()
    }

    /// Always false (there is at least one critic).
    pub fn is_empty(&self) -> bool {
        self.critics.is_empty()
    }

    /// `[B, in] -> [B, N]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let values = self
            .critics
            .iter()
            .map(|c| c.forward(x.clone())) // N x [B, 1]
            .collect();
        Tensor::cat(values, 1) // [B, N]
    }
}

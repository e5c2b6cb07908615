//! Mixture-of-experts student actor.
//!
//! ```text
//! obs [B, D] --expert_k--> mean_k [B, A]            (k = 1..K)
//! obs [B, D] --gate--> logits [B, K] --softmax--> w [B, K]
//! mean = sum_k w_k * mean_k  [B, A]
//! log_std [A] (learnable)
//! ```
//!
//! `D` is whatever the caller feeds: the current proprioception, or a flattened proprioception
//! history (a wider input). Parameter names: `experts.{k}.layers.{i}.*`, `gate.layers.{i}.*`,
//! `log_std`.

use burn::module::Param;
use burn::prelude::*;
use burn::tensor::activation::softmax;

use crate::config::NetConfig;
use crate::mlp::Mlp;

/// The distilled multi-behavior policy of the paper.
#[derive(Module, Debug)]
pub struct MoeActor {
    /// K experts, each `[B, input_dim] -> [B, action_dim]`.
    pub experts: Vec<Mlp>,
    /// Gate, `[B, input_dim] -> [B, K]` logits.
    pub gate: Mlp,
    /// Log standard deviation of each action, `[A]`.
    pub log_std: Param<Tensor<1>>,
    /// Input width.
    pub input_dim: usize,
    /// Number of actions.
    pub action_dim: usize,
}

impl MoeActor {
    /// `cfg.moe_experts` experts of `cfg.expert_hidden` and a gate of `cfg.gate_hidden`.
    pub fn new(cfg: &NetConfig, input_dim: usize, action_dim: usize, device: &Device) -> Self {
        assert!(cfg.moe_experts > 0, "MoeActor: need at least one expert");
        let experts = (0..cfg.moe_experts)
            .map(|_| {
                Mlp::with_activation(
                    input_dim,
                    &cfg.expert_hidden,
                    action_dim,
                    cfg.activation,
                    device,
                )
            })
            .collect();
        let gate = Mlp::with_activation(
            input_dim,
            &cfg.gate_hidden,
            cfg.moe_experts,
            cfg.activation,
            device,
        );
        let log_std = Tensor::<1>::full([action_dim], cfg.init_log_std(), device);
        Self {
            experts,
            gate,
            log_std: Param::from_tensor(log_std),
            input_dim,
            action_dim,
        }
    }

    /// Number of experts K.
    pub fn num_experts(&self) -> usize {
        self.experts.len()
    }

    /// Gate weights: `[B, D] -> [B, K]`, each row summing to 1.
    pub fn gate_weights(&self, obs: Tensor<2>) -> Tensor<2> {
        softmax(self.gate.forward(obs), 1) // [B, K]
    }

    /// `obs [B, D]` -> `(mean [B, A], gate weights [B, K])`.
    pub fn forward(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let w = self.gate_weights(obs.clone()); // [B, K]
        let means: Vec<Tensor<2>> = self
            .experts
            .iter()
            .map(|e| e.forward(obs.clone())) // K x [B, A]
            .collect();
        let stacked: Tensor<3> = Tensor::stack(means, 1); // [B, K, A]
        let weighted = stacked * w.clone().unsqueeze_dim::<3>(2); // [B, K, A]
        let mean = weighted.sum_dim(1).squeeze_dim::<2>(1); // [B, A]
        (mean, w)
    }

    /// `log_std`, `[A]`.
    pub fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }

    /// `exp(log_std)`, `[A]`.
    pub fn std(&self) -> Tensor<1> {
        self.log_std.val().exp()
    }
}

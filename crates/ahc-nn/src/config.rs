//! Network sizes: the paper's (appendix B) and a smaller CPU preset.
//!
//! Only hidden sizes live here; input and output widths (observation, history, action
//! dimensions) are given by the caller when a network is built, because they depend on the task
//! (e.g. whether privileged inputs are appended).

use serde::{Deserialize, Serialize};

use crate::activation::Activation;
use crate::error::{NnError, Result};

/// Hidden sizes and activations of every network of AHC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NetConfig {
    /// Teacher history encoder hidden sizes (paper: 1024-512-128).
    pub encoder_hidden: Vec<usize>,
    /// Width of the history latent (paper: 64).
    pub latent_dim: usize,
    /// Teacher actor hidden sizes, on `latent ++ obs` (paper: 512-256-128).
    pub actor_hidden: Vec<usize>,
    /// Critic hidden sizes, one such MLP per reward group (paper: 512-256).
    pub critic_hidden: Vec<usize>,
    /// Number of experts of the student MoE actor (paper: 2).
    pub moe_experts: usize,
    /// Hidden sizes of each expert (paper: 512-256-128).
    pub expert_hidden: Vec<usize>,
    /// Hidden sizes of the gate MLP (paper: 512-256-128).
    pub gate_hidden: Vec<usize>,
    /// AMP discriminator hidden sizes (AMP practice: 1024-512).
    pub disc_hidden: Vec<usize>,
    /// Activation of the actors, critics, encoder and gate (paper: ELU).
    pub activation: Activation,
    /// Activation of the discriminator. ELU here: AMP_for_hardware uses ReLU/LeakyReLU, but a
    /// smooth activation makes the hand-written input gradient differentiable everywhere, so the
    /// gradient penalty has a well-defined parameter gradient and finite differences check it.
    pub disc_activation: Activation,
    /// Initial standard deviation of the Gaussian policies (rsl_rl's `init_noise_std`, 1.0).
    /// Stored as `log_std = ln(init_std)`.
    pub init_std: f32,
}

impl NetConfig {
    /// The paper's sizes (appendix B) with ELU everywhere and an initial std of 1.0.
    pub fn paper() -> Self {
        Self {
            encoder_hidden: vec![1024, 512, 128],
            latent_dim: 64,
            actor_hidden: vec![512, 256, 128],
            critic_hidden: vec![512, 256],
            moe_experts: 2,
            expert_hidden: vec![512, 256, 128],
            gate_hidden: vec![512, 256, 128],
            disc_hidden: vec![1024, 512],
            activation: Activation::Elu,
            disc_activation: Activation::Elu,
            init_std: 1.0,
        }
    }

    /// Smaller networks for CPU training (the paper's sizes cost more CPU per PPO epoch than
    /// the simulation; see design/measurements.md).
    pub fn cpu() -> Self {
        Self {
            encoder_hidden: vec![256, 128],
            latent_dim: 32,
            actor_hidden: vec![256, 128, 64],
            critic_hidden: vec![256, 128],
            moe_experts: 2,
            expert_hidden: vec![256, 128, 64],
            gate_hidden: vec![128, 64],
            disc_hidden: vec![256, 128],
            activation: Activation::Elu,
            disc_activation: Activation::Elu,
            init_std: 1.0,
        }
    }

    /// Checks that every size is positive and the std is finite and positive.
    pub fn validate(&self) -> Result<()> {
        let lists = [
            ("encoder_hidden", &self.encoder_hidden),
            ("actor_hidden", &self.actor_hidden),
            ("critic_hidden", &self.critic_hidden),
            ("expert_hidden", &self.expert_hidden),
            ("gate_hidden", &self.gate_hidden),
            ("disc_hidden", &self.disc_hidden),
        ];
        for (name, list) in lists {
            if list.contains(&0) {
                return Err(NnError::InvalidConfig(format!(
                    "{name} = {list:?} has a zero-width layer"
                )));
            }
        }
        if self.latent_dim == 0 {
            return Err(NnError::InvalidConfig("latent_dim must be > 0".into()));
        }
        if self.moe_experts == 0 {
            return Err(NnError::InvalidConfig("moe_experts must be > 0".into()));
        }
        if !(self.init_std.is_finite() && self.init_std > 0.0) {
            return Err(NnError::InvalidConfig(format!(
                "init_std must be finite and > 0, found {}",
                self.init_std
            )));
        }
        Ok(())
    }

    /// `ln(init_std)`, the initial value of every `log_std` parameter.
    pub fn init_log_std(&self) -> f32 {
        self.init_std.ln()
    }
}

impl Default for NetConfig {
    fn default() -> Self {
        Self::paper()
    }
}

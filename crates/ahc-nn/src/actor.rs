//! Teacher actor: a history encoder and an actor MLP, with a learnable diagonal std.
//!
//! ```text
//! history [B, H*D] --encoder--> latent [B, L]
//! cat(latent, obs [B, D_in]) [B, L + D_in] --actor--> mean [B, A]
//! log_std [A] (learnable, state independent)
//! ```
//!
//! `D_in` is whatever the caller feeds as the current observation: proprioception (69), or
//! proprioception with the privileged inputs appended. Parameter names: `encoder.layers.{i}.*`,
//! `actor.layers.{i}.*`, `log_std`.

use burn::module::Param;
use burn::prelude::*;

use crate::config::NetConfig;
use crate::mlp::Mlp;

/// `f(t)` as a new leaf of the autodiff graph that requires its gradient as the parameter `t`
/// did (a computed value would send its gradient back to the old parameter).
fn remapped<const D: usize>(t: Tensor<D>, f: impl FnOnce(Tensor<D>) -> Tensor<D>) -> Tensor<D> {
    let require_grad = t.is_require_grad();
    f(t).detach().set_require_grad(require_grad)
}

/// The teacher policy of the paper.
#[derive(Module, Debug)]
pub struct TeacherActor {
    /// History encoder, `[B, history_dim] -> [B, latent_dim]`.
    pub encoder: Mlp,
    /// Actor, `[B, latent_dim + actor_in] -> [B, action_dim]`.
    pub actor: Mlp,
    /// Log standard deviation of each action, `[A]`.
    pub log_std: Param<Tensor<1>>,
    /// Width of the flattened history (`history_len * obs_dim`).
    pub history_dim: usize,
    /// Width of the current observation fed beside the latent.
    pub actor_in: usize,
    /// Number of actions (20 for the G1).
    pub action_dim: usize,
}

impl TeacherActor {
    /// Builds a teacher with `cfg`'s sizes. `history_dim` is `history_len * obs_dim`; `actor_in`
    /// is the width of the current observation (with any privileged part the caller appends).
    pub fn new(
        cfg: &NetConfig,
        history_dim: usize,
        actor_in: usize,
        action_dim: usize,
        device: &Device,
    ) -> Self {
        let encoder = Mlp::with_activation(
            history_dim,
            &cfg.encoder_hidden,
            cfg.latent_dim,
            cfg.activation,
            device,
        );
        let actor = Mlp::with_activation(
            cfg.latent_dim + actor_in,
            &cfg.actor_hidden,
            action_dim,
            cfg.activation,
            device,
        );
        let log_std = Tensor::<1>::full([action_dim], cfg.init_log_std(), device);
        Self {
            encoder,
            actor,
            log_std: Param::from_tensor(log_std),
            history_dim,
            actor_in,
            action_dim,
        }
    }

    /// History latent: `[B, history_dim] -> [B, latent_dim]`.
    pub fn latent(&self, history: Tensor<2>) -> Tensor<2> {
        self.encoder.forward(history)
    }

    /// Action mean: `history [B, history_dim]`, `obs [B, actor_in]` -> `[B, action_dim]`.
    pub fn forward(&self, history: Tensor<2>, obs: Tensor<2>) -> Tensor<2> {
        let latent = self.latent(history); // [B, L]
        let x = Tensor::cat(vec![latent, obs], 1); // [B, L + D_in]
        self.actor.forward(x) // [B, A]
    }

    /// `log_std`, `[A]`.
    pub fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }

    /// `exp(log_std)`, `[A]`.
    pub fn std(&self) -> Tensor<1> {
        self.log_std.val().exp()
    }

    /// The same policy in action units `k` times smaller: the mean (the output layer's weights
    /// and bias) and the std are multiplied by `k > 0`. The inputs that carry the last action
    /// grow by `k` as well; the caller rescales their normalizer
    /// ([`crate::RunningNorm::scale_features`]).
    pub fn scale_actions(self, k: f32) -> Self {
        assert!(
            k > 0.0 && k.is_finite(),
            "TeacherActor::scale_actions: factor {k}"
        );
        let mut actor = self.actor;
        let out = actor.layers.pop().expect("an MLP has an output layer");
        actor.layers.push(burn::nn::Linear {
            weight: out.weight.map(|w| remapped(w, |w| w.mul_scalar(k))),
            bias: out
                .bias
                .map(|b| b.map(|b| remapped(b, |b| b.mul_scalar(k)))),
        });
        Self {
            actor,
            log_std: self.log_std.map(|l| remapped(l, |l| l.add_scalar(k.ln()))),
            ..self
        }
    }
}

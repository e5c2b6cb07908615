//! The stage-1 teacher as a PPO [`ActorCritic`]: `TeacherActor` (history encoder + actor, learnable
//! std) and one critic per reward group, trained with Adam on the autodiff `flex` device.
//!
//! # Inputs (from `ahc_rl::teacher_env::TeacherEnv`)
//! - actor obs `[N, H*69 + 69 + 51]`: history, proprioception, privileged, each normalized by a
//!   running normalizer (updated while collecting);
//! - critic obs `[N, 69 + 51]`.
//!
//! # Loss (per minibatch, `M` samples)
//! `ratio = exp(log pi(a) - log pi_old(a))`,
//! `L = -mean(min(ratio A, clip(ratio, 1 -+ eps) A)) + c_v sum_g mean(max((V_g - R_g)^2,
//! (V_old + clip(V_g - V_old, -+eps) - R_g)^2)) - c_e H(pi)`; gradients clipped by norm.
//! Actions are sampled in Rust from the run's seeded generator (not burn's), so a run is
//! reproducible.

use ahc_nn::{Critics, NetConfig, RunningNorm, TeacherActor, gaussian};
use ahc_rl::ppo::{ActOut, ActorCritic, Minibatch, PpoConfig, UpdateStats};
use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use rand::Rng;

use crate::tensors::{t1, t2, vals};

/// Actor and critics in one module, so one optimizer steps both.
#[derive(Module, Debug)]
pub struct TeacherModel {
    pub actor: TeacherActor,
    pub critics: Critics,
}

/// The teacher actor-critic with its optimizer and normalizers.
pub struct TeacherAc {
    pub model: Option<TeacherModel>,
    pub optim: ModuleOptimizer,
    pub actor_norm: RunningNorm,
    pub critic_norm: RunningNorm,
    /// Statistics gathered during the current rollout; they replace the ones in use at the start
    /// of the next rollout, so one iteration (collection and update) normalizes one way and the
    /// stored log-probabilities stay consistent with the update's.
    pending_actor_norm: RunningNorm,
    pending_critic_norm: RunningNorm,
    history_dim: usize,
    actor_in: usize,
    critic_dim: usize,
    action_dim: usize,
    groups: usize,
    device: Device,
    /// log std at the start of the rollout (for the KL of the adaptive learning rate).
    rollout_log_std: Vec<f32>,
    /// Inference copy of the model for the rollout (no autodiff).
    inference: Option<TeacherModel>,
}

/// Builds the teacher for an env with these widths.
pub fn teacher(
    net: &NetConfig,
    history_dim: usize,
    actor_in: usize,
    critic_dim: usize,
    action_dim: usize,
    groups: usize,
    max_grad_norm: f32,
) -> TeacherAc {
    let device = ahc_nn::autodiff_device();
    let model = TeacherModel {
        actor: TeacherActor::new(net, history_dim, actor_in, action_dim, &device),
        critics: Critics::new(net, critic_dim, groups, &device),
    };
    let optim = AdamConfig::new()
        .with_grad_clipping(Some(GradientClippingConfig::Norm(max_grad_norm)))
        .init();
    let rollout_log_std = vals(model.actor.log_std());
    TeacherAc {
        model: Some(model),
        optim,
        actor_norm: RunningNorm::new(history_dim + actor_in),
        critic_norm: RunningNorm::new(critic_dim),
        pending_actor_norm: RunningNorm::new(history_dim + actor_in),
        pending_critic_norm: RunningNorm::new(critic_dim),
        history_dim,
        actor_in,
        critic_dim,
        action_dim,
        groups,
        device,
        rollout_log_std,
        inference: None,
    }
}

impl TeacherAc {
    fn model(&self) -> &TeacherModel {
        self.model
            .as_ref()
            .expect("the model is only taken during an optimizer step")
    }

    /// Makes the pending statistics equal to the ones in use (after loading a checkpoint).
    pub fn sync_pending_norms(&mut self) {
        self.pending_actor_norm = self.actor_norm.clone();
        self.pending_critic_norm = self.critic_norm.clone();
    }

    /// The actor's std per action.
    pub fn action_std(&self) -> Vec<f32> {
        vals(self.model().actor.std())
    }

    fn actor_forward(
        &self,
        m: &TeacherModel,
        obs: &[f32],
        rows: usize,
        device: &Device,
    ) -> Tensor<2> {
        let x = t2(obs, rows, self.history_dim + self.actor_in, device);
        let hist = x.clone().slice([0..rows, 0..self.history_dim]);
        let cur = x.slice([0..rows, self.history_dim..self.history_dim + self.actor_in]);
        m.actor.forward(hist, cur) // [rows, A]
    }
}

fn box_muller(rng: &mut dyn rand::RngCore) -> f32 {
    let u1: f64 = rng.random::<f64>().max(1e-12);
    let u2: f64 = rng.random();
    ((-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()) as f32
}

impl ActorCritic for TeacherAc {
    fn act(
        &mut self,
        actor_obs: &[f32],
        critic_obs: &[f32],
        rng: &mut dyn rand::RngCore,
    ) -> ActOut {
        let n = actor_obs.len() / (self.history_dim + self.actor_in);
        if self.inference.is_none() {
            // A new rollout: take the statistics gathered so far, then the inference copy.
            self.actor_norm = self.pending_actor_norm.clone();
            self.critic_norm = self.pending_critic_norm.clone();
        }
        self.pending_actor_norm.update(actor_obs);
        self.pending_critic_norm.update(critic_obs);
        let mut a = actor_obs.to_vec();
        self.actor_norm.normalize(&mut a);
        let mut c = critic_obs.to_vec();
        self.critic_norm.normalize(&mut c);
        if self.inference.is_none() {
            self.inference = Some(self.model().valid());
            self.rollout_log_std = vals(self.model().actor.log_std());
        }
        let dev = ahc_nn::device();
        let m = self.inference.as_ref().expect("set above");
        let mean = vals(self.actor_forward(m, &a, n, &dev)); // [N, A]
        let values = vals(m.critics.forward(t2(&c, n, self.critic_dim, &dev))); // [N, G]
        let log_std = &self.rollout_log_std;
        let mut actions = vec![0.0f32; n * self.action_dim];
        let mut log_prob = vec![0.0f32; n];
        for i in 0..n {
            let mut lp = 0.0f32;
            for k in 0..self.action_dim {
                let z = box_muller(rng);
                actions[i * self.action_dim + k] =
                    mean[i * self.action_dim + k] + log_std[k].exp() * z;
                lp += -0.5 * z * z - log_std[k] - gaussian::HALF_LN_2PI;
            }
            log_prob[i] = lp;
        }
        ActOut {
            actions,
            mean,
            log_prob,
            values,
        }
    }

    fn values(&mut self, critic_obs: &[f32]) -> Vec<f32> {
        let n = critic_obs.len() / self.critic_dim;
        let mut c = critic_obs.to_vec();
        self.critic_norm.normalize(&mut c);
        let dev = ahc_nn::device();
        let x = t2(&c, n, self.critic_dim, &dev);
        match &self.inference {
            Some(m) => vals(m.critics.forward(x)),
            None => vals(self.model().valid().critics.forward(x)),
        }
    }

    fn update(&mut self, mb: &Minibatch, cfg: &PpoConfig, lr: f64) -> UpdateStats {
        // The rollout is over: the next `act` takes a fresh inference copy.
        self.inference = None;
        let dev = self.device.clone();
        let m_rows = mb.advantages.len();
        let mut a = mb.actor_obs.clone();
        self.actor_norm.normalize(&mut a);
        let mut c = mb.critic_obs.clone();
        self.critic_norm.normalize(&mut c);
        let model = self.model.take().expect("model present");

        let mean = self.actor_forward(&model, &a, m_rows, &dev); // [M, A]
        let log_std = model.actor.log_std(); // [A]
        let actions = t2(&mb.actions, m_rows, self.action_dim, &dev);
        let lp = gaussian::log_prob(mean.clone(), log_std.clone(), actions); // [M]
        let ratio = (lp - t1(&mb.old_log_prob, &dev)).exp(); // [M]
        let adv = t1(&mb.advantages, &dev); // [M]
        let s1 = ratio.clone() * adv.clone();
        let s2 = ratio.clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
        let surrogate = -s1.min_pair(s2).mean(); // [1]

        let values = model.critics.forward(t2(&c, m_rows, self.critic_dim, &dev)); // [M, G]
        let returns = t2(&mb.returns, m_rows, self.groups, &dev);
        let old_v = t2(&mb.old_values, m_rows, self.groups, &dev);
        let err = (values.clone() - returns.clone()).square(); // [M, G]
        let per_group = if cfg.clipped_value_loss {
            let clipped = old_v.clone() + (values - old_v).clamp(-cfg.clip, cfg.clip);
            err.max_pair((clipped - returns).square()).mean_dim(0) // [1, G]
        } else {
            err.mean_dim(0)
        };
        let value_loss = per_group.clone().sum(); // [1]
        let entropy = gaussian::entropy(log_std.clone()); // [1]
        let loss = surrogate.clone() + value_loss.mul_scalar(cfg.value_coef)
            - entropy.clone().mul_scalar(cfg.entropy_coef);

        let old_ls = t1(&self.rollout_log_std, &dev);
        let old_mean = t2(&mb.old_mean, m_rows, self.action_dim, &dev);
        let kl = gaussian::kl(old_mean, old_ls, mean.detach(), log_std.detach()).mean();

        let grads = GradientsParams::from_grads(loss.backward(), &model);
        let model = self.optim.step(lr, model, grads);
        self.model = Some(model);
        UpdateStats {
            surrogate_loss: f64::from(vals(surrogate)[0]),
            value_loss: vals(per_group).into_iter().map(f64::from).collect(),
            entropy: f64::from(vals(entropy)[0]),
            kl: f64::from(vals(kl)[0]),
        }
    }
}

//! The stage-1 teacher as a PPO [`ActorCritic`]: `TeacherActor` (history encoder + actor, learnable
//! std) and one critic per reward group, trained with Adam on the autodiff `flex` device.
//!
//! # Inputs (from `crate::teacher_env::TeacherEnv`)
//! - actor obs `[N, H*69 + 69 + 51]`: history, proprioception, privileged, each normalized by a
//!   running normalizer (updated while collecting), the randomized privileged values' std
//!   floored at their ranges' (`TeacherAc::floor_privileged`);
//! - critic obs `[N, 69 + 51]`.
//!
//! # Loss (per minibatch, `M` samples)
//! `ratio = exp(log pi(a) - log pi_old(a))`,
//! `L = -mean(min(ratio A, clip(ratio, 1 -+ eps) A)) + c_v sum_g mean(max((V_g - R_g)^2,
//! (V_old + clip(V_g - V_old, -+eps) - R_g)^2)) - c_e H(pi)`; gradients clipped by norm.
//! Actions are sampled in Rust from the run's seeded generator (not burn's), so a run is
//! reproducible.

use crate::error::{Result, TrainError};
use ahc_env::randomization::RandomizationConfig;
use ahc_nn::{Critics, NetConfig, RunningNorm, TeacherActor};
use ahc_rl::ppo::{ActOut, ActorCritic, Minibatch, PpoConfig, UpdateStats};
use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

use crate::ppo_loss::{ppo_loss, sample_actions};
use crate::tensors::{t2, vals};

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
    device: Device,
    /// log std at the start of the rollout (for the KL of the adaptive learning rate).
    rollout_log_std: Vec<f32>,
    /// Inference copy of the model for the rollout (no autodiff).
    inference: Option<TeacherModel>,
    /// Each minibatch is cut into this many shards whose gradients are computed on as many
    /// threads and summed into one Adam step (the same step as one shard up to float
    /// rounding). A number of the config, not of the machine, so a run reproduces anywhere.
    pub update_shards: usize,
    /// Weights and optimizer state before the latest minibatch step, to take it back when the
    /// next minibatch finds the KL past `ppo.max_kl` (one Adam step has moved this policy from
    /// KL 0 to 189 and wrecked it).
    before_last_step: Option<(TeacherModel, ModuleOptimizer)>,
    /// Least std per feature of the actor and critic normalizers (empty: none): see
    /// [`TeacherAc::floor_privileged`].
    actor_floor: Vec<f64>,
    critic_floor: Vec<f64>,
}

/// Least std per feature for a row of `width` values that ends with the privileged
/// observation: [`ahc_env::obs::privileged_std_floor`] of `r` on it, 0 before it.
///
/// # Panics
/// If `width` is shorter than the privileged observation.
pub fn privileged_floor(width: usize, r: &RandomizationConfig) -> Vec<f64> {
    let p = ahc_env::obs::PRIVILEGED_DIM;
    assert!(
        width >= p,
        "a row of {width} cannot end with {p} privileged values"
    );
    let mut floor = vec![0.0; width];
    floor[width - p..].copy_from_slice(&ahc_env::obs::privileged_std_floor(r));
    floor
}

/// Builds the teacher for an env with these widths, its weights drawn from `seed`.
pub fn teacher(
    net: &NetConfig,
    history_dim: usize,
    actor_in: usize,
    critic_dim: usize,
    action_dim: usize,
    groups: usize,
    max_grad_norm: f32,
    seed: u64,
) -> TeacherAc {
    let device = ahc_nn::autodiff_device();
    // Seeded from the run's seed, not burn's process-global generator: one seed, one run.
    let model = ahc_nn::flat::seeded_init(
        TeacherModel {
            actor: TeacherActor::new(net, history_dim, actor_in, action_dim, &device),
            critics: Critics::new(net, critic_dim, groups, &device),
        },
        crate::init_seed(seed, "teacher"),
    );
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
        device,
        rollout_log_std,
        inference: None,
        update_shards: 1,
        before_last_step: None,
        actor_floor: Vec::new(),
        critic_floor: Vec::new(),
    }
}

impl TeacherAc {
    fn model(&self) -> &TeacherModel {
        self.model
            .as_ref()
            .expect("the model is only taken during an optimizer step")
    }

    /// Floors the normalizers' std on the privileged values a randomization draws at the std of
    /// their configured ranges in `r`, so a parameter that stayed nominal while the statistics
    /// were gathered does not read as a hundredfold deviation once it varies (the rows end
    /// with the privileged observation; `privileged_floor`).
    pub fn floor_privileged(&mut self, r: &RandomizationConfig) {
        self.actor_floor = privileged_floor(self.history_dim + self.actor_in, r);
        self.critic_floor = privileged_floor(self.critic_dim, r);
    }

    /// Makes the pending statistics equal to the ones in use (after loading a checkpoint).
    pub fn sync_pending_norms(&mut self) {
        self.pending_actor_norm = self.actor_norm.clone();
        self.pending_critic_norm = self.critic_norm.clone();
    }

    /// The statistics gathered for the next rollout (actor, critic): what a resumed run
    /// needs besides the ones in use ([`Self::sync_pending_norms`] approximates them by those).
    pub fn pending_norms(&self) -> [&RunningNorm; 2] {
        [&self.pending_actor_norm, &self.pending_critic_norm]
    }

    /// Puts back saved [`Self::pending_norms`]; errors on a width that does not fit.
    pub fn set_pending_norms(&mut self, actor: RunningNorm, critic: RunningNorm) -> Result<()> {
        if actor.dim != self.actor_norm.dim || critic.dim != self.critic_norm.dim {
            return Err(TrainError::Shape(format!(
                "pending normalizers of widths {} and {}, expected {} and {}",
                actor.dim, critic.dim, self.actor_norm.dim, self.critic_norm.dim
            )));
        }
        self.pending_actor_norm = actor;
        self.pending_critic_norm = critic;
        Ok(())
    }

    /// The actor's std per action.
    pub fn action_std(&self) -> Vec<f32> {
        vals(self.model().actor.std())
    }

    /// Mean actions `[N, A]` for raw actor rows `[N, history_dim + actor_in]` (normalized
    /// here with the statistics in use).
    pub fn mean(&self, actor_obs: &[f32]) -> Vec<f32> {
        let n = actor_obs.len() / (self.history_dim + self.actor_in);
        let mut x = actor_obs.to_vec();
        self.actor_norm.normalize_floored(&mut x, &self.actor_floor);
        let m = self.model().valid();
        vals(self.actor_forward(&m, &x, n, &ahc_nn::device()))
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

impl TeacherAc {
    /// The gradient of `weight` x the PPO loss of `mb` (normalized rows) and the loss's parts.
    fn shard_gradient(
        &self,
        model: &TeacherModel,
        mb: &Minibatch,
        cfg: &PpoConfig,
        weight: f32,
    ) -> (GradientsParams, UpdateStats) {
        let dev = self.device.clone();
        let m_rows = mb.advantages.len();
        let mean = self.actor_forward(model, &mb.actor_obs, m_rows, &dev); // [M, A]
        let values = model
            .critics
            .forward(t2(&mb.critic_obs, m_rows, self.critic_dim, &dev)); // [M, G]
        let (loss, stats) = ppo_loss(
            mean,
            model.actor.log_std(),
            values,
            mb,
            cfg,
            &self.rollout_log_std,
        );
        let loss = if weight == 1.0 {
            loss
        } else {
            loss.mul_scalar(weight)
        };
        (GradientsParams::from_grads(loss.backward(), model), stats)
    }
}

/// `stats` scaled by `w` (a shard's share of the minibatch).
fn scale_stats(stats: &mut UpdateStats, w: f32) {
    let w = f64::from(w);
    stats.surrogate_loss *= w;
    stats.entropy *= w;
    stats.kl *= w;
    stats.value_loss.iter_mut().for_each(|v| *v *= w);
}

/// `acc += w * stats`.
fn add_stats(acc: &mut UpdateStats, stats: &UpdateStats, w: f32) {
    let w = f64::from(w);
    acc.surrogate_loss += w * stats.surrogate_loss;
    acc.entropy += w * stats.entropy;
    acc.kl += w * stats.kl;
    for (a, b) in acc.value_loss.iter_mut().zip(&stats.value_loss) {
        *a += w * b;
    }
}

impl ActorCritic for TeacherAc {
    /// A teacher's update has nothing that can fail (one process, no exchange).
    type Error = String;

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
        self.actor_norm.normalize_floored(&mut a, &self.actor_floor);
        let mut c = critic_obs.to_vec();
        self.critic_norm
            .normalize_floored(&mut c, &self.critic_floor);
        if self.inference.is_none() {
            self.inference = Some(self.model().valid());
            self.rollout_log_std = vals(self.model().actor.log_std());
        }
        let dev = ahc_nn::device();
        let m = self.inference.as_ref().expect("set above");
        let mean = vals(self.actor_forward(m, &a, n, &dev)); // [N, A]
        let values = vals(m.critics.forward(t2(&c, n, self.critic_dim, &dev))); // [N, G]
        let (actions, log_prob) = sample_actions(&mean, &self.rollout_log_std, rng);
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
        self.critic_norm
            .normalize_floored(&mut c, &self.critic_floor);
        let dev = ahc_nn::device();
        let x = t2(&c, n, self.critic_dim, &dev);
        match &self.inference {
            Some(m) => vals(m.critics.forward(x)),
            None => vals(self.model().valid().critics.forward(x)),
        }
    }

    fn update(&mut self, mb: &Minibatch, cfg: &PpoConfig, lr: f64) -> Result<UpdateStats, String> {
        // The rollout is over: the next `act` takes a fresh inference copy.
        self.inference = None;
        let m_rows = mb.advantages.len();
        let mut normalized = Minibatch::rows(mb, 0..m_rows);
        self.actor_norm
            .normalize_floored(&mut normalized.actor_obs, &self.actor_floor);
        self.critic_norm
            .normalize_floored(&mut normalized.critic_obs, &self.critic_floor);
        let model = self.model.take().expect("model present");

        // Shard k's loss is the mean over its rows times rows_k / M, so the shards' gradients
        // sum to the whole minibatch's.
        let shards = self.update_shards.clamp(1, m_rows.max(1));
        let bounds: Vec<std::ops::Range<usize>> = (0..shards)
            .map(|k| k * m_rows / shards..(k + 1) * m_rows / shards)
            .collect();
        let (mut grads, stats) = if shards == 1 {
            self.shard_gradient(&model, &normalized, cfg, 1.0)
        } else {
            let parts: Vec<(Minibatch, f32)> = bounds
                .iter()
                .map(|r| (normalized.rows(r.clone()), r.len() as f32 / m_rows as f32))
                .collect();
            let this = &*self;
            // Each thread gets a copy with fresh parameter tensors: two backward passes through
            // graphs that share parameter leaves (a plain clone) deadlock in burn's autodiff.
            let flat = ahc_nn::flat::flat_params(&model);
            let copies: Vec<TeacherModel> = parts[1..]
                .iter()
                .map(|_| {
                    ahc_nn::flat::set_flat_params(model.clone(), &flat)
                        .expect("one model, one parameter count")
                })
                .collect();
            let (first, others) = std::thread::scope(|s| {
                let handles: Vec<_> = parts[1..]
                    .iter()
                    .zip(copies)
                    .map(|((part, w), copy)| {
                        s.spawn(move || {
                            let (g, st) = this.shard_gradient(&copy, part, cfg, *w);
                            (ahc_nn::flat::flat_grads(&copy, &g), st)
                        })
                    })
                    .collect();
                let first = this.shard_gradient(&model, &parts[0].0, cfg, parts[0].1);
                let others: Vec<(Vec<f32>, UpdateStats)> = handles
                    .into_iter()
                    .map(|h| h.join().expect("an update shard's thread panicked"))
                    .collect();
                (first, others)
            });
            let (mut grads, mut stats) = first;
            let mut sum = ahc_nn::flat::flat_grads(&model, &grads);
            scale_stats(&mut stats, parts[0].1);
            for ((g, st), (_, w)) in others.into_iter().zip(&parts[1..]) {
                sum.iter_mut().zip(&g).for_each(|(a, b)| *a += b);
                add_stats(&mut stats, &st, *w);
            }
            ahc_nn::flat::set_flat_grads(&model, &mut grads, &sum)
                .expect("one model, one parameter count");
            (grads, stats)
        };
        let mut stats = stats;
        if cfg.max_kl > 0.0 && stats.kl > cfg.max_kl {
            // `stats.kl` is measured before this step: the previous one crossed the bound.
            match self.before_last_step.take() {
                Some((m, o)) => {
                    self.model = Some(m);
                    self.optim = o;
                    stats.undone = true;
                }
                None => self.model = Some(model),
            }
            return Ok(stats);
        }
        if cfg.max_kl > 0.0 {
            self.before_last_step = Some((model.clone(), self.optim.clone()));
        }
        let model = self.optim.step(lr, model, std::mem::take(&mut grads));
        self.model = Some(model);
        Ok(stats)
    }
}

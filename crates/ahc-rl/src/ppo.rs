//! PPO (Schulman et al. 2017) as a driver over any [`ActorCritic`]: collect `steps_per_env`
//! steps of every env, GAE per reward group, the multi-critic advantage, then `epochs` passes of
//! `minibatches` shuffled minibatches, with the learning rate adapted to the KL (rsl_rl's rule).
//! The network side (forward, clipped surrogate, value loss, backward, Adam) is the
//! `ActorCritic`'s; this file holds everything that is plain bookkeeping.

use rand::Rng;
use rand::seq::SliceRandom;

use crate::advantage;
use crate::env::VecEnvironment;
use crate::gae::gae;
use crate::mirror::Mirror;
use crate::storage::{RolloutStorage, Transition, gather_rows};

/// The paper's PPO settings (appendix B) and rsl_rl's defaults where the paper is silent.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Adam learning rate (initial, when adaptive).
    pub learning_rate: f64,
    /// Steps of a fixed rate, `[iteration, rate]` pairs with increasing iterations: at each
    /// pair's iteration the rate becomes its rate and stays so (before the first pair:
    /// `learning_rate`); the step-back halving of `max_kl` grows back to the rate in force.
    /// Only with `adaptive_lr = false`. The shipped recovery teacher: `learning_rate = 3e-4`,
    /// `[[1161, 1e-4]]` (at 3e-4 its run lost rising at 1.5e7 env steps).
    pub learning_rate_schedule: Vec<(u64, f64)>,
    /// Steps per env per iteration.
    pub steps_per_env: usize,
    /// Passes over the batch per iteration.
    pub epochs: usize,
    /// Minibatches per pass.
    pub minibatches: usize,
    /// Discount.
    pub gamma: f32,
    /// GAE lambda.
    pub lambda: f32,
    /// Surrogate clip range.
    pub clip: f32,
    /// Value loss coefficient.
    pub value_coef: f32,
    /// Clip the value loss like the surrogate.
    pub clipped_value_loss: bool,
    /// Entropy bonus coefficient.
    pub entropy_coef: f32,
    /// Gradient norm clip.
    pub max_grad_norm: f32,
    /// Adapt the learning rate to keep the KL near `desired_kl` (rsl_rl: x1.5 / /1.5).
    pub adaptive_lr: bool,
    pub desired_kl: f64,
    /// Early stop (0 = off): the iteration's remaining minibatch steps are skipped once a
    /// minibatch's KL(rollout policy || current) exceeds this, so one iteration cannot move the
    /// policy arbitrarily far (SB3's and CleanRL's `target_kl`); an actor-critic that keeps
    /// its state before each step (the teacher) also takes back the step that crossed it. Measured: the cpu walk preset
    /// at a fixed rate 1e-3 ran at mean KL 0.1-0.2 for 800 iterations, then one iteration
    /// reached 2.7, the next 189, and the walker collapsed (time-outs 0.9 -> 0).
    ///
    /// A step taken back also halves the learning rate (down to 1e-5); at a fixed rate
    /// (`adaptive_lr = false`) each iteration without one grows it back by 1.5 up to
    /// `learning_rate`. Without this the next iteration tries the same step from the same
    /// state: the shipped walker, resumed at 1e-3, took no step in 33 iterations running (KL
    /// of the first step 0.5-20) and its time-outs fell 0.85 -> 0.3.
    pub max_kl: f64,
    /// Weight of each reward group in the multi-critic advantage (empty: all 1).
    pub group_weights: Vec<f32>,
    /// Symmetry augmentation: every minibatch row is followed by its left-right mirror image
    /// (ahc-rl's mirror.rs, with the maps the env supplies). Twice the rows per update, so
    /// about twice the update's time.
    pub symmetry: bool,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            learning_rate: 1e-3,
            learning_rate_schedule: Vec::new(),
            steps_per_env: 32,
            epochs: 5,
            minibatches: 4,
            gamma: 0.99,
            lambda: 0.95,
            clip: 0.2,
            value_coef: 1.0,
            clipped_value_loss: true,
            entropy_coef: 0.01,
            max_grad_norm: 1.0,
            adaptive_lr: true,
            desired_kl: 0.01,
            max_kl: 0.0,
            group_weights: Vec::new(),
            symmetry: false,
        }
    }
}

impl PpoConfig {
    /// Errors name the field.
    pub fn validate(&self) -> Result<(), String> {
        let bad = |f: &str, v: String| Err(format!("ppo.{f} = {v}"));
        if self.learning_rate.is_nan() || self.learning_rate <= 0.0 {
            return bad("learning_rate", self.learning_rate.to_string());
        }
        let mut previous = None;
        for &(it, rate) in &self.learning_rate_schedule {
            if !(rate.is_finite() && rate > 0.0) || previous.is_some_and(|p| it <= p) {
                return bad(
                    "learning_rate_schedule",
                    format!("[{it}, {rate}]: each rate > 0, iterations increasing"),
                );
            }
            previous = Some(it);
        }
        if self.adaptive_lr && !self.learning_rate_schedule.is_empty() {
            return bad(
                "learning_rate_schedule",
                "set with adaptive_lr = true: a schedule fixes the rate; set adaptive_lr = false"
                    .into(),
            );
        }
        if self.steps_per_env == 0 || self.epochs == 0 || self.minibatches == 0 {
            return bad("steps_per_env / epochs / minibatches", "0".into());
        }
        if !(0.0..=1.0).contains(&self.gamma) || !(0.0..=1.0).contains(&self.lambda) {
            return bad(
                "gamma / lambda",
                format!("{} / {}", self.gamma, self.lambda),
            );
        }
        if self.clip.is_nan() || self.clip <= 0.0 {
            return bad("clip", self.clip.to_string());
        }
        Ok(())
    }

    /// The fixed rate in force at `iteration`: the last schedule pair at or before it, else
    /// `learning_rate`.
    pub fn learning_rate_at(&self, iteration: u64) -> f64 {
        self.learning_rate_schedule
            .iter()
            .rev()
            .find(|(it, _)| *it <= iteration)
            .map_or(self.learning_rate, |(_, rate)| *rate)
    }
}

/// What the actor-critic returns for a batch of observations.
pub struct ActOut {
    /// Sampled actions `[N, A]`.
    pub actions: Vec<f32>,
    /// Means `[N, A]`.
    pub mean: Vec<f32>,
    /// Log-probabilities of the sampled actions `[N]`.
    pub log_prob: Vec<f32>,
    /// Values per group `[N, G]`.
    pub values: Vec<f32>,
}

/// One minibatch for the loss, `M` samples.
pub struct Minibatch {
    pub actor_obs: Vec<f32>,
    pub critic_obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub old_log_prob: Vec<f32>,
    pub old_mean: Vec<f32>,
    /// Combined, normalized advantages `[M]`.
    pub advantages: Vec<f32>,
    /// Value targets `[M, G]`.
    pub returns: Vec<f32>,
    /// Values at collection `[M, G]` (for the clipped value loss).
    pub old_values: Vec<f32>,
    /// Weight of each row in the update's KL `[M]`; empty: all 1 (0 on the mirror images of
    /// [`crate::mirror::Mirror::augment`]).
    pub kl_weight: Vec<f32>,
}

impl Minibatch {
    /// Samples `rows` of this minibatch (contiguous), as a minibatch of their own.
    pub fn rows(&self, rows: std::ops::Range<usize>) -> Minibatch {
        let m = self.advantages.len();
        let cut = |d: &[f32]| {
            let w = d.len() / m;
            d[rows.start * w..rows.end * w].to_vec()
        };
        Minibatch {
            actor_obs: cut(&self.actor_obs),
            critic_obs: cut(&self.critic_obs),
            actions: cut(&self.actions),
            old_log_prob: cut(&self.old_log_prob),
            old_mean: cut(&self.old_mean),
            advantages: cut(&self.advantages),
            returns: cut(&self.returns),
            old_values: cut(&self.old_values),
            kl_weight: cut(&self.kl_weight),
        }
    }
}

/// What one gradient step measured.
#[derive(Clone, Debug, Default)]
pub struct UpdateStats {
    pub surrogate_loss: f64,
    /// Value loss per critic.
    pub value_loss: Vec<f64>,
    pub entropy: f64,
    /// Mean KL(old || new) over the minibatch.
    pub kl: f64,
    /// The actor-critic found `kl` past `max_kl`, took back its previous step (weights and
    /// optimizer state) and took none for this minibatch; the iteration ends.
    pub undone: bool,
}

/// The network side of PPO.
pub trait ActorCritic {
    /// What [`ActorCritic::update`] can fail with (an exchange between workers, say); the
    /// env's and PPO's own text errors convert into it.
    type Error: From<String>;
    /// Samples actions (and evaluates the critics) for `[N, D_actor]` / `[N, D_critic]`.
    fn act(&mut self, actor_obs: &[f32], critic_obs: &[f32], rng: &mut dyn rand::RngCore)
    -> ActOut;
    /// Critic values `[N, G]`.
    fn values(&mut self, critic_obs: &[f32]) -> Vec<f32>;
    /// One gradient step of the PPO loss on `mb` at learning rate `lr`. An error ends the
    /// iteration ([`Ppo::iteration`] returns it).
    fn update(
        &mut self,
        mb: &Minibatch,
        cfg: &PpoConfig,
        lr: f64,
    ) -> Result<UpdateStats, Self::Error>;
}

/// Means over an iteration's updates.
#[derive(Clone, Debug, Default)]
pub struct IterationStats {
    pub surrogate_loss: f64,
    pub value_loss: Vec<f64>,
    pub entropy: f64,
    pub kl: f64,
    /// Mean over the iteration's minibatch steps of the rate each step used (with the adaptive
    /// rule it moves every minibatch, so the rate after the last one says little).
    pub learning_rate: f64,
    /// Smallest and largest rate used by a minibatch step of the iteration.
    pub learning_rate_range: [f64; 2],
    /// Minibatch steps taken (`epochs * minibatches` unless `max_kl` stopped the iteration).
    pub updates: usize,
    /// The largest minibatch KL of the iteration.
    pub max_kl: f64,
    /// Whether a step was taken back (`UpdateStats::undone`).
    pub undone: bool,
    /// Mean reward per step per group over the rollout.
    pub mean_reward: Vec<f64>,
    /// Seconds collecting (simulation + inference) and updating.
    pub collect_seconds: f64,
    /// Of `collect_seconds`, the seconds inside `env.step` (physics, observations, rewards);
    /// the rest is the policy's inference and the storage.
    pub simulation_seconds: f64,
    pub update_seconds: f64,
}

/// Bounds of the learning rate under the KL rule and the step-back halving (rsl_rl's).
const MIN_LEARNING_RATE: f64 = 1e-5;
const MAX_LEARNING_RATE: f64 = 1e-2;

/// PPO state across iterations.
pub struct Ppo {
    pub cfg: PpoConfig,
    pub learning_rate: f64,
    /// The fixed rate in force (`cfg.learning_rate_at` of the iteration, set by
    /// [`Ppo::schedule`]): what the rate grows back to after a step taken back.
    rate_in_force: f64,
    storage: RolloutStorage,
    /// The env's mirror maps when `cfg.symmetry` (validated against its widths).
    mirror: Option<Result<Mirror, String>>,
    /// The step's actor and critic observations (`[N, D]`), reused: no allocation per step.
    actor_obs: Vec<f32>,
    critic_obs: Vec<f32>,
}

impl Ppo {
    pub fn new(cfg: PpoConfig, env: &dyn VecEnvironment) -> Self {
        let storage = RolloutStorage::new(
            cfg.steps_per_env,
            env.num_envs(),
            env.actor_obs_dim(),
            env.critic_obs_dim(),
            env.action_dim(),
            env.group_names().len(),
        );
        let mirror = cfg.symmetry.then(|| {
            let m = env.mirror().ok_or_else(|| {
                "ppo.symmetry = true, but this environment has no mirror maps".to_string()
            })?;
            m.validate(env.actor_obs_dim(), env.critic_obs_dim(), env.action_dim())
                .map_err(|e| format!("ppo.symmetry: {e}"))?;
            Ok(m)
        });
        Self {
            learning_rate: cfg.learning_rate,
            rate_in_force: cfg.learning_rate,
            cfg,
            storage,
            mirror,
            actor_obs: Vec::new(),
            critic_obs: Vec::new(),
        }
    }

    /// Before iteration `iteration`: the schedule's rate in force; at a pair's own iteration the
    /// rate becomes it. Called before every iteration, a resumed run takes the rates of the
    /// uninterrupted one (its adapted rate restored first).
    pub fn schedule(&mut self, iteration: u64) {
        self.rate_in_force = self.cfg.learning_rate_at(iteration);
        if self
            .cfg
            .learning_rate_schedule
            .iter()
            .any(|(it, _)| *it == iteration)
        {
            self.learning_rate = self.rate_in_force;
        }
    }

    /// One iteration: rollout, advantages, update.
    pub fn iteration<E: From<String>>(
        &mut self,
        env: &mut dyn VecEnvironment,
        ac: &mut dyn ActorCritic<Error = E>,
        rng: &mut dyn rand::RngCore,
    ) -> Result<IterationStats, E> {
        let mirror = match &self.mirror {
            Some(Err(e)) => return Err(e.clone().into()),
            Some(Ok(m)) => Some(m),
            None => None,
        };
        let t0 = std::time::Instant::now();
        let (n, g) = (env.num_envs(), env.group_names().len());
        self.storage.clear();
        let mut reward_sum = vec![0.0f64; g];
        let mut simulation_seconds = 0.0;
        let (mut a_obs, mut c_obs) = (
            std::mem::take(&mut self.actor_obs),
            std::mem::take(&mut self.critic_obs),
        );
        for _ in 0..self.cfg.steps_per_env {
            a_obs.clear();
            a_obs.extend_from_slice(env.actor_obs());
            c_obs.clear();
            c_obs.extend_from_slice(env.critic_obs());
            let out = ac.act(&a_obs, &c_obs, rng);
            let ts = std::time::Instant::now();
            env.step(&out.actions)?;
            simulation_seconds += ts.elapsed().as_secs_f64();
            for (k, r) in env.rewards().iter().enumerate() {
                reward_sum[k % g] += f64::from(*r);
            }
            self.storage.push(&Transition {
                obs: &a_obs,
                critic_obs: &c_obs,
                actions: &out.actions,
                action_mean: &out.mean,
                log_probs: &out.log_prob,
                rewards: env.rewards(),
                values: &out.values,
                terminated: env.terminated(),
                truncated: env.truncated(),
            });
        }
        (self.actor_obs, self.critic_obs) = (a_obs, c_obs);
        let last = ac.values(env.critic_obs());
        let collect_seconds = t0.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();

        // GAE per group, then the multi-critic advantage.
        let s = &self.storage;
        let t_len = s.t_len;
        let mut group_adv = Vec::with_capacity(g);
        let mut returns = vec![0.0f32; t_len * n * g];
        for k in 0..g {
            let col = |d: &[f32]| s.group_column(d, k);
            let last_k: Vec<f32> = last.chunks_exact(g).map(|r| r[k]).collect();
            let res = gae(
                t_len,
                n,
                &col(&s.rewards),
                &col(&s.values),
                &s.terminated,
                &s.truncated,
                &col(&s.bootstrap),
                &last_k,
                self.cfg.gamma,
                self.cfg.lambda,
            );
            for (i, r) in res.returns.iter().enumerate() {
                returns[i * g + k] = *r;
            }
            group_adv.push(res.advantages);
        }
        let weights = if self.cfg.group_weights.is_empty() {
            vec![1.0; g]
        } else {
            self.cfg.group_weights.clone()
        };
        if weights.len() != g {
            return Err(format!(
                "ppo.group_weights has {} entries for {g} reward groups",
                weights.len()
            )
            .into());
        }
        let adv = if g == 1 {
            let mut a = group_adv.pop().expect("one group");
            advantage::normalize(&mut a);
            a
        } else {
            let mut a = advantage::combine(&group_adv, &weights);
            advantage::normalize(&mut a);
            a
        };

        // Epochs of shuffled minibatches.
        let total = t_len * n;
        let mb_size = total / self.cfg.minibatches;
        let mut idx: Vec<usize> = (0..total).collect();
        let mut stats = IterationStats {
            value_loss: vec![0.0; g],
            ..Default::default()
        };
        let mut updates = 0u32; // minibatches evaluated (the means below)
        let mut steps = 0usize; // steps taken and kept
        let (mut lr_sum, mut lr_min, mut lr_max) = (0.0, f64::INFINITY, 0.0f64);
        'epochs: for _ in 0..self.cfg.epochs {
            idx.shuffle(rng);
            for m in 0..self.cfg.minibatches {
                let ids = &idx[m * mb_size..(m + 1) * mb_size];
                let mut mb = self.minibatch(ids, &adv, &returns);
                if let Some(m) = mirror {
                    mb = m.augment(&mb);
                }
                let u = ac.update(&mb, &self.cfg, self.learning_rate)?;
                lr_sum += self.learning_rate;
                lr_min = lr_min.min(self.learning_rate);
                lr_max = lr_max.max(self.learning_rate);
                if self.cfg.adaptive_lr {
                    if u.kl > 2.0 * self.cfg.desired_kl {
                        self.learning_rate = (self.learning_rate / 1.5).max(MIN_LEARNING_RATE);
                    } else if u.kl < 0.5 * self.cfg.desired_kl && u.kl > 0.0 {
                        self.learning_rate = (self.learning_rate * 1.5).min(MAX_LEARNING_RATE);
                    }
                }
                stats.surrogate_loss += u.surrogate_loss;
                stats.entropy += u.entropy;
                stats.kl += u.kl;
                for (a, b) in stats.value_loss.iter_mut().zip(&u.value_loss) {
                    *a += b;
                }
                updates += 1;
                stats.max_kl = stats.max_kl.max(u.kl);
                if u.undone {
                    // This minibatch took no step and the previous one was taken back.
                    steps = steps.saturating_sub(1);
                    stats.undone = true;
                    break 'epochs;
                }
                steps += 1;
                if self.cfg.max_kl > 0.0 && u.kl > self.cfg.max_kl {
                    break 'epochs;
                }
            }
        }
        stats.updates = steps;
        if stats.undone {
            self.learning_rate = (self.learning_rate / 2.0).max(MIN_LEARNING_RATE);
        } else if !self.cfg.adaptive_lr {
            self.learning_rate = (self.learning_rate * 1.5).min(self.rate_in_force);
        }
        let k = f64::from(updates.max(1));
        stats.surrogate_loss /= k;
        stats.entropy /= k;
        stats.kl /= k;
        stats.value_loss.iter_mut().for_each(|v| *v /= k);
        stats.learning_rate = lr_sum / k;
        stats.learning_rate_range = [lr_min, lr_max];
        stats.mean_reward = reward_sum
            .iter()
            .map(|r| r / (self.cfg.steps_per_env * n) as f64)
            .collect();
        stats.collect_seconds = collect_seconds;
        stats.simulation_seconds = simulation_seconds;
        stats.update_seconds = t1.elapsed().as_secs_f64();
        Ok(stats)
    }

    fn minibatch(&self, ids: &[usize], adv: &[f32], returns: &[f32]) -> Minibatch {
        let s = &self.storage;
        let rows = |d: &[f32], w: usize| gather_rows(d, w, ids);
        Minibatch {
            actor_obs: rows(&s.obs, s.obs_dim),
            critic_obs: rows(&s.critic_obs, s.critic_dim),
            actions: rows(&s.actions, s.action_dim),
            old_log_prob: rows(&s.log_probs, 1),
            old_mean: rows(&s.action_mean, s.action_dim),
            advantages: rows(adv, 1),
            returns: rows(returns, s.groups),
            old_values: rows(&s.values, s.groups),
            kl_weight: Vec::new(),
        }
    }
}

/// A random `u64` for seeding sub-streams from a driver RNG.
pub fn fork_seed(rng: &mut dyn rand::RngCore) -> u64 {
    rng.random()
}

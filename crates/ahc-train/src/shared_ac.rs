//! A fine-tuning task worker's actor-critic (the paper's Algorithm 1): the one shared MoE actor
//! (a local copy, identical on every worker) and this task's own critics.
//!
//! Per minibatch each worker computes the PPO loss on its own samples; its critics step
//! locally (behavior critics) or through the exchange (shared critic, gradients averaged); its
//! actor gradient goes to the main worker (rank 0), which averages the gradients of the ranks
//! of each task, applies PCGrad between the walk and recover gradients, sums them, steps Adam
//! and broadcasts the new actor parameters to every worker.
//!
//! # Inputs
//! - actor obs rows `[N, H*69 + 69 + 51]` as `TeacherEnv` makes them; the actor reads the first
//!   `H*69 + 69` (proprioception and history only), normalized by the student's normalizer from
//!   distillation, kept fixed (so the actor is the same function on every worker and on the
//!   robot);
//! - critic obs `[N, 69 + 51]` (privileged: critics are not deployed), normalized by a running
//!   normalizer of this worker, the std of the randomized privileged values floored at their
//!   ranges' as in the teachers (`teacher_ac::privileged_floor`).

use crate::error::{Result, TrainError};
use ahc_exchange::Exchange;
use ahc_nn::flat::{flat_grads, flat_params, set_flat_grads, set_flat_params};
use ahc_nn::{Critics, MoeActor, NetConfig, RunningNorm};
use ahc_rl::pcgrad::{Surgery, surgery};
use ahc_rl::ppo::{ActOut, ActorCritic, Minibatch, PpoConfig, UpdateStats};
use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};

use crate::ppo_loss::{ppo_loss, sample_actions};
use crate::tensors::{t2, vals};

/// Whether the critics are per behavior or one shared by both tasks (the paper's ablation).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum CriticMode {
    /// One critic set per behavior, stepped locally (the paper's "BC").
    Behavior,
    /// One critic shared by both tasks: gradients averaged over workers ("SC").
    Shared,
}

/// Per-iteration sums of what the exchange did (rank 0 fills the surgery part).
#[derive(Clone, Debug, Default)]
pub struct ExchangeStats {
    pub updates: usize,
    pub cos_before: f64,
    pub cos_after: f64,
    pub projected: usize,
    /// Seconds in the gradient exchange (this worker's view), the sum of the three below.
    pub exchange_seconds: f64,
    /// Of it, waiting for the other workers to reach the exchange with their gradients (a
    /// barrier before the gather): the workers' imbalance, not the exchange's cost.
    pub exchange_wait_seconds: f64,
    /// Of it, combining the gradients (PCGrad) and the optimizer step on rank 0 (the other
    /// ranks wait for it inside the broadcast).
    pub exchange_step_seconds: f64,
}

/// The seconds of one exchanged step, by part ([`ExchangeStats`]).
#[derive(Clone, Copy, Debug, Default)]
struct StepSeconds {
    total: f64,
    wait: f64,
    step: f64,
}

impl ExchangeStats {
    fn add(&mut self, t: StepSeconds) {
        self.exchange_seconds += t.total;
        self.exchange_wait_seconds += t.wait;
        self.exchange_step_seconds += t.step;
    }

    /// Seconds moving gradients and parameters between the workers (the exchange less the
    /// waiting and the step).
    pub fn exchange_move_seconds(&self) -> f64 {
        (self.exchange_seconds - self.exchange_wait_seconds - self.exchange_step_seconds).max(0.0)
    }
}

/// One worker's view of the shared actor and its own critics.
pub struct SharedAc {
    pub actor: Option<MoeActor>,
    pub actor_optim: ModuleOptimizer,
    pub critics: Option<Critics>,
    pub critic_optim: ModuleOptimizer,
    /// The student's normalizer (fixed).
    pub actor_norm: RunningNorm,
    pub critic_norm: RunningNorm,
    pending_critic_norm: RunningNorm,
    /// Least std per critic feature (`teacher_ac::privileged_floor` of the task's
    /// randomization), as the teachers' normalizers have it: a parameter that stayed nominal
    /// while the statistics were gathered does not read as a hundredfold deviation later.
    critic_floor: Vec<f64>,
    pub exchange: Box<dyn Exchange>,
    /// Task (0 walk, 1 recover) of every rank.
    pub rank_tasks: Vec<usize>,
    pub surgery: Surgery,
    pub critic_mode: CriticMode,
    pub actor_learning_rate: f64,
    /// Surgery's random choice (rank 0), seeded.
    pub surgery_rng: rand_pcg::Pcg64,
    pub stats: ExchangeStats,
    /// Width of the rows the env gives (teacher layout) and of the actor's part.
    env_actor_dim: usize,
    actor_dim: usize,
    critic_dim: usize,
    rollout_log_std: Vec<f32>,
    inference: Option<(MoeActor, Critics)>,
}

/// Everything [`SharedAc::new`] needs.
pub struct SharedAcParts {
    pub actor: MoeActor,
    pub actor_norm: RunningNorm,
    pub net: NetConfig,
    pub env_actor_dim: usize,
    pub critic_dim: usize,
    /// Least std per critic feature (`critic_dim` values, or empty: none).
    pub critic_floor: Vec<f64>,
    pub groups: usize,
    pub exchange: Box<dyn Exchange>,
    pub rank_tasks: Vec<usize>,
    pub surgery: Surgery,
    pub critic_mode: CriticMode,
    pub actor_learning_rate: f64,
    pub max_grad_norm: f32,
    pub seed: u64,
}

fn adam(max_grad_norm: f32) -> ModuleOptimizer {
    AdamConfig::new()
        .with_grad_clipping(Some(GradientClippingConfig::Norm(max_grad_norm)))
        .init()
}

impl SharedAc {
    /// The critics start from the same seeded weights on every worker in shared mode.
    pub fn new(p: SharedAcParts) -> Self {
        let device = ahc_nn::autodiff_device();
        let critics = ahc_nn::flat::seeded_init(
            Critics::new(&p.net, p.critic_dim, p.groups, &device),
            p.seed ^ 0xc417_1c5,
        );
        let actor_dim = p.actor.input_dim;
        let rollout_log_std = vals(p.actor.log_std());
        use rand::SeedableRng;
        Self {
            actor: Some(p.actor),
            actor_optim: adam(p.max_grad_norm),
            critics: Some(critics),
            critic_optim: adam(p.max_grad_norm),
            actor_norm: p.actor_norm,
            critic_norm: RunningNorm::new(p.critic_dim),
            pending_critic_norm: RunningNorm::new(p.critic_dim),
            critic_floor: p.critic_floor,
            exchange: p.exchange,
            rank_tasks: p.rank_tasks,
            surgery: p.surgery,
            critic_mode: p.critic_mode,
            actor_learning_rate: p.actor_learning_rate,
            surgery_rng: rand_pcg::Pcg64::seed_from_u64(p.seed ^ 0x9c0d_5eed),
            stats: ExchangeStats::default(),
            env_actor_dim: p.env_actor_dim,
            actor_dim,
            critic_dim: p.critic_dim,
            rollout_log_std,
            inference: None,
        }
    }

    pub fn actor(&self) -> &MoeActor {
        self.actor.as_ref().expect("actor present between updates")
    }

    pub fn critics(&self) -> &Critics {
        self.critics
            .as_ref()
            .expect("critics present between updates")
    }

    /// The critic statistics gathered for the next rollout (a resumed run's state).
    pub fn pending_critic_norm(&self) -> &RunningNorm {
        &self.pending_critic_norm
    }

    /// Puts back saved [`Self::pending_critic_norm`] statistics of the same width.
    pub fn set_pending_critic_norm(&mut self, v: &[f64]) -> Result<()> {
        self.pending_critic_norm = RunningNorm::from_vec(self.critic_norm.dim, v)?;
        Ok(())
    }

    /// Makes the pending critic statistics equal to the ones in use (after loading).
    pub fn sync_pending_norms(&mut self) {
        self.pending_critic_norm = self.critic_norm.clone();
    }

    /// Critic rows `[n, critic_dim]`, normalized (the privileged values' std floored).
    fn critic_rows(&self, critic_obs: &[f32]) -> Vec<f32> {
        let mut c = critic_obs.to_vec();
        self.critic_norm
            .normalize_floored(&mut c, &self.critic_floor);
        c
    }

    /// The actor part of env rows `[n, env_actor_dim]`, normalized: `[n, actor_dim]`.
    fn actor_rows(&self, rows: &[f32]) -> Vec<f32> {
        let n = rows.len() / self.env_actor_dim;
        let mut x = Vec::with_capacity(n * self.actor_dim);
        for r in rows.chunks_exact(self.env_actor_dim) {
            x.extend_from_slice(&r[..self.actor_dim]);
        }
        self.actor_norm.normalize(&mut x);
        x
    }
}

/// Rank 0: the task gradients (mean over each task's ranks), surgery, their sum.
fn combine_tasks(
    all: Vec<Vec<f32>>,
    rank_tasks: &[usize],
    mode: Surgery,
    rng: &mut rand_pcg::Pcg64,
    stats: &mut ExchangeStats,
) -> Vec<f32> {
    let len = all[0].len();
    let mut task = [vec![0.0f32; len], vec![0.0f32; len]];
    let mut count = [0usize; 2];
    for (r, g) in all.iter().enumerate() {
        let t = rank_tasks[r];
        count[t] += 1;
        for (a, b) in task[t].iter_mut().zip(g) {
            *a += b;
        }
    }
    for t in 0..2 {
        if count[t] > 1 {
            let k = 1.0 / count[t] as f32;
            task[t].iter_mut().for_each(|v| *v *= k);
        }
    }
    let mut out = vec![0.0f32; len];
    let [gw, gr] = &mut task;
    let st = surgery(gw, gr, mode, rng, &mut out);
    stats.cos_before += st.cos_before;
    stats.cos_after += st.cos_after;
    stats.projected += usize::from(st.projected);
    out
}

/// The mean of every rank's gradient (the shared critic).
fn mean_of(all: Vec<Vec<f32>>) -> Vec<f32> {
    let k = 1.0 / all.len() as f32;
    let mut mean = vec![0.0f32; all[0].len()];
    for g in &all {
        for (a, b) in mean.iter_mut().zip(g) {
            *a += k * b;
        }
    }
    mean
}

/// One optimizer step through the exchange: every rank's flat gradient of `module` goes to
/// rank 0, `combine` makes one of them, rank 0 steps `optim` and broadcasts the parameters,
/// which every other rank loads. Returns the seconds spent, by part.
fn exchanged_step<M: Module>(
    ex: &mut dyn Exchange,
    optim: &mut ModuleOptimizer,
    lr: f64,
    module: M,
    mut grads: GradientsParams,
    combine: impl FnOnce(Vec<Vec<f32>>) -> Vec<f32>,
) -> Result<(M, StepSeconds)> {
    let t0 = std::time::Instant::now();
    let flat = flat_grads(&module, &grads);
    ex.barrier()?;
    let wait = t0.elapsed().as_secs_f64();
    let mut step = 0.0;
    let (module, mut params) = match ex.gather(&flat)? {
        Some(all) => {
            let t = std::time::Instant::now();
            set_flat_grads(&module, &mut grads, &combine(all))?;
            let module = optim.step(lr, module, grads);
            let p = flat_params(&module);
            step = t.elapsed().as_secs_f64();
            (module, p)
        }
        None => (module, vec![0.0f32; flat.len()]),
    };
    ex.broadcast(&mut params)?;
    let module = if ex.rank() == 0 {
        module
    } else {
        set_flat_params(module, &params)?
    };
    let total = t0.elapsed().as_secs_f64();
    Ok((module, StepSeconds { total, wait, step }))
}

impl ActorCritic for SharedAc {
    /// An exchange with the other workers failed (a peer gone, a length mismatch).
    type Error = TrainError;

    fn act(
        &mut self,
        actor_obs: &[f32],
        critic_obs: &[f32],
        rng: &mut dyn rand::RngCore,
    ) -> ActOut {
        let n = actor_obs.len() / self.env_actor_dim;
        if self.inference.is_none() {
            self.critic_norm = self.pending_critic_norm.clone();
            self.inference = Some((self.actor().valid(), self.critics().valid()));
            self.rollout_log_std = vals(self.actor().log_std());
        }
        self.pending_critic_norm.update(critic_obs);
        let a = self.actor_rows(actor_obs);
        let c = self.critic_rows(critic_obs);
        let dev = ahc_nn::device();
        let (actor, critics) = self.inference.as_ref().expect("set above");
        let (mean, _) = actor.forward(t2(&a, n, self.actor_dim, &dev));
        let mean = vals(mean);
        let values = vals(critics.forward(t2(&c, n, self.critic_dim, &dev)));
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
        let c = self.critic_rows(critic_obs);
        let dev = ahc_nn::device();
        let x = t2(&c, n, self.critic_dim, &dev);
        match &self.inference {
            Some((_, cr)) => vals(cr.forward(x)),
            None => vals(self.critics().valid().forward(x)),
        }
    }

    fn update(&mut self, mb: &Minibatch, cfg: &PpoConfig, lr: f64) -> Result<UpdateStats> {
        self.inference = None;
        let dev = ahc_nn::autodiff_device();
        let m = mb.advantages.len();
        let a = self.actor_rows(&mb.actor_obs);
        let c = self.critic_rows(&mb.critic_obs);
        let actor = self.actor.take().expect("actor present");
        let critics = self.critics.take().expect("critics present");

        let (mean, _) = actor.forward(t2(&a, m, self.actor_dim, &dev)); // [M, A]
        let values = critics.forward(t2(&c, m, self.critic_dim, &dev)); // [M, G]
        let (loss, stats) = ppo_loss(
            mean,
            actor.log_std(),
            values,
            mb,
            cfg,
            &self.rollout_log_std,
        );
        let mut g = loss.backward();
        let g_actor = GradientsParams::from_module(&mut g, &actor);
        let g_critic = GradientsParams::from_module(&mut g, &critics);
        let (critics_before, actor_before) = (critics.clone(), actor.clone());
        let ex = self.exchange.as_mut();
        let critics = match self.critic_mode {
            CriticMode::Behavior => Ok((
                self.critic_optim.step(lr, critics, g_critic),
                StepSeconds::default(),
            )),
            CriticMode::Shared => {
                exchanged_step(ex, &mut self.critic_optim, lr, critics, g_critic, mean_of)
            }
        };
        let (tasks, mode) = (&self.rank_tasks, self.surgery);
        let (rng, st) = (&mut self.surgery_rng, &mut self.stats);
        let actor = exchanged_step(
            ex,
            &mut self.actor_optim,
            self.actor_learning_rate,
            actor,
            g_actor,
            |all| combine_tasks(all, tasks, mode, rng, st),
        );
        let critics = critics.map(|(m, s)| {
            self.stats.add(s);
            m
        });
        let actor = actor.map(|(m, s)| {
            self.stats.add(s);
            m
        });
        // On a failure the workers are out of step: the models stay as they were before
        // this step, and the first error ends the iteration (and the run).
        let (critics, actor) = match (critics, actor) {
            (Ok(c), Ok(a)) => (c, a),
            (Err(e), _) | (_, Err(e)) => {
                self.critics = Some(critics_before);
                self.actor = Some(actor_before);
                return Err(e);
            }
        };
        self.critics = Some(critics);
        self.actor = Some(actor);
        self.stats.updates += 1;
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ahc_env::obs::PRIVILEGED_DIM;
    use ahc_env::randomization::RandomizationConfig;

    /// A worker whose critic statistics saw the privileged values at their nominal values only
    /// (a randomization curriculum at level 0): a first deviation of a randomized value then
    /// reads as its share of the configured range, not as the normalizer's clip.
    #[test]
    fn the_critic_reads_a_first_deviation_of_a_randomized_value_as_a_share_of_its_range() {
        let net = NetConfig::default();
        let device = ahc_nn::autodiff_device();
        let critic_dim = 69 + PRIVILEGED_DIM;
        let r = RandomizationConfig::default();
        let build = |floor: Vec<f64>| {
            SharedAc::new(SharedAcParts {
                actor: MoeActor::new(&net, 8, 20, &device),
                actor_norm: RunningNorm::new(8),
                net: net.clone(),
                env_actor_dim: 8,
                critic_dim,
                critic_floor: floor,
                groups: 1,
                exchange: Box::new(ahc_exchange::Local),
                rank_tasks: vec![0],
                surgery: Surgery::Off,
                critic_mode: CriticMode::Behavior,
                actor_learning_rate: 1e-3,
                max_grad_norm: 1.0,
                seed: 1,
            })
        };
        let floor = crate::teacher_ac::privileged_floor(critic_dim, &r);
        // The first joint's Kd scale: its offset in the privileged layout, after the
        // proprioception.
        let kd0 = critic_dim - PRIVILEGED_DIM
            + ahc_env::obs::PRIVILEGED_LAYOUT
                .iter()
                .take_while(|(name, _)| *name != "kd_scale")
                .map(|(_, n)| n)
                .sum::<usize>();
        assert!(
            floor[kd0] > 0.1,
            "Kd is randomized by default: {}",
            floor[kd0]
        );
        // Statistics of 64 rows with the Kd scale at 1, the rest varied.
        let mut stats = vec![0.0f32; 64 * critic_dim];
        for (i, v) in stats.iter_mut().enumerate() {
            *v = if i % critic_dim == kd0 {
                1.0
            } else {
                (i % 7) as f32
            };
        }
        let mut row = stats[..critic_dim].to_vec();
        row[kd0] = 1.05;
        let mut read = Vec::new();
        let mut eps = 0.0;
        for f in [floor.clone(), Vec::new()] {
            let mut ac = build(f);
            ac.critic_norm.update(&stats);
            eps = f64::from(ac.critic_norm.epsilon);
            read.push(ac.critic_rows(&row)[kd0]);
        }
        // The normalizer divides by std + epsilon.
        let share = (0.05 / (floor[kd0] + eps)) as f32;
        assert!(
            (read[0] - share).abs() < 0.01,
            "floored: {} (expected {share})",
            read[0]
        );
        assert!(read[1] >= 4.9, "without the floor the clip: {}", read[1]);
    }
}

//! AMP (Peng et al. 2021; the paper's appendix A) in the teacher's loop: a discriminator over
//! 5-step windows `(t-3 .. t+1)` of the 20 joint positions tells reference clips (+1) from the
//! policy (-1) with the LSGAN loss and a gradient penalty on reference windows; its score gives
//! the style reward `alpha * max(0, 1 - (d - 1)^2 / 4)`, added to one reward group (walk: the
//! only one; recover: style).
//!
//! [`AmpEnv`] wraps the teacher env: after each step it forms every env's window (the ring of
//! its last joint positions; an env that was just reset restarts its ring and gets no style
//! reward for that step), scores it with the discriminator, adds the style reward and keeps the
//! window for the discriminator's update after the PPO iteration.
//!
//! # Shapes
//! windows `[B, 5 * 20]`, frame-major (oldest frame first); scores `[B, 1]`.

use crate::error::{Result, TrainError};
use std::collections::VecDeque;

use crate::teacher_env::TeacherEnv;
use ahc_motion::MotionClip;
use ahc_motion::dataset::{AMP_WINDOW, MotionDataset};
use ahc_nn::{Discriminator, NetConfig, RunningNorm, lsgan_loss, style_reward};
use ahc_rl::env::VecEnvironment;
use ahc_sim::NUM_JOINTS;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use serde::{Deserialize, Serialize};

use crate::tensors::{t2, vals};

/// AMP settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AmpConfig {
    pub enabled: bool,
    /// Style reward scale (paper: 5 walk, 50 recover), times the policy step like every reward.
    pub alpha: f32,
    /// Reward group the style reward is added to (empty: the first).
    pub group: String,
    /// Which clips: names (file stems for `motions`) starting with this ("walk", "standup";
    /// "" takes all).
    pub clip_prefix: String,
    /// A directory of reference motions, LAFAN1-style CSVs (36 columns, 30 fps, Unitree's
    /// G1 retargeting layout, see `ahc_motion::csv`), used instead of the built-in kinematic
    /// clips. Joint values outside their range are clamped (counted in the log); a value more
    /// than [`MAX_CLAMP`] rad outside, or a used clip shorter than one AMP window, is an error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motions: Option<std::path::PathBuf>,
    /// Discriminator learning rate.
    pub learning_rate: f64,
    /// Gradient penalty weight on reference windows.
    pub gradient_penalty: f32,
    /// Discriminator minibatch (reference and policy windows each).
    pub batch: usize,
    /// Discriminator minibatches per PPO iteration.
    pub updates: usize,
}

impl Default for AmpConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            alpha: 5.0,
            group: String::new(),
            clip_prefix: "walk".into(),
            motions: None,
            learning_rate: 1e-4,
            gradient_penalty: 10.0,
            batch: 256,
            updates: 8,
        }
    }
}

/// What one discriminator update measured.
#[derive(Clone, Debug, Default)]
pub struct AmpStats {
    pub loss: f64,
    pub gradient_penalty: f64,
    /// Mean score on reference windows (target +1).
    pub d_reference: f64,
    /// Mean score on policy windows (target -1).
    pub d_policy: f64,
    /// Mean style reward per step (before dt).
    pub style_reward: f64,
}

/// The discriminator, its data and optimizer.
pub struct Amp {
    pub cfg: AmpConfig,
    pub disc: Option<Discriminator>,
    /// Inference copy (no autodiff) for scoring every step; refreshed after each update.
    scorer: Discriminator,
    optim: ModuleOptimizer,
    data: MotionDataset,
    /// Shared by reference and policy windows.
    pub norm: RunningNorm,
    /// Policy windows collected since the last update, `[M, 100]`.
    collected: Vec<f32>,
    style_sum: f64,
    style_count: usize,
}

/// How far [rad] a joint of a reference CSV may lie outside its range and still be clamped:
/// retargeted data overshoots by hundredths; more than this is a wrong column layout.
pub const MAX_CLAMP: f64 = 0.5;

/// The reference clips `cfg` names: the CSVs of `cfg.motions` (clamped into the joint ranges,
/// with a line on stderr saying how much) or else the built-in library. `Amp::new` then keeps
/// those starting with `cfg.clip_prefix`. Errors name the file, frame and joint.
pub fn reference_clips(cfg: &AmpConfig) -> Result<Vec<MotionClip>> {
    let Some(dir) = &cfg.motions else {
        return Ok(ahc_motion::default_library(ahc_motion::LAFAN_FPS));
    };
    let mut clips = ahc_motion::load_dir(dir, ahc_motion::LAFAN_FPS)
        .map_err(|e| TrainError::config("amp.motions", dir.display(), e.to_string()))?;
    if clips.is_empty() {
        return Err(TrainError::config(
            "amp.motions",
            dir.display(),
            "no *.csv file in the directory",
        ));
    }
    let (mut values, mut frames) = (0, 0);
    for clip in &mut clips {
        let c = clip.clamp_to_limits();
        if c.worst > MAX_CLAMP {
            let (f, j) = c.worst_at.expect("a worst value when worst > 0");
            return Err(TrainError::file(
                &dir.join(format!("{}.csv", clip.name)),
                format!(
                    "frame {f} (row {}): {} is {:.2} rad outside its range (more than \
                     {MAX_CLAMP}): not a 36-column G1 CSV in motor order?",
                    f + 1,
                    ahc_sim::JOINTS[j].name,
                    c.worst
                ),
            ));
        }
        values += c.values;
        frames += clip.len();
    }
    eprintln!(
        "amp.motions = {}: {} clips, {frames} frames at 30 fps; {values} joint values clamped \
         into their ranges",
        dir.display(),
        clips.len()
    );
    Ok(clips)
}

impl Amp {
    /// The discriminator's weights are drawn from `seed` (burn's global generator is not used).
    pub fn new(cfg: AmpConfig, net: &NetConfig, clips: Vec<MotionClip>, seed: u64) -> Result<Self> {
        let names: Vec<String> = clips.iter().map(|c| c.name.clone()).collect();
        let clips: Vec<MotionClip> = clips
            .into_iter()
            .filter(|c| c.name.starts_with(&cfg.clip_prefix))
            .collect();
        if clips.is_empty() {
            return Err(TrainError::config(
                "amp.clip_prefix",
                format!("{:?}", cfg.clip_prefix),
                format!(
                    "no reference clip has that prefix (the clips: {}; \"\" takes all)",
                    names.join(", ")
                ),
            ));
        }
        let data = MotionDataset::at_policy_rate(clips)?;
        if let Some(c) = data.clips().iter().find(|c| c.num_windows(AMP_WINDOW) == 0) {
            return Err(TrainError::config(
                "amp reference clip",
                &c.name,
                format!(
                    "{} frames at {} Hz, shorter than one AMP window ({AMP_WINDOW} frames)",
                    c.len(),
                    data.fps()
                ),
            ));
        }
        let dev = ahc_nn::autodiff_device();
        let disc = ahc_nn::flat::seeded_init(
            Discriminator::new(net, AMP_WINDOW * NUM_JOINTS, &dev),
            crate::init_seed(seed, "discriminator"),
        );
        Ok(Self {
            scorer: disc.valid(),
            disc: Some(disc),
            optim: AdamConfig::new().init(),
            data,
            norm: RunningNorm::new(AMP_WINDOW * NUM_JOINTS),
            collected: Vec::new(),
            style_sum: 0.0,
            style_count: 0,
            cfg,
        })
    }

    /// Makes the scoring copy equal to the trained discriminator (after an update or a load).
    pub fn refresh_scorer(&mut self) {
        self.scorer = self.disc.as_ref().expect("discriminator present").valid();
    }

    /// The discriminator optimizer's state, for checkpoints.
    pub fn optimizer_bytes(&self) -> Result<Vec<u8>> {
        Ok(ahc_nn::optim_state::to_bytes(&self.optim)?)
    }

    /// Restores the discriminator optimizer's state from a checkpoint file.
    pub fn load_optimizer(&mut self, path: &std::path::Path) -> Result<()> {
        Ok(ahc_nn::optim_state::load(&mut self.optim, path)?)
    }

    /// Scores windows `[B, 100]` with the current discriminator (no autodiff).
    pub fn score(&self, windows: &[f32]) -> Vec<f32> {
        let b = windows.len() / (AMP_WINDOW * NUM_JOINTS);
        let mut x = windows.to_vec();
        self.norm.normalize(&mut x);
        vals(
            self.scorer
                .forward(t2(&x, b, AMP_WINDOW * NUM_JOINTS, &ahc_nn::device())),
        )
    }

    /// Trains the discriminator on the windows collected since the last call.
    pub fn update(&mut self, rng: &mut dyn rand::RngCore) -> Result<AmpStats> {
        let w = AMP_WINDOW * NUM_JOINTS;
        let m = self.collected.len() / w;
        let mut st = AmpStats {
            style_reward: if self.style_count > 0 {
                self.style_sum / self.style_count as f64
            } else {
                0.0
            },
            ..AmpStats::default()
        };
        self.style_sum = 0.0;
        self.style_count = 0;
        if m == 0 {
            return Ok(st);
        }
        let b = self.cfg.batch.min(m);
        let dev = ahc_nn::autodiff_device();
        for _ in 0..self.cfg.updates {
            let mut reference = self.data.sample_windows(b, AMP_WINDOW, rng)?;
            let mut policy = Vec::with_capacity(b * w);
            for _ in 0..b {
                let i = rand::Rng::random_range(rng, 0..m);
                policy.extend_from_slice(&self.collected[i * w..(i + 1) * w]);
            }
            self.norm.update(&reference);
            self.norm.update(&policy);
            self.norm.normalize(&mut reference);
            self.norm.normalize(&mut policy);
            let disc = self.disc.take().expect("discriminator present");
            let xr = t2(&reference, b, w, &dev);
            let xp = t2(&policy, b, w, &dev);
            let d_ref = disc.forward(xr.clone()); // [b, 1]
            let d_pol = disc.forward(xp); // [b, 1]
            let gp = disc.gradient_penalty(xr); // [1]
            let loss = lsgan_loss(d_ref.clone(), d_pol.clone())
                + gp.clone().mul_scalar(self.cfg.gradient_penalty * 0.5);
            st.loss += f64::from(vals(loss.clone())[0]);
            st.gradient_penalty += f64::from(vals(gp)[0]);
            st.d_reference += vals(d_ref).iter().map(|v| f64::from(*v)).sum::<f64>() / b as f64;
            st.d_policy += vals(d_pol).iter().map(|v| f64::from(*v)).sum::<f64>() / b as f64;
            let grads = GradientsParams::from_grads(loss.backward(), &disc);
            self.disc = Some(self.optim.step(self.cfg.learning_rate, disc, grads));
        }
        let k = self.cfg.updates.max(1) as f64;
        st.loss /= k;
        st.gradient_penalty /= k;
        st.d_reference /= k;
        st.d_policy /= k;
        self.collected.clear();
        self.refresh_scorer();
        Ok(st)
    }
}

/// The teacher env with AMP's style reward added.
pub struct AmpEnv {
    pub inner: TeacherEnv,
    pub amp: Amp,
    group: usize,
    rings: Vec<VecDeque<[f32; NUM_JOINTS]>>,
    rewards: Vec<f32>,
    /// Reward groups of the task (fixed).
    groups: usize,
    /// Per-step scratch, kept to avoid allocating in the step loop.
    windows: Vec<f32>,
    live: Vec<usize>,
}

impl AmpEnv {
    pub fn new(inner: TeacherEnv, amp: Amp) -> Result<Self> {
        let groups = inner.group_names();
        let group = if amp.cfg.group.is_empty() {
            0
        } else {
            groups
                .iter()
                .position(|g| *g == amp.cfg.group)
                .ok_or_else(|| {
                    TrainError::config(
                        "amp.group",
                        format!("{:?}", amp.cfg.group),
                        format!("not a reward group of this task ({})", groups.join(", ")),
                    )
                })?
        };
        let n = inner.num_envs();
        let mut env = Self {
            inner,
            amp,
            group,
            rings: vec![VecDeque::with_capacity(AMP_WINDOW); n],
            rewards: Vec::new(),
            groups: groups.len(),
            windows: Vec::with_capacity(n * AMP_WINDOW * NUM_JOINTS),
            live: Vec::with_capacity(n),
        };
        for i in 0..n {
            env.restart_ring(i);
        }
        env.rewards = env.inner.rewards().to_vec();
        Ok(env)
    }

    /// Each env's window of recent postures (`[num_envs][AMP_WINDOW]`, oldest first): the
    /// part of the AMP state that lives across iterations, for a checkpoint.
    pub fn rings(&self) -> Vec<Vec<[f32; NUM_JOINTS]>> {
        self.rings
            .iter()
            .map(|r| r.iter().copied().collect())
            .collect()
    }

    /// Puts back a saved env state and the AMP windows ([`Self::rings`]) of the same run.
    pub fn restore(
        &mut self,
        env: ahc_env::vec_env::EnvSnapshot,
        rings: Vec<Vec<[f32; NUM_JOINTS]>>,
    ) -> Result<()> {
        if rings.len() != self.rings.len() || rings.iter().any(|r| r.len() != AMP_WINDOW) {
            return Err(TrainError::Shape(format!(
                "saved AMP windows: {} envs of up to {} postures, expected {} envs of {AMP_WINDOW}",
                rings.len(),
                rings.iter().map(Vec::len).max().unwrap_or(0),
                self.rings.len()
            )));
        }
        self.inner.restore(env)?;
        self.rings = rings.into_iter().map(VecDeque::from).collect();
        self.rewards = self.inner.rewards().to_vec();
        Ok(())
    }

    fn joints(&self, i: usize) -> [f32; NUM_JOINTS] {
        let q = &self.inner.env.slots()[i].sim.state().q;
        std::array::from_fn(|k| q[k] as f32)
    }

    /// An env's ring holds its current posture only (a new episode).
    fn restart_ring(&mut self, i: usize) {
        let q = self.joints(i);
        self.rings[i].clear();
        for _ in 0..AMP_WINDOW {
            self.rings[i].push_back(q);
        }
    }
}

impl VecEnvironment for AmpEnv {
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    fn actor_obs_dim(&self) -> usize {
        self.inner.actor_obs_dim()
    }
    fn critic_obs_dim(&self) -> usize {
        self.inner.critic_obs_dim()
    }
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }
    fn group_names(&self) -> Vec<String> {
        self.inner.group_names()
    }
    fn reset(&mut self) {
        self.inner.reset();
        for i in 0..self.num_envs() {
            self.restart_ring(i);
        }
    }
    fn step(&mut self, actions: &[f32]) -> std::result::Result<(), String> {
        self.inner.step(actions)?;
        let n = self.num_envs();
        let g = self.groups;
        let mut windows = std::mem::take(&mut self.windows);
        let mut live = std::mem::take(&mut self.live);
        windows.clear();
        live.clear();
        for i in 0..n {
            if self.inner.terminated()[i] || self.inner.truncated()[i] {
                self.restart_ring(i);
                continue;
            }
            let q = self.joints(i);
            let ring = &mut self.rings[i];
            ring.pop_front();
            ring.push_back(q);
            for frame in ring.iter() {
                windows.extend_from_slice(frame);
            }
            live.push(i);
        }
        self.rewards.clear();
        self.rewards.extend_from_slice(self.inner.rewards());
        if self.amp.cfg.enabled && !live.is_empty() {
            let style = style_reward(&self.amp.score(&windows), self.amp.cfg.alpha);
            let dt = self.inner.env.config().sim.policy_dt() as f32;
            for (k, &i) in live.iter().enumerate() {
                self.rewards[i * g + self.group] += style[k] * dt;
                self.amp.style_sum += f64::from(style[k]);
            }
            self.amp.style_count += live.len();
            self.amp.collected.extend_from_slice(&windows);
        }
        self.windows = windows;
        self.live = live;
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        self.inner.actor_obs()
    }
    fn critic_obs(&self) -> &[f32] {
        self.inner.critic_obs()
    }
    fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    fn terminated(&self) -> &[bool] {
        self.inner.terminated()
    }
    fn truncated(&self) -> &[bool] {
        self.inner.truncated()
    }
    fn mirror(&self) -> Option<ahc_rl::mirror::Mirror> {
        self.inner.mirror()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Budget: 60 discriminator updates of 256 + 256 windows. Threshold: mean score on reference
    /// windows at least 1.0 above the mean on noise windows (targets +1 / -1, so 2.0 is perfect).
    #[test]
    fn discriminator_separates_reference_from_noise_windows() {
        let cfg = AmpConfig {
            updates: 60,
            ..AmpConfig::default()
        };
        let mut amp = Amp::new(
            cfg,
            &NetConfig::cpu(),
            ahc_motion::default_library(ahc_motion::LAFAN_FPS),
            0,
        )
        .unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let w = AMP_WINDOW * NUM_JOINTS;
        // "Policy" windows: joint angles drawn uniformly in +-1.5 rad, no temporal structure.
        amp.collected = (0..1024 * w)
            .map(|_| rng.random_range(-1.5f32..1.5))
            .collect();
        let noise = amp.collected.clone();
        let st = amp.update(&mut rng).unwrap();
        assert!(st.loss.is_finite() && st.gradient_penalty.is_finite());
        let reference = amp.data.sample_windows(512, AMP_WINDOW, &mut rng).unwrap();
        let mean = |v: Vec<f32>| v.iter().map(|x| f64::from(*x)).sum::<f64>() / v.len() as f64;
        let (d_ref, d_noise) = (
            mean(amp.score(&reference)),
            mean(amp.score(&noise[..512 * w])),
        );
        assert!(
            d_ref - d_noise > 1.0,
            "reference {d_ref:.3} vs noise {d_noise:.3}"
        );
        // Style reward is high for reference-like windows and low for noise.
        let (s_ref, s_noise) = (
            style_reward(&[d_ref as f32], 5.0)[0],
            style_reward(&[d_noise as f32], 5.0)[0],
        );
        assert!(s_ref > s_noise, "{s_ref} vs {s_noise}");
    }

    #[test]
    fn unknown_clip_prefix_or_group_is_an_error() {
        let cfg = AmpConfig {
            clip_prefix: "dance".into(),
            ..AmpConfig::default()
        };
        let err = Amp::new(cfg, &NetConfig::cpu(), ahc_motion::default_library(30.0), 0)
            .err()
            .unwrap();
        assert!(
            matches!(&err, TrainError::Config { field, .. } if field == "amp.clip_prefix"),
            "{err:?}"
        );
        assert!(err.to_string().contains("dance"), "{err}");
    }
}

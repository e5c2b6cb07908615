//! Settings of stage 2a, DAgger distillation into the MoE student (`ahc distill`); written to
//! the run's `config.toml`.

use crate::error::{Result, TrainError};
use std::path::{Path, PathBuf};

use ahc_env::EnvConfig;
use ahc_nn::NetConfig;
use serde::{Deserialize, Serialize};

use crate::run_setup::read_config;
use crate::teacher_policy::trained_randomization_level;
use crate::teacher_run::{Preset, TrainConfig};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DistillConfig {
    /// Which preset the values started from (informative).
    pub preset: String,
    /// Seed of every random stream of the run (envs, initial weights, minibatches).
    pub seed: u64,
    /// Run directory of the walking teacher.
    pub walk_teacher: PathBuf,
    /// Run directory of the recovery teacher.
    pub recover_teacher: PathBuf,
    /// Envs per behavior: one pool starts standing (the walking task), one fallen (recovery).
    pub envs_per_behavior: usize,
    /// DAgger iterations in total.
    pub iterations: u64,
    /// Policy steps per env per iteration (paper: 32).
    pub steps_per_env: usize,
    /// Passes over an iteration's samples (paper: 5).
    pub epochs: usize,
    /// Minibatches per pass (paper: 4).
    pub minibatches: usize,
    /// Adam's learning rate (paper: 1e-3).
    pub learning_rate: f64,
    /// Weight of the mean-squared action error (paper: 0.1).
    pub mse_coef: f32,
    /// Weight of KL(pi_student || pi_teacher) (paper: 0.5).
    pub kl_coef: f32,
    /// A state whose base is higher than this above the ground [m] is labelled by the walking
    /// teacher, else by the recovery teacher. The paper: 0.5; here 0.6 in both presets: with the
    /// shipped teachers acting themselves in the pools (`teacher_action_share = 1`), the
    /// fallen pool's episodes ended standing in 18 % at 0.5 (the walking teacher takes over
    /// mid-squat and cannot finish the stand-up), 100 % at 0.6 and 0.7; at 0.7 the walking
    /// pool's own states fell below it 2.6 % of the time (0.007 % at 0.6). docs/results,
    /// session 35.
    pub height_threshold: f32,
    /// The student acts with a sample of its Gaussian (true) or its mean (false).
    pub sample_actions: bool,
    /// DAgger's mixing (Ross et al. 2011), beta: the share of each pool's envs (the first
    /// `round(beta * envs_per_behavior)`) that act with their labelling teacher's mean
    /// (converted to the student's units) instead of the student's action, so that the
    /// student is also labelled along the teachers' own trajectories (a stand-up the student
    /// cannot yet do). Beta falls linearly from this value at iteration 0 to 0 at
    /// `teacher_action_iterations`. 0 (default): the student always acts (the paper's
    /// Algorithm 1).
    #[serde(default)]
    pub teacher_action_share: f64,
    /// Iterations over which `teacher_action_share` falls to 0.
    #[serde(default)]
    pub teacher_action_iterations: u64,
    /// Gradient-norm clip.
    pub max_grad_norm: f32,
    /// Iterations between checkpoints.
    pub checkpoint_every: u64,
    /// Checkpoints kept (0 = all).
    pub keep_checkpoints: usize,
    /// Simulation threads per pool (0 = one per core).
    pub threads: usize,
    /// The student's network (its `moe_experts`, `expert_hidden`, `gate_hidden`).
    pub net: NetConfig,
    /// The standing pool's env: the walking teacher's, so randomization is stage 1's.
    pub walk_env: EnvConfig,
    /// The fallen pool's env: the recovery teacher's.
    pub recover_env: EnvConfig,
}

/// `pool`'s simulator settings with the student's one action convention (both pools step
/// the student's actions alike; each teacher's labels are converted to it state by state,
/// `crate::label_units`): the walker's scale standing, and where the recovery teacher
/// schedules its scale by posture (`sim.upright_action_scale`), its scale lying down and its
/// bands, so that each teacher's labels are near its own units where it labels: a walking
/// teacher at 0.25 and the recovery recipe (1.0 lying, 0.075 standing) give a student at 1.0
/// lying and 0.25 standing.
fn student_sim(
    pool: &ahc_sim::SimConfig,
    walk: &ahc_sim::SimConfig,
    recover: &ahc_sim::SimConfig,
) -> ahc_sim::SimConfig {
    let standing = walk.upright_action_scale.unwrap_or(walk.action_scale);
    let mut sim = pool.clone();
    sim.action_mode = walk.action_mode;
    if recover.upright_action_scale.is_some() {
        sim.action_scale = recover.action_scale;
        sim.upright_action_scale = Some(standing);
        sim.upright_band = recover.upright_band;
        sim.upright_leg_band = recover.upright_leg_band;
        sim.upright_shin_band = recover.upright_shin_band;
    } else {
        sim.action_scale = walk.action_scale;
        sim.upright_action_scale = walk.upright_action_scale;
        sim.upright_band = walk.upright_band;
        sim.upright_leg_band = walk.upright_leg_band;
        sim.upright_shin_band = walk.upright_shin_band;
    }
    sim
}

/// A teacher's env for stage 2 (the paper: "the same domain randomization as the
/// behavior-specific policy training"): the randomization at `level`, the level its teacher
/// trained at last, held there (the curriculum on at that level with a step of 0; a teacher
/// trained without the curriculum gives the configured ranges, level 1); no upward force
/// lifts the robot. (Before session 35 the curriculum was switched off here, which put both
/// pools at the full ranges, level 1: the shipped recovery teacher, trained to level 0.1,
/// then stood up in 8 % of the fallen pool's episodes instead of about 90 %.)
fn stage2_env(mut env: EnvConfig, level: f64) -> EnvConfig {
    let cur = &mut env.randomization.curriculum;
    if cur.enabled {
        cur.initial_level = level;
        cur.step = 0.0;
    }
    env.recover.force_curriculum.enabled = false;
    env
}

impl DistillConfig {
    /// DAgger's beta at iteration `it`: `teacher_action_share` falling linearly to 0 at
    /// `teacher_action_iterations`.
    pub fn teacher_action_share_at(&self, it: u64) -> f64 {
        if it >= self.teacher_action_iterations {
            return 0.0;
        }
        self.teacher_action_share * (1.0 - it as f64 / self.teacher_action_iterations as f64)
    }

    /// The number of a pool's envs that act with their teacher at iteration `it`.
    pub fn teacher_driven_envs(&self, it: u64) -> usize {
        (self.teacher_action_share_at(it) * self.envs_per_behavior as f64).round() as usize
    }

    /// A preset for the two teacher runs (their envs are read from their `config.toml`).
    pub fn preset(preset: Preset, walk: &Path, recover: &Path) -> Result<Self> {
        let w: TrainConfig = read_config(walk)?;
        let r: TrainConfig = read_config(recover)?;
        if w.env.task != ahc_env::TaskKind::Walk {
            return Err(TrainError::run(walk, "not a walking teacher run"));
        }
        if r.env.task != ahc_env::TaskKind::Recover {
            return Err(TrainError::run(recover, "not a recovery teacher run"));
        }
        let (name, envs, iterations, net, keep) = match preset {
            Preset::Paper => ("paper", 4096, 2000, NetConfig::paper(), 5),
            Preset::Cpu => ("cpu", 64, 100, NetConfig::cpu(), 3),
        };
        Ok(Self {
            preset: name.into(),
            seed: 0,
            walk_teacher: walk.to_path_buf(),
            recover_teacher: recover.to_path_buf(),
            envs_per_behavior: envs,
            iterations,
            steps_per_env: 32,
            epochs: 5,
            minibatches: 4,
            learning_rate: 1e-3,
            mse_coef: 0.1,
            kl_coef: 0.5,
            height_threshold: 0.6,
            sample_actions: false,
            teacher_action_share: 0.0,
            teacher_action_iterations: 0,
            max_grad_norm: 1.0,
            checkpoint_every: 20,
            keep_checkpoints: keep,
            threads: 0,
            net,
            recover_env: stage2_env(
                EnvConfig {
                    sim: student_sim(&r.env.sim, &w.env.sim, &r.env.sim),
                    ..r.env.clone()
                },
                trained_randomization_level(recover)?,
            ),
            walk_env: stage2_env(
                EnvConfig {
                    sim: student_sim(&w.env.sim, &w.env.sim, &r.env.sim),
                    ..w.env
                },
                trained_randomization_level(walk)?,
            ),
        })
    }

    pub fn validate(&self) -> Result<()> {
        self.walk_env.validate()?;
        self.recover_env.validate()?;
        let (w, r) = (&self.walk_env.sim, &self.recover_env.sim);
        if w.posture_scale() != r.posture_scale() || w.action_mode != r.action_mode {
            return Err(TrainError::config(
                "recover_env.sim.action_scale / upright_action_scale / upright bands / action_mode",
                format!("{:?} / {:?}", r.posture_scale(), r.action_mode),
                format!(
                    "differ from walk_env's {:?} / {:?}: the student acts in both pools with \
                     one action convention",
                    w.posture_scale(),
                    w.action_mode
                ),
            ));
        }
        self.net.validate()?;
        crate::error::require_positive(&[
            ("envs_per_behavior", self.envs_per_behavior as u64),
            ("steps_per_env", self.steps_per_env as u64),
            ("epochs", self.epochs as u64),
            ("minibatches", self.minibatches as u64),
            ("iterations", self.iterations),
            ("checkpoint_every", self.checkpoint_every),
        ])?;
        if 2 * self.envs_per_behavior * self.steps_per_env < self.minibatches {
            return Err(TrainError::config(
                "minibatches",
                self.minibatches,
                format!(
                    "more than the {} samples of an iteration (2 x envs_per_behavior x \
                     steps_per_env)",
                    2 * self.envs_per_behavior * self.steps_per_env
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.teacher_action_share) {
            return Err(TrainError::config(
                "teacher_action_share",
                self.teacher_action_share,
                "must be in [0, 1]",
            ));
        }
        if self.teacher_action_share > 0.0 && self.teacher_action_iterations == 0 {
            return Err(TrainError::config(
                "teacher_action_iterations",
                0,
                "must be > 0 when teacher_action_share > 0 (the iterations over which it falls to 0)",
            ));
        }
        let nonneg = [("mse_coef", self.mse_coef), ("kl_coef", self.kl_coef)];
        if !(self.learning_rate > 0.0) {
            return Err(TrainError::config(
                "learning_rate",
                self.learning_rate,
                "must be > 0",
            ));
        }
        if let Some((k, v)) = nonneg.iter().find(|(_, v)| !(*v >= 0.0)) {
            return Err(TrainError::config(k, v, "must be >= 0"));
        }
        if self.net.moe_experts == 0 {
            return Err(TrainError::config("net.moe_experts", 0, "must be >= 1"));
        }
        Ok(())
    }
}

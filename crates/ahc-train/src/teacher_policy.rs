//! A trained stage-1 teacher loaded for inference (distillation labels, evaluation): the actor
//! of the newest complete checkpoint of a run directory, with its observation normalizer.
//!
//! Input: the teacher's actor observation `[N, H*69 + 69 + 51]` (history ++ proprioception ++
//! privileged, raw); output: mean actions `[N, 20]`; `log_std`: `[20]`.

use crate::error::{Result, TrainError};
use std::path::{Path, PathBuf};

use ahc_env::VecEnv;
use ahc_nn::RunningNorm;
use ahc_run::checkpoints::Checkpoints;
use burn::module::Module;

use crate::run_setup::{read_config, read_norm};
use crate::teacher_ac::{TeacherModel, teacher};
use crate::teacher_run::TrainConfig;
use crate::tensors::{t2, vals};

/// A teacher's actor, ready for inference.
pub struct TeacherPolicy {
    pub run: PathBuf,
    pub iteration: u64,
    pub cfg: TrainConfig,
    model: TeacherModel,
    norm: RunningNorm,
    /// The normalizer's least std per feature (`teacher_ac::privileged_floor`), as in training.
    floor: Vec<f64>,
    history_dim: usize,
    actor_in: usize,
    log_std: Vec<f32>,
}

/// The curricula's state saved with a teacher checkpoint (`dir/curriculum.json`).
fn curriculum_state(dir: &Path) -> Result<ahc_env::vec_env::CurriculumState> {
    let path = dir.join("curriculum.json");
    let bytes = std::fs::read(&path).map_err(TrainError::at(&path))?;
    serde_json::from_slice(&bytes).map_err(TrainError::at(&path))
}

/// The randomization level the teacher run `run` trained at last, in [0, 1]: its newest
/// complete checkpoint's where its randomization curriculum was on, else 1 (the configured
/// ranges throughout).
pub fn trained_randomization_level(run: &Path) -> Result<f64> {
    let cfg: TrainConfig = read_config(run)?;
    if !cfg.env.randomization.curriculum.enabled {
        return Ok(1.0);
    }
    let (_, dir) = Checkpoints::new(run, 0)
        .latest()
        .ok_or_else(|| TrainError::run(run, "no complete checkpoint"))?;
    Ok(curriculum_state(&dir)?.randomization_level)
}

impl TeacherPolicy {
    /// Loads the newest complete checkpoint of the teacher run `run`; errors name the file.
    pub fn load(run: &Path) -> Result<Self> {
        let mut cfg: TrainConfig = read_config(run)?;
        let (iteration, dir) = Checkpoints::new(run, 0).latest().ok_or_else(|| {
            TrainError::run(
                run,
                format!(
                    "no complete checkpoint (train the teacher first: ahc train --task ... \
                     --out {})",
                    run.display()
                ),
            )
        })?;
        // HoST's action bound moves the action scale while the teacher trains: the checkpoint
        // records the one its actor was trained to (mean over the envs).
        if cfg.env.recover.force_curriculum.action_scale_step > 0.0 {
            if let Some(alpha) = curriculum_state(&dir)?.action_scale {
                cfg.env.sim.action_scale = alpha;
            }
        }
        // The widths come from the env the teacher was trained on (one env is enough).
        let probe = VecEnv::new(cfg.env.clone(), 1, 1, 0)?;
        let (h, d, p) = (
            probe.history_len() * probe.obs_dim(),
            probe.obs_dim(),
            probe.privileged_dim(),
        );
        let mut ac = teacher(
            &cfg.net,
            h,
            d + p,
            d + p,
            ahc_sim::NUM_JOINTS,
            probe.num_groups(),
            cfg.ppo.max_grad_norm,
            cfg.seed,
        );
        let path = dir.join("model.safetensors");
        let bytes = std::fs::read(&path).map_err(TrainError::at(&path))?;
        let model = ac.model.take().expect("fresh teacher has its model");
        let model = ahc_nn::checkpoint::from_bytes(model, bytes, &path)?;
        let model = model.valid();
        let norm = read_norm(&dir, "actor_norm.json", h + d + p)?;
        let floor = crate::teacher_ac::privileged_floor(h + d + p, &cfg.env.randomization);
        let log_std = vals(model.actor.log_std());
        Ok(Self {
            run: run.to_path_buf(),
            iteration,
            cfg,
            model,
            norm,
            floor,
            history_dim: h,
            actor_in: d + p,
            log_std,
        })
    }

    /// Width of the actor observation.
    pub fn input_dim(&self) -> usize {
        self.history_dim + self.actor_in
    }

    /// Mean actions `[N, 20]` for raw actor observations `[N, input_dim]`.
    pub fn mean(&self, actor_obs: &[f32]) -> Vec<f32> {
        let w = self.input_dim();
        let n = actor_obs.len() / w;
        if n == 0 {
            return Vec::new();
        }
        let mut x = actor_obs.to_vec();
        self.norm.normalize_floored(&mut x, &self.floor);
        let dev = ahc_nn::device();
        let x = t2(&x, n, w, &dev);
        let hist = x.clone().slice([0..n, 0..self.history_dim]);
        let cur = x.slice([0..n, self.history_dim..w]);
        vals(self.model.actor.forward(hist, cur))
    }

    /// The actor's log standard deviation per action, `[20]`.
    pub fn log_std(&self) -> &[f32] {
        &self.log_std
    }

    /// The teacher's action scale over an env's (their `sim.posture_scale()`s) where that is one
    /// factor at every state: it turns a teacher action into that env's units (both
    /// `q_default + s(x) a`, so the same joint target). Errors when either side acts relative
    /// to the current joint positions (`ActionMode::Current` or `Offset`), when the default
    /// poses differ ([`crate::label_units::check_convertible`]), or when the ratio moves with
    /// the posture ([`ahc_sim::pd::PostureScale::ratio_everywhere`]).
    pub fn scale_ratio(&self, env: &ahc_sim::SimConfig) -> Result<f64> {
        let own = &self.cfg.env.sim;
        crate::label_units::check_convertible(own, env)
            .map_err(|m| TrainError::run(&self.run, m))?;
        let ratio = own.posture_scale().ratio_everywhere(&env.posture_scale());
        let Some(r) = ratio else {
            return Err(TrainError::run(
                &self.run,
                format!(
                    "sim.action_scale {} (upright {:?}) over upright_band {:?}, upright_leg_band \
                     {:?} and upright_shin_band {:?} here, {} (upright {:?}) over {:?}, {:?} and \
                     {:?} in the env: a posture-dependent action scale converts by one factor \
                     only when both sides share it up to that factor (the ratio of the action \
                     scales equal to that of the upright ones); otherwise the conversion moves \
                     with the state (`label_units`, what distillation uses), or the teacher \
                     acts in its own convention (what evaluation does)",
                    own.action_scale,
                    own.upright_action_scale,
                    own.upright_band,
                    own.upright_leg_band,
                    own.upright_shin_band,
                    env.action_scale,
                    env.upright_action_scale,
                    env.upright_band,
                    env.upright_leg_band,
                    env.upright_shin_band
                ),
            ));
        };
        Ok(r)
    }

    /// [`TeacherPolicy::mean`] for an env whose actions are in units of `env_scale` (its
    /// `sim.action_scale`): the last actions in the rows (every history step and the current
    /// observation) are turned into the teacher's units first and the mean back into the env's,
    /// so the teacher asks for the joint targets it was trained to. The identity when the
    /// scales agree.
    pub fn mean_for_env(&self, actor_obs: &[f32], env: &ahc_sim::SimConfig) -> Result<Vec<f32>> {
        let r = self.scale_ratio(env)?;
        if (r - 1.0).abs() < 1e-12 {
            return Ok(self.mean(actor_obs));
        }
        let blocks = self.history_dim / ahc_env::obs::PROPRIO_DIM + 1;
        let mut x = actor_obs.to_vec();
        for row in x.chunks_mut(self.input_dim()) {
            for i in ahc_env::obs::last_action_slots(blocks) {
                row[i] /= r as f32;
            }
        }
        let mut m = self.mean(&x);
        m.iter_mut().for_each(|v| *v *= r as f32);
        Ok(m)
    }

    /// [`TeacherPolicy::log_std`] in the units of an env's `sim.action_scale`.
    pub fn log_std_for_env(&self, env: &ahc_sim::SimConfig) -> Result<Vec<f32>> {
        let ln_r = self.scale_ratio(env)?.ln() as f32;
        Ok(self.log_std.iter().map(|v| v + ln_r).collect())
    }
}

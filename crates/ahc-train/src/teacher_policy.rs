//! A trained stage-1 teacher loaded for inference (distillation labels, evaluation): the actor
//! of the newest complete checkpoint of a run directory, with its observation normalizer.
//!
//! Input: the teacher's actor observation `[N, H*69 + 69 + 51]` (history ++ proprioception ++
//! privileged, raw); output: mean actions `[N, 20]`; `log_std`: `[20]`.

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
    history_dim: usize,
    actor_in: usize,
    log_std: Vec<f32>,
}

impl TeacherPolicy {
    /// Loads the newest complete checkpoint of the teacher run `run`; errors name the file.
    pub fn load(run: &Path) -> Result<Self, String> {
        let cfg: TrainConfig = read_config(run)?;
        let (iteration, dir) = Checkpoints::new(run, 0).latest().ok_or_else(|| {
            format!(
                "{}: no complete checkpoint (train the teacher first: ahc train --task ... --out {})",
                run.display(),
                run.display()
            )
        })?;
        // The widths come from the env the teacher was trained on (one env is enough).
        let probe = VecEnv::new(cfg.env.clone(), 1, 1, 0).map_err(|e| e.to_string())?;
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
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let model = ac.model.take().expect("fresh teacher has its model");
        let model =
            ahc_nn::checkpoint::from_bytes(model, bytes, &path).map_err(|e| e.to_string())?;
        let model = model.valid();
        let norm = read_norm(&dir, "actor_norm.json", h + d + p)?;
        let log_std = vals(model.actor.log_std());
        Ok(Self {
            run: run.to_path_buf(),
            iteration,
            cfg,
            model,
            norm,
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
        self.norm.normalize(&mut x);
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
}

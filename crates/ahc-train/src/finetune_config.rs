//! Settings of stage 2b, multi-task fine-tuning (`ahc finetune`); written to the run's
//! `config.toml`.

use crate::error::{Result, TrainError};
use std::path::{Path, PathBuf};

use ahc_env::{EnvConfig, SceneKind};
use ahc_nn::NetConfig;
use ahc_rl::ppo::PpoConfig;
use serde::{Deserialize, Serialize};

use crate::amp::AmpConfig;
use crate::distill_config::DistillConfig;
use crate::run_setup::read_config;
use crate::shared_ac::CriticMode;
use crate::teacher_run::{Preset, TrainConfig};

/// Gradient surgery between the walk and recover actor gradients.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SurgeryMode {
    /// Plain sum (the "noPC" ablation).
    Off,
    /// If the gradients conflict, project one (chosen at random each update) onto the normal
    /// plane of the other (the paper).
    OneRandom,
    /// Project both (Yu et al.'s PCGrad for two tasks).
    Symmetric,
}

impl From<SurgeryMode> for ahc_rl::pcgrad::Surgery {
    fn from(m: SurgeryMode) -> Self {
        match m {
            SurgeryMode::Off => Self::Off,
            SurgeryMode::OneRandom => Self::OneRandom,
            SurgeryMode::Symmetric => Self::Symmetric,
        }
    }
}

/// The paper's Table 2 rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ablation {
    /// Shared critic, no PCGrad.
    ScNopc,
    /// Shared critic, PCGrad.
    ScPc,
    /// Behavior critics, no PCGrad.
    BcNopc,
    /// Behavior critics, PCGrad (AHC).
    BcPc,
}

impl Ablation {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "sc-nopc" => Ok(Self::ScNopc),
            "sc-pc" => Ok(Self::ScPc),
            "bc-nopc" => Ok(Self::BcNopc),
            "bc-pc" => Ok(Self::BcPc),
            _ => Err(TrainError::config(
                "--ablation",
                s,
                "expected sc-nopc, sc-pc, bc-nopc or bc-pc",
            )),
        }
    }

    pub fn settings(self) -> (CriticMode, SurgeryMode) {
        match self {
            Self::ScNopc => (CriticMode::Shared, SurgeryMode::Off),
            Self::ScPc => (CriticMode::Shared, SurgeryMode::OneRandom),
            Self::BcNopc => (CriticMode::Behavior, SurgeryMode::Off),
            Self::BcPc => (CriticMode::Behavior, SurgeryMode::OneRandom),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FinetuneConfig {
    /// Which preset the values started from (informative).
    pub preset: String,
    /// Seed of every random stream of the run (envs, initial weights, minibatches).
    pub seed: u64,
    /// The distillation run whose student starts the shared actor.
    pub from: PathBuf,
    pub iterations: u64,
    /// Envs per task worker (each extra MPI rank of a task adds as many).
    pub envs_per_task: usize,
    /// Adam's learning rate for the shared actor (paper: 1e-4).
    pub actor_learning_rate: f64,
    /// PPO settings; `learning_rate` is the critics'; the adaptive rate is off (the actor's rate
    /// must be the same on every worker).
    pub ppo: PpoConfig,
    /// How the two tasks' actor gradients combine (PCGrad or a plain sum).
    pub surgery: SurgeryMode,
    /// One critic set per behavior or one shared by both (the paper's BC / SC).
    pub critics: CriticMode,
    /// Weights of the recovery reward groups in the multi-critic advantage (behavior critics)
    /// or in the summed reward (shared critic); empty: the recovery env's
    /// `recover.group_weights`.
    pub recover_group_weights: Vec<f32>,
    /// Iterations between checkpoints.
    pub checkpoint_every: u64,
    pub keep_checkpoints: usize,
    /// Simulation threads per worker (0 = one per core, shared by the workers).
    pub threads: usize,
    /// Critic and discriminator sizes (the actor's come from the student).
    pub net: NetConfig,
    /// The student's network (to rebuild the actor).
    pub student_net: NetConfig,
    pub walk_env: EnvConfig,
    pub recover_env: EnvConfig,
    pub walk_amp: AmpConfig,
    pub recover_amp: AmpConfig,
}

impl FinetuneConfig {
    /// A preset for the distillation run `from`: its envs moved onto the terrain grid with the
    /// curriculum, the teachers' AMP settings.
    pub fn preset(preset: Preset, from: &Path) -> Result<Self> {
        let d: DistillConfig = read_config(from)?;
        let w: TrainConfig = read_config(&d.walk_teacher)?;
        let r: TrainConfig = read_config(&d.recover_teacher)?;
        let (mut walk_env, mut recover_env) = (d.walk_env.clone(), d.recover_env.clone());
        walk_env.scene = SceneKind::Grid;
        recover_env.scene = SceneKind::Grid;
        // Distillation holds each pool's randomization at its teacher's last level (a step of
        // 0); fine-tuning moves it on from there with the teacher's own curriculum step.
        walk_env.randomization.curriculum.step = w.env.randomization.curriculum.step;
        recover_env.randomization.curriculum.step = r.env.randomization.curriculum.step;
        let (name, envs, iterations, keep) = match preset {
            Preset::Paper => ("paper", 4096, 5000, 5),
            Preset::Cpu => ("cpu", 64, 100, 3),
        };
        // Every worker must take the same minibatch steps (each one exchanges gradients):
        // no rate adapted to a worker's own KL, and no early stop on it (`max_kl`). The
        // teacher's rate schedule and symmetry augmentation are its own training's.
        let ppo = PpoConfig {
            adaptive_lr: false,
            max_kl: 0.0,
            learning_rate_schedule: Vec::new(),
            symmetry: false,
            ..r.ppo.clone()
        };
        Ok(Self {
            preset: name.into(),
            seed: 0,
            from: from.to_path_buf(),
            iterations,
            envs_per_task: envs,
            actor_learning_rate: 1e-4,
            ppo: PpoConfig {
                group_weights: Vec::new(),
                ..ppo
            },
            surgery: SurgeryMode::OneRandom,
            critics: CriticMode::Behavior,
            recover_group_weights: Vec::new(),
            checkpoint_every: 10,
            keep_checkpoints: keep,
            threads: 0,
            net: w.net.clone(),
            student_net: d.net.clone(),
            walk_env,
            recover_env,
            walk_amp: w.amp,
            recover_amp: r.amp,
        })
    }

    pub fn validate(&self) -> Result<()> {
        self.walk_env.validate()?;
        self.recover_env.validate()?;
        self.ppo.validate()?;
        self.net.validate()?;
        if self.ppo.adaptive_lr {
            return Err(TrainError::config(
                "ppo.adaptive_lr",
                true,
                "must be false for fine-tuning (one actor rate for every worker)",
            ));
        }
        if !self.ppo.learning_rate_schedule.is_empty() {
            return Err(TrainError::config(
                "ppo.learning_rate_schedule",
                format!("{:?}", self.ppo.learning_rate_schedule),
                "must be empty for fine-tuning (its rates are actor_learning_rate and \
                 ppo.learning_rate)",
            ));
        }
        if self.ppo.max_kl > 0.0 {
            return Err(TrainError::config(
                "ppo.max_kl",
                self.ppo.max_kl,
                "must be 0 for fine-tuning: a worker that stopped its iteration on its own KL \
                 would leave the others waiting in the gradient exchange",
            ));
        }
        crate::error::require_positive(&[
            ("envs_per_task", self.envs_per_task as u64),
            ("iterations", self.iterations),
            ("checkpoint_every", self.checkpoint_every),
        ])?;
        crate::error::require_minibatches_divide(
            self.ppo.minibatches,
            "envs_per_task * ppo.steps_per_env",
            self.envs_per_task * self.ppo.steps_per_env,
        )?;
        if !(self.actor_learning_rate > 0.0) {
            return Err(TrainError::config(
                "actor_learning_rate",
                self.actor_learning_rate,
                "must be > 0",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped recovery teacher trains with `max_kl = 0.5`; fine-tuning from it must not
    /// stop one worker's iteration on that worker's KL (the other worker then waited in a
    /// gradient exchange while this one gathered metrics: "ranks called different operations").
    #[test]
    fn fine_tuning_takes_every_minibatch_step_on_every_worker() {
        let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../policies");
        let (walk, recover) = (root.join("walk-teacher"), root.join("recover-in-training"));
        let r: TrainConfig = read_config(&recover).unwrap();
        assert!(r.ppo.max_kl > 0.0, "the case this test is about");
        let d = DistillConfig::preset(Preset::Cpu, &walk, &recover).unwrap();
        let dir = std::env::temp_dir().join(format!("ahc-ft-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("config.toml"), toml::to_string(&d).unwrap()).unwrap();
        let mut cfg = FinetuneConfig::preset(Preset::Cpu, &dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!((cfg.ppo.max_kl, cfg.ppo.adaptive_lr), (0.0, false));
        cfg.validate().unwrap();
        cfg.ppo.max_kl = 0.5;
        let err = cfg.validate().unwrap_err().to_string();
        assert!(err.contains("ppo.max_kl = 0.5"), "{err}");
    }
}

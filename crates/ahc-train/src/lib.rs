//! ahc-train: the training stages on burn.
//!
//! - [`amp`]: the AMP discriminator in the loop and the env wrapper that adds the style reward.
//! - [`teacher_ac`]: the stage-1 teacher (history encoder, actor, one critic per reward group) as
//!   a PPO `ActorCritic`.
//! - [`teacher_env`]: the G1 tasks as an `ahc_rl` `VecEnvironment` for privileged teachers.
//! - [`teacher_policy`]: a trained teacher loaded for inference.
//! - [`teacher_run`]: `ahc train`: presets, overrides, the run directory, metrics, checkpoints,
//!   resume.
//! - [`distill`], [`distill_config`], [`distill_loss`]: `ahc distill`, DAgger from the two
//!   teachers into the MoE student.
//! - [`finetune`], [`finetune_config`], [`shared_ac`], [`task_env`]: `ahc finetune`, the
//!   task workers with their critics and discriminators, the shared actor with PCGrad.
//! - [`label_units`]: a teacher's actions in a student env's units, state by state.
//! - [`error`]: [`TrainError`], what every stage returns.
//! - [`export`]: the trained student as plain data (`ahc_onnx::PolicySpec`) for deployment.
//! - [`ppo_loss`]: action sampling and the PPO minibatch loss, shared by every actor-critic.
//! - [`run_setup`]: creating or reopening a run directory (shared by every stage).
//! - [`runner`]: the one training loop every stage runs in (metrics, progress, checkpoints,
//!   the wall-time budget).
//! - [`student`]: the MoE student actor (proprioception only).
//! - [`tensors`]: slices in and out of tensors.
//! - [`update_floor`]: the matrix products of a teacher's update alone (`ahc bench learn`).

pub mod amp;
pub mod distill;
pub mod distill_config;
pub mod distill_loss;
pub mod error;
pub mod export;
pub mod finetune;
pub mod finetune_config;
pub mod label_units;
pub mod overrides;
pub mod ppo_loss;
pub mod run_setup;
pub mod runner;
pub mod shared_ac;
pub mod student;
pub mod task_env;
pub mod teacher_ac;
pub mod teacher_env;
pub mod teacher_policy;
pub mod teacher_run;
pub mod tensors;
pub mod update_floor;
pub mod warm_start;

pub use error::TrainError;

/// The seed of one network's initial weights (`"teacher"`, `"student"`, `"discriminator"`),
/// derived from the run's seed through its own named stream: the same run seed gives the same
/// initial weights, and each network draws independently of the others.
pub fn init_seed(seed: u64, network: &str) -> u64 {
    use rand::Rng;
    ahc_sim::rng::stream(seed, 0, &format!("init/{network}")).random()
}

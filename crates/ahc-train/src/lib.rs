//! ahc-train: the training stages on burn.
//!
//! - [`amp`]: the AMP discriminator in the loop and the env wrapper that adds the style reward.
//! - [`teacher_ac`]: the stage-1 teacher (history encoder, actor, one critic per reward group) as
//!   a PPO `ActorCritic`.
//! - [`teacher_run`]: `ahc train`: presets, overrides, the run directory, metrics, checkpoints,
//!   resume.
//! - [`tensors`]: slices in and out of tensors.

pub mod amp;
pub mod teacher_ac;
pub mod teacher_run;
pub mod tensors;

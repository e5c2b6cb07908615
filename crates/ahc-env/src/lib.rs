//! ahc-env: the two behaviors of AHC as vectorized environments.
//!
//! - [`vec_env`]: [`VecEnv`], the batched API (reset, step -> observations, privileged
//!   observations, rewards per group, terminated / truncated, episode sums per term).
//! - [`slot`]: one env: command, actions, feet, episode clock, randomization, history.
//! - [`config`]: [`EnvConfig`] with the walk and recover presets.
//! - [`eval_scene`]: [`EvalSceneConfig`], the paper's evaluation patches as a scene (one
//!   episode per env, forward speed command fixed per episode).
//! - [`obs`]: the privileged observation, and the 69-dim proprioception re-exported from
//!   `ahc_robot` (as [`history`], the 10-step history); [`mirror`]: their left-right mirror image and the action's.
//! - [`command`]: velocity commands; [`randomization`]: the paper's 12 randomization terms;
//!   [`level_curriculum`]: the success-driven level both the randomization curriculum and the
//!   clip starts' phase curriculum move.
//! - [`context`]: what a reward term sees ([`StepContext`]); [`term`]: the [`Term`] trait;
//!   [`terms`]: the paper's walking and recovery terms; [`term_set`]: a task's terms after
//!   config, grouped.

pub mod command;
pub mod config;
pub mod context;
pub mod error;
pub mod eval_scene;
/// The proprioception history, defined with the proprioception in `ahc_robot`.
pub use ahc_robot::history;
pub mod level_curriculum;
pub mod mirror;
pub mod obs;
pub mod randomization;
pub mod slot;
pub mod term;
pub mod term_set;
pub mod terms;
pub mod vec_env;

pub use config::{EnvConfig, SceneKind, TaskKind};
pub use context::{FeetState, RobotInfo, StepContext};
pub use error::EnvError;
pub use eval_scene::EvalSceneConfig;
pub use term::{Combine, RewardGroup, Term, TermEntry};
pub use vec_env::{EpisodeStats, VecEnv};

//! ahc-eval: the paper's evaluation protocol (Table 1) for any policy behind [`EvalPolicy`].
//!
//! Four 8 m x 8 m patches (plane, slope 12-16 deg, hurdles 0.08-0.10 m: 3 for locomotion and 8
//! for recovery, discrete blocks 0.08-0.10 m; `ahc_terrain::build_eval`), `envs_per_patch` envs
//! on each (paper: 4 x 250 = 1000), one trial per env.
//!
//! - Locomotion: a forward speed command U(0.4, 1.0) m/s fixed per episode; success = 8 m of
//!   +x progress within 20 s without termination; walking off a side of the patch ends the
//!   trial, a fall ends it only for single-behavior policies; distance = mean +x distance over all trials.
//! - Recovery: the recover task's fallen start; success = head above the standing height
//!   (1 m) and no fall (base below 0.5 m) afterwards until 10 s.
//!
//! Map: [`config`] ([`EvalConfig`]), [`policy`] ([`EvalPolicy`], [`PolicyInput`]), [`rules`]
//! (the per-step judge of a trial), [`runner`] ([`run_locomotion`], [`run_recovery`],
//! [`run_table`], [`PatchRun`]), [`report`] ([`EvalReport`], [`compare_markdown`]),
//! [`paper`] (Table 1's published rows), [`error`].

pub mod config;
pub mod error;
pub mod paper;
pub mod policy;
pub mod report;
pub mod rules;
pub mod runner;

pub use config::EvalConfig;
pub use error::EvalError;
pub use policy::{EvalPolicy, PolicyInput, ZeroPolicy};
pub use report::{EvalReport, PatchResult, compare_markdown, wilson_interval};
pub use rules::{Judge, Outcome, Trial};
pub use runner::{PatchRun, run_locomotion, run_recovery, run_table};

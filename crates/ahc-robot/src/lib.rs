//! ahc-robot: the Unitree G1 as plain data and arithmetic, with no simulator, network library or
//! MPI, so the robot's computer runs the same code as training.
//!
//! - [`config`]: [`SimConfig`], the control settings training and the robot share (control
//!   rate, gains, action scale and mode, default pose), with the simulator's own.
//! - [`robot`]: the 20 policy joints (paper order), their limits, gains and default pose.
//! - [`state`]: [`RobotState`], what the observation reads (from the simulator or the robot).
//! - [`math`]: quaternion rotations and ramps.
//! - [`pd`]: PD control and action decoding (`q_target = default_q + scale * a`), the posture
//!   scale of `sim.upright_action_scale`.
//! - [`proprio`]: the 69-value proprioceptive observation.
//! - [`history`]: the proprioception history the policies read.
//! - [`rows`]: the policies' input rows (teacher actor and critics, student), one layout.
//!
//! `ahc-sim` re-exports the first five and `ahc-env` the last two under their old paths
//! (`ahc_sim::pd`, `ahc_env::obs`, ...).

pub mod config;
pub mod error;
pub mod history;
pub mod math;
pub mod pd;
pub mod proprio;
pub mod robot;
pub mod rows;
pub mod state;

pub use config::{ActionMode, Collisions, SimConfig};
pub use error::ConfigError;
pub use robot::{JOINTS, NUM_JOINTS};
pub use state::{ResetState, RobotState};

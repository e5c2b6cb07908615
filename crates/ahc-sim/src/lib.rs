//! ahc-sim: the only crate of ahc that touches MuJoCo.
//!
//! - [`robot`]: the paper's 20-DoF G1 (joint order, motor order, limits, gain groups).
//! - [`config`]: rates, solver, collisions, PD gains, default pose ([`SimConfig`]).
//! - [`model`]: builds the 20-DoF model from mjlab's `g1.xml` via MjSpec, on a plane or a height
//!   field ([`build_g1`]); [`layout`] resolves the indices once.
//! - [`pd`]: the PD law and the action decoding shared with deployment.
//! - [`robot_sim`]: one robot in its own `MjData`: PD at the physics rate, state read-out,
//!   divergence reset. [`batch`]: N of them over a thread pool ([`BatchSim`]).
//! - [`physics`]: per-episode model parameters (friction, restitution, masses) on a model copy.
//! - [`state`]: what is read out ([`RobotState`]) and where a reset puts the robot.
//! - [`divergence`]: what counts as a diverged simulation.
//! - [`rng`]: named, seeded random streams.

pub mod batch;
pub mod divergence;
pub mod error;
pub mod layout;
pub mod logging;
pub mod model;
pub mod paths;
pub mod physics;
pub mod rng;
pub mod robot_sim;

/// The MuJoCo-free parts, under their old paths (`ahc_sim::pd`, ...): see `ahc_robot`.
pub use ahc_robot::{config, math, pd, robot, state};

pub use batch::BatchSim;
pub use config::{ActionMode, Collisions, SimConfig};
pub use divergence::{DivergenceEvent, DivergenceReason};
pub use error::SimError;
pub use model::{G1Model, Ground, build_g1, build_g1_visual};
pub use robot::{JOINTS, NUM_JOINTS};
pub use robot_sim::{RobotSim, SimSnapshot};
pub use state::{ResetState, RobotState};

/// Re-export of the MuJoCo bindings for code that needs what this crate does not wrap.
pub use mujoco_rs;

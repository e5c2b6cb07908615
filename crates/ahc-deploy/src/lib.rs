//! Deployment of the distilled / fine-tuned MoE student: an exported bundle, a runtime that
//! shares the training env's observation and action code, sim-to-sim, and the G1 adapter.
//!
//! # Workflow
//! ```text
//! ahc export  --policy RUN --out DIR    export_bundle(spec, &env_cfg, DIR)
//!             DIR/policy.json, DIR/policy.onnx, DIR/deploy.json        (bundle.rs, sidecar.rs)
//! ahc sim2sim --bundle DIR              run_sim2sim(DIR, &Sim2SimConfig, &EvalConfig)
//!             Table 1 in the training simulator and in the second one (default dt 0.002 x 10,
//!             PD at 500 Hz, optional gain, friction and latency offsets); gap table
//!                                                                     (sim2sim.rs, gap.rs)
//! ahc deploy  --bundle DIR --iface NAME run_robot(DIR, NAME, command, &Control)
//!             ahc_g1's state machine (zero torque -> default pose -> hold -> run -> damping)
//!             with the bundle's policy at 50 Hz                       (g1_policy.rs)
//! ```
//!
//! # The policy's input and output
//! Input row `[759]` = `history [10, 69]` (oldest first, the newest = the current
//! proprioception) `++ proprioception [69]`, the env's `history` and `obs` rows
//! (`ahc_env::obs::write_proprio`, `ahc_env::history::History`); output: 20 action means in
//! paper joint order, decoded as the simulator does (`ahc_sim::pd::decode_action`:
//! `q_target = default_q + action_scale * a` [rad]). [`PolicyRuntime`] (runtime.rs) runs it on
//! [`RawState`]s; the parity test (`tests/parity.rs`) checks it against the training env bit
//! for bit.
//!
//! Map: [`bundle`], [`sidecar`], [`runtime`], [`eval_policy`] (the network as an
//! `ahc_eval::EvalPolicy`), [`sim2sim`], [`gap`], [`g1_policy`], [`workflow`], [`error`].

pub mod bundle;
pub mod error;
#[cfg(feature = "sim")]
pub mod eval_policy;
pub mod g1_policy;
#[cfg(feature = "sim")]
pub mod gap;
pub mod runtime;
pub mod sidecar;
#[cfg(feature = "sim")]
pub mod sim2sim;
pub mod workflow;

pub use bundle::{Bundle, DEPLOY_JSON, POLICY_JSON, POLICY_ONNX, write_bundle};
pub use error::{DeployError, Result};
#[cfg(feature = "sim")]
pub use eval_policy::SpecPolicy;
pub use g1_policy::{
    CommandSource, FixedCommand, G1Policy, g1_config_from_sidecar, raw_state_from_observation,
};
#[cfg(feature = "sim")]
pub use gap::gap_markdown;
pub use runtime::{PolicyRuntime, RawState, write_input_row};
pub use sidecar::{HeldJoint, PolicyJoint, SIDECAR_FORMAT, Sidecar};
#[cfg(feature = "sim")]
pub use sim2sim::{Sim2SimConfig, Sim2SimReport, sim2sim, sim2sim_eval_configs};
pub use workflow::{ROBOT_DOMAIN, RobotArgs, run_robot, run_robot_with_keys};
#[cfg(feature = "sim")]
pub use workflow::{export_bundle, run_sim2sim};

//! The three deployment steps as functions for the CLI: export, sim-to-sim, robot.

use std::path::Path;

use ahc_env::EnvConfig;
use ahc_eval::EvalConfig;
use ahc_g1::{Control, RunReport, Transport};
use ahc_onnx::PolicySpec;

use crate::bundle::{Bundle, DEPLOY_JSON, write_bundle};
use crate::error::{DeployError, Result};
use crate::g1_policy::{FixedCommand, G1Policy, g1_config_from_sidecar};
use crate::runtime::PolicyRuntime;
use crate::sidecar::Sidecar;
use crate::sim2sim::{Sim2SimConfig, Sim2SimReport, sim2sim};

/// DDS domain of the G1's low-level topics.
pub const ROBOT_DOMAIN: u16 = 0;

/// Writes the bundle of `spec`, trained in envs configured by `env`, into `dir` and loads it
/// back (so a bundle that cannot be loaded is never reported as exported).
pub fn export_bundle(spec: PolicySpec, env: &EnvConfig, dir: &Path) -> Result<Bundle> {
    let sidecar = Sidecar::from_env(env);
    write_bundle(dir, &spec, &sidecar)?;
    Bundle::load(dir)
}

/// Loads the bundle in `dir` and evaluates it in its training simulator and in `cfg`'s.
pub fn run_sim2sim(
    dir: &Path,
    cfg: &Sim2SimConfig,
    eval_cfg: &EvalConfig,
) -> Result<Sim2SimReport> {
    let bundle = Bundle::load(dir)?;
    sim2sim(&bundle, cfg, eval_cfg)
}

/// Runs the bundle in `dir` on the G1 reachable on the network interface `iface`, with a fixed
/// velocity `command` (vx, vy [m/s], wz [rad/s]), until `control` shuts it down (see
/// `ahc_g1::run` for the state machine and `ahc_g1::spawn_stdin_keys` for keyboard control).
pub fn run_robot(
    dir: &Path,
    iface: &str,
    command: [f64; 3],
    control: &Control,
) -> Result<RunReport> {
    if let Some(i) = command.iter().position(|c| !c.is_finite()) {
        return Err(DeployError::input(
            format!("command[{i}]"),
            command[i],
            "must be finite",
        ));
    }
    let bundle = Bundle::load(dir)?;
    let config = g1_config_from_sidecar(&bundle.sidecar);
    config.validate(&dir.join(DEPLOY_JSON).display().to_string())?;
    let runtime = PolicyRuntime::new(&bundle);
    let mut policy = G1Policy::new(runtime, &bundle.sidecar, FixedCommand(command));
    let transport = Transport::open(iface, ROBOT_DOMAIN)?;
    Ok(ahc_g1::run(config, transport, &mut policy, control))
}

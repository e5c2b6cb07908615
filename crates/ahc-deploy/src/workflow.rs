//! The three deployment steps as functions for the CLI: export, sim-to-sim (both with the
//! `sim` feature), robot (also the lean `ahc-deploy` binary's).

use std::path::Path;

#[cfg(feature = "sim")]
use ahc_env::EnvConfig;
#[cfg(feature = "sim")]
use ahc_eval::EvalConfig;
use ahc_g1::{Control, RunReport, Transport};
#[cfg(feature = "sim")]
use ahc_onnx::PolicySpec;

#[cfg(feature = "sim")]
use crate::bundle::write_bundle;
use crate::bundle::{Bundle, DEPLOY_JSON};
use crate::error::{DeployError, Result};
use crate::g1_policy::{FixedCommand, G1Policy, g1_config_from_sidecar};
use crate::runtime::PolicyRuntime;
#[cfg(feature = "sim")]
use crate::sidecar::Sidecar;
#[cfg(feature = "sim")]
use crate::sim2sim::{Sim2SimConfig, Sim2SimReport, sim2sim};

/// DDS domain of the G1's low-level topics.
pub const ROBOT_DOMAIN: u16 = 0;

/// Writes the bundle of `spec`, trained in envs configured by `env`, into `dir` and loads it
/// back (so a bundle that cannot be loaded is never reported as exported).
#[cfg(feature = "sim")]
pub fn export_bundle(spec: PolicySpec, env: &EnvConfig, dir: &Path) -> Result<Bundle> {
    let sidecar = Sidecar::from_env(env);
    write_bundle(dir, &spec, &sidecar)?;
    Bundle::load(dir)
}

/// Loads the bundle in `dir` and evaluates it in its training simulator and in `cfg`'s.
#[cfg(feature = "sim")]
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

/// [`run_robot`] driven from the terminal, as `ahc deploy` and the lean `ahc-deploy` binary
/// run it: keys on stdin (Enter or `s` runs the policy, `d` damps, `q` damps and quits), and
/// Ctrl-C or SIGTERM damp and quit.
pub fn run_robot_with_keys(dir: &Path, iface: &str, command: [f64; 3]) -> Result<RunReport> {
    let control = Control::default();
    ahc_g1::spawn_stdin_keys(control.clone());
    ahc_g1::stop_on_signals(control.clone());
    eprintln!(
        "keys: Enter or s = run the policy, d = damping, q = damping and quit; Ctrl-C = damping and quit"
    );
    run_robot(dir, iface, command, &control)
}

/// What running a bundle on the robot takes, as command-line arguments: the lean `ahc-deploy`
/// binary's and `ahc deploy`'s (which adds `--robot`).
#[derive(Clone, Debug, clap::Args)]
pub struct RobotArgs {
    /// A bundle folder written by `ahc export`.
    #[arg(long)]
    pub bundle: std::path::PathBuf,
    /// The network interface the robot is on (e.g. eth0, enp3s0).
    #[arg(long)]
    pub iface: String,
    /// Velocity command vx [m/s].
    #[arg(long, default_value_t = 0.0)]
    pub vx: f64,
    /// Velocity command vy [m/s].
    #[arg(long, default_value_t = 0.0)]
    pub vy: f64,
    /// Yaw rate command [rad/s].
    #[arg(long, default_value_t = 0.0)]
    pub wz: f64,
}

impl RobotArgs {
    /// [`run_robot_with_keys`] with these arguments.
    pub fn run(&self) -> Result<RunReport> {
        run_robot_with_keys(&self.bundle, &self.iface, [self.vx, self.vy, self.wz])
    }
}

//! `ahc deploy --bundle DIR --robot g1 --iface NAME`: the exported policy on a Unitree G1 over
//! its low-level DDS interface (`rt/lowstate`, `rt/lowcmd`): zero torque -> 2 s to the default
//! pose -> hold -> run the policy (Enter or `s`) -> damping (`d`, `q` quits, or on any fault:
//! stale state, NaN or out-of-range action; Ctrl-C or SIGTERM: damping, then exit). See
//! `ahc_g1` for the safety rules.

use std::path::PathBuf;

use anyhow::{Result, anyhow};

#[derive(Clone, Copy, clap::ValueEnum)]
enum Robot {
    /// Unitree G1 (29 motors; the policy drives 20).
    G1,
}

#[derive(clap::Args)]
pub struct Args {
    /// A bundle folder written by `ahc export`.
    #[arg(long)]
    bundle: PathBuf,
    #[arg(long, value_enum, default_value = "g1")]
    robot: Robot,
    /// The network interface the robot is on (e.g. eth0, enp3s0).
    #[arg(long)]
    iface: String,
    /// Velocity command vx [m/s].
    #[arg(long, default_value_t = 0.0)]
    vx: f64,
    /// Velocity command vy [m/s].
    #[arg(long, default_value_t = 0.0)]
    vy: f64,
    /// Yaw rate command [rad/s].
    #[arg(long, default_value_t = 0.0)]
    wz: f64,
}

pub fn run(a: Args) -> Result<()> {
    let Robot::G1 = a.robot;
    let control = ahc_g1::Control::default();
    ahc_g1::spawn_stdin_keys(control.clone());
    ahc_g1::stop_on_signals(control.clone());
    eprintln!(
        "keys: Enter or s = run the policy, d = damping, q = damping and quit; Ctrl-C = damping and quit"
    );
    let report = ahc_deploy::run_robot(&a.bundle, &a.iface, [a.vx, a.vy, a.wz], &control)
        .map_err(|e| anyhow!("{e}"))?;
    println!("{report:?}");
    Ok(())
}

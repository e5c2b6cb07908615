//! `ahc deploy --bundle DIR --robot g1 --iface NAME`: the exported policy on a Unitree G1 over
//! its low-level DDS interface (`rt/lowstate`, `rt/lowcmd`): zero torque -> 2 s to the default
//! pose -> hold -> run the policy (Enter or `s`) -> damping (`d`, `q` quits, or on any fault:
//! stale state, NaN or out-of-range action; Ctrl-C or SIGTERM: damping, then exit). See
//! `ahc_g1` for the safety rules.

use anyhow::{Result, anyhow};

#[derive(Clone, Copy, clap::ValueEnum)]
enum Robot {
    /// Unitree G1 (29 motors; the policy drives 20).
    G1,
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    run: ahc_deploy::RobotArgs,
    #[arg(long, value_enum, default_value = "g1")]
    robot: Robot,
}

pub fn run(a: Args) -> Result<()> {
    let Robot::G1 = a.robot;
    let report = a.run.run().map_err(|e| anyhow!("{e}"))?;
    println!("{report:?}");
    Ok(())
}

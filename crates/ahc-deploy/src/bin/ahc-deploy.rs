//! `ahc-deploy`: the exported policy on a Unitree G1, for the robot's own computer. The same
//! run as `ahc deploy --robot g1` (ahc_g1's state machine: zero torque -> 2 s to the default
//! pose -> hold -> the policy at 50 Hz -> damping), in a binary that links neither MuJoCo,
//! burn nor MPI when built without the `sim` feature:
//!
//! ```text
//! cargo build --release -p ahc-deploy --no-default-features --bin ahc-deploy
//! target/release/ahc-deploy --bundle DIR --iface eth0 [--vx 0.5 --vy 0 --wz 0]
//! ```

use std::process::ExitCode;

use clap::Parser;

/// The exported policy (a bundle folder written by `ahc export`) on a Unitree G1 over its
/// low-level DDS interface. Keys: Enter or s = run the policy, d = damping, q = damping and
/// quit; Ctrl-C or SIGTERM = damping and quit.
#[derive(Parser)]
#[command(name = "ahc-deploy", version)]
struct Args {
    #[command(flatten)]
    robot: ahc_deploy::RobotArgs,
}

fn main() -> ExitCode {
    match Args::parse().robot.run() {
        Ok(report) => {
            println!("{report:?}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ahc-deploy: {e}");
            ExitCode::FAILURE
        }
    }
}

//! `ahc sim2sim --bundle DIR`: the exported policy in MuJoCo at dt 0.002 with 500 Hz PD (not the
//! training timing), with gain, friction and latency offsets, evaluated with the Table 1
//! protocol next to the training simulator: the sim-to-sim gap.

use std::path::PathBuf;

use ahc_deploy::Sim2SimConfig;
use ahc_eval::EvalConfig;
use anyhow::{Result, anyhow};

#[derive(clap::Args)]
pub struct Args {
    /// A bundle folder written by `ahc export`.
    #[arg(long)]
    bundle: PathBuf,
    /// Total envs (split over the four patches).
    #[arg(long, default_value_t = 200)]
    envs: usize,
    /// Kp multiplier in the second simulator.
    #[arg(long, default_value_t = 1.0)]
    kp_scale: f64,
    /// Kd multiplier.
    #[arg(long, default_value_t = 1.0)]
    kd_scale: f64,
    /// Foot friction.
    #[arg(long, default_value_t = 0.6)]
    friction: f64,
    /// Extra action latency [ms].
    #[arg(long, default_value_t = 0.0)]
    latency_ms: f64,
    /// Where to write sim2sim.md (default BUNDLE/sim2sim.md).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let s = Sim2SimConfig {
        gain_scale: [a.kp_scale, a.kd_scale],
        friction: a.friction,
        latency_ms: a.latency_ms,
        ..Sim2SimConfig::default()
    };
    let eval = EvalConfig {
        envs_per_patch: (a.envs / 4).max(1),
        ..EvalConfig::default()
    };
    let r = ahc_deploy::run_sim2sim(&a.bundle, &s, &eval).map_err(|e| anyhow!("{e}"))?;
    let md = r.to_markdown();
    let out = a.out.unwrap_or_else(|| a.bundle.join("sim2sim.md"));
    ahc_atomic::write(&out, md.as_bytes())?;
    println!("{md}\nwritten: {}", out.display());
    Ok(())
}

//! `ahc export --policy RUN --out DIR`: the deployable bundle of a student run (distilled or
//! fine-tuned): `policy.onnx` (normalizer + MoE -> mean action), `policy.json` (the same
//! network as plain data, run by the robot runtime) and `deploy.json` (joint names and order,
//! motor indices, default pose, action scale, PD gains, observation scales, policy rate).

use std::path::PathBuf;

use anyhow::{Result, anyhow};

#[derive(clap::Args)]
pub struct Args {
    /// A distillation or fine-tuning run.
    #[arg(long)]
    policy: PathBuf,
    /// The bundle folder (default POLICY/bundle).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the ONNX file to this path (besides the bundle's policy.onnx).
    #[arg(long)]
    onnx: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let (spec, env) = ahc_train::export::load_student_spec(&a.policy)?;
    let out = a.out.unwrap_or_else(|| a.policy.join("bundle"));
    if let Some(p) = &a.onnx {
        ahc_onnx::write_onnx(&spec, p).map_err(|e| anyhow!("{e}"))?;
        println!("{}", p.display());
    }
    let b = ahc_deploy::export_bundle(spec, &env, &out).map_err(|e| anyhow!("{e}"))?;
    println!(
        "bundle {}: {} inputs -> {} actions at {} Hz ({}, {}, {})",
        b.dir.display(),
        b.sidecar.input_dim,
        b.sidecar.action_dim,
        b.sidecar.policy_hz,
        ahc_deploy::POLICY_ONNX,
        ahc_deploy::POLICY_JSON,
        ahc_deploy::DEPLOY_JSON
    );
    Ok(())
}

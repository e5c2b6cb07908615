//! `ahc distill`: DAgger from the two teachers into the MoE student (see `ahc_train::distill`).

use std::path::PathBuf;

use ahc_train::distill::distill;
use ahc_train::distill_config::DistillConfig;
use ahc_train::overrides::apply_overrides;
use anyhow::Result;

use super::train::PresetArg;

#[derive(clap::Args)]
pub struct Args {
    /// Run directory of the walking teacher (`ahc train --task walk`).
    #[arg(long, required_unless_present = "resume")]
    walk: Option<PathBuf>,
    /// Run directory of the recovery teacher (`ahc train --task recover`).
    #[arg(long, required_unless_present = "resume")]
    recover: Option<PathBuf>,
    /// Starting values.
    #[arg(long, value_enum, default_value = "cpu")]
    preset: PresetArg,
    /// Overrides, dotted keys with TOML values: --set envs_per_behavior=32 --set kl_coef=1.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Shortcut for --set iterations=N; with --resume, the run's new total of iterations.
    #[arg(long)]
    iterations: Option<u64>,
    /// Run directory (default runs/distill-<unix time>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its newest checkpoint (with its own config).
    #[arg(long, conflicts_with_all = ["out", "walk", "recover"])]
    resume: Option<PathBuf>,
    /// Stop (with a checkpoint) after the iteration that ends past this many minutes.
    #[arg(long)]
    minutes: Option<f64>,
    /// Print every key --set takes (type, value in the preset for these teachers after the
    /// --set overrides, and the first line of its doc) instead of distilling.
    #[arg(long, conflicts_with_all = ["resume", "out"])]
    list_keys: bool,
}

pub fn run(a: Args) -> Result<()> {
    let command: Vec<String> = std::env::args().collect();
    let limit = a.minutes.map(|m| m * 60.0);
    let (cfg, out, resume) = match &a.resume {
        Some(dir) => (
            super::resume_config(dir, &a.sets, a.iterations, |c: &mut DistillConfig| {
                &mut c.iterations
            })?,
            dir.clone(),
            true,
        ),
        None => {
            let (walk, recover) = (a.walk.as_ref(), a.recover.as_ref());
            let base = DistillConfig::preset(
                a.preset.into(),
                walk.expect("clap requires --walk"),
                recover.expect("clap requires --recover"),
            )?;
            let mut sets = a.sets.clone();
            if let Some(n) = a.iterations {
                sets.push(format!("iterations={n}"));
            }
            let cfg = apply_overrides(&base, &sets)?;
            if a.list_keys {
                return super::print_keys(&cfg);
            }
            let out = a.out.clone().unwrap_or_else(|| {
                let t = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs());
                PathBuf::from(format!("runs/distill-{t}"))
            });
            (cfg, out, false)
        }
    };
    let s = distill(cfg, &out, resume, command, limit)?;
    println!(
        "run {}: {} iterations; distillation loss {:.4} -> {:.4}",
        s.run_dir.display(),
        s.iterations_done,
        s.first_loss,
        s.last_loss
    );
    Ok(())
}

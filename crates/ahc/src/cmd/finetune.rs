//! `ahc finetune`: multi-task fine-tuning of the distilled student with behavior critics and
//! PCGrad (see `ahc_train::finetune`). Threads by default; under `mpirun` each rank is a worker.

use std::path::PathBuf;

use ahc_train::finetune::finetune;
use ahc_train::finetune_config::{Ablation, FinetuneConfig};
use ahc_train::overrides::apply_overrides;
use anyhow::{Result, anyhow};

use super::train::PresetArg;

#[derive(clap::Args)]
pub struct Args {
    /// The distillation run (`ahc distill`) whose student starts the shared actor.
    #[arg(long, required_unless_present = "resume")]
    from: Option<PathBuf>,
    /// Starting values.
    #[arg(long, value_enum, default_value = "cpu")]
    preset: PresetArg,
    /// The paper's Table 2 configurations: sc-nopc, sc-pc, bc-nopc, bc-pc (default: bc-pc, AHC).
    #[arg(long)]
    ablation: Option<String>,
    /// Overrides, dotted keys with TOML values: --set envs_per_task=32 --set surgery=symmetric.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Shortcut for --set iterations=N; with --resume, the run's new total of iterations.
    #[arg(long)]
    iterations: Option<u64>,
    /// Run directory (default runs/finetune-<unix time>; under mpirun give it explicitly).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its newest checkpoint (with its own config).
    #[arg(long, conflicts_with_all = ["out", "from"])]
    resume: Option<PathBuf>,
    /// Stop (with a checkpoint) after the iteration that ends past this many minutes.
    #[arg(long)]
    minutes: Option<f64>,
    /// Print every key --set takes (type, value in the preset for this student, after
    /// --ablation and the --set overrides, and the first line of its doc) instead of training.
    #[arg(long, conflicts_with_all = ["resume", "out"])]
    list_keys: bool,
}

pub fn run(a: Args) -> Result<()> {
    let command: Vec<String> = std::env::args().collect();
    let (cfg, out, resume) = match &a.resume {
        Some(dir) => (
            super::resume_config(dir, &a.sets, a.iterations, |c: &mut FinetuneConfig| {
                &mut c.iterations
            })?,
            dir.clone(),
            true,
        ),
        None => {
            let from = a.from.as_ref().expect("clap requires --from");
            let mut base = FinetuneConfig::preset(a.preset.into(), from)?;
            if let Some(ab) = &a.ablation {
                let (critics, surgery) = Ablation::parse(ab)?.settings();
                base.critics = critics;
                base.surgery = surgery;
            }
            let mut sets = a.sets.clone();
            if let Some(n) = a.iterations {
                sets.push(format!("iterations={n}"));
            }
            let cfg = apply_overrides(&base, &sets)?;
            if a.list_keys {
                return super::print_keys(&cfg);
            }
            let out = match &a.out {
                Some(o) => o.clone(),
                None if ahc_exchange::launched_under_mpi() => {
                    return Err(anyhow!("under mpirun, name the run directory with --out"));
                }
                None => {
                    let t = std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_secs());
                    PathBuf::from(format!("runs/finetune-{t}"))
                }
            };
            (cfg, out, false)
        }
    };
    let limit = a.minutes.map(|m| m * 60.0);
    if let Some(s) = finetune(cfg, &out, resume, command, limit)? {
        println!(
            "run {}: {} iterations; gradient cosine before/after surgery (last iteration) {:+.3} / {:+.3}",
            s.run_dir.display(),
            s.iterations_done,
            s.cos_before,
            s.cos_after
        );
    }
    Ok(())
}

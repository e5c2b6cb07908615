//! `ahc eval --policy RUN`: the paper's Table 1 protocol (see `ahc_eval`) for any trained run:
//! a walking teacher is evaluated on locomotion, a recovery teacher on recovery, a student
//! (distilled or fine-tuned) on both. Writes `eval.json` and `eval.md` into `--out` (default
//! RUN/eval) and prints the table; `--compare RUN...` adds rows side by side with the paper's.

use std::path::PathBuf;

use ahc_eval::{EvalConfig, EvalReport, compare_markdown, run_locomotion, run_recovery, run_table};
use anyhow::{Result, anyhow};

use crate::policy::{Loaded, load};

#[derive(clap::Args)]
pub struct Args {
    /// A run directory (teacher, distillation or fine-tuning).
    #[arg(long)]
    policy: PathBuf,
    /// Total envs (split over the four patches; the paper: 1000).
    #[arg(long, default_value_t = 1000)]
    envs: usize,
    /// More runs to evaluate and put side by side.
    #[arg(long, num_args = 1..)]
    compare: Vec<PathBuf>,
    /// Where to write eval.json and eval.md (default POLICY/eval).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulation threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Seed of the trials' randomization and commands.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Domain randomization of the trials: the paper's full table (the training ranges), or
    /// off (the nominal robot).
    #[arg(long, value_enum, default_value = "table")]
    randomization: RandomizationArg,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum RandomizationArg {
    /// The paper's table at its full ranges.
    Table,
    /// None: the nominal robot.
    Off,
}

impl RandomizationArg {
    pub fn config(self) -> ahc_env::randomization::RandomizationConfig {
        match self {
            Self::Table => ahc_env::randomization::RandomizationConfig::default(),
            Self::Off => ahc_env::randomization::RandomizationConfig::off(),
        }
    }
}

/// Evaluates one run.
pub fn evaluate(run: &std::path::Path, cfg: &EvalConfig) -> Result<EvalReport> {
    eprintln!("evaluating {}", run.display());
    let loaded = load(run)?;
    // In the policy's own action convention (a teacher whose actions do not convert to the
    // evaluation's runs in its own sim).
    let cfg = EvalConfig {
        sim: loaded.sim_for(&cfg.sim),
        ..cfg.clone()
    };
    let r = match loaded {
        Loaded::Teacher(mut t, task) => match task {
            ahc_env::TaskKind::Walk => run_locomotion(&cfg, &mut t),
            ahc_env::TaskKind::Recover => run_recovery(&cfg, &mut t),
        },
        Loaded::Student(mut s, _) => run_table(&cfg, &mut s),
    };
    r.map_err(|e| anyhow!("{}: {e}", run.display()))
}

pub fn run(a: Args) -> Result<()> {
    let cfg = EvalConfig {
        envs_per_patch: (a.envs / 4).max(1),
        seed: a.seed,
        threads: a.threads,
        randomization: a.randomization.config(),
        ..EvalConfig::default()
    };
    cfg.validate().map_err(|e| anyhow!("{e}"))?;
    let mut reports = vec![evaluate(&a.policy, &cfg)?];
    for r in &a.compare {
        reports.push(evaluate(r, &cfg)?);
    }
    let out = a.out.unwrap_or_else(|| a.policy.join("eval"));
    std::fs::create_dir_all(&out).map_err(|e| anyhow!("{}: {e}", out.display()))?;
    let mut md = compare_markdown(&reports);
    for r in &reports {
        md.push_str(&format!("\n### {}\n", r.policy));
        md.push_str(&r.details_markdown());
    }
    let json = serde_json::to_string_pretty(
        &reports
            .iter()
            .map(|r| {
                r.to_json()
                    .map(|s| serde_json::from_str::<serde_json::Value>(&s))
            })
            .collect::<Result<Result<Vec<_>, _>, _>>()
            .map_err(|e| anyhow!("{e}"))??,
    )?;
    ahc_atomic::write(&out.join("eval.json"), json.as_bytes())?;
    ahc_atomic::write(&out.join("eval.md"), md.as_bytes())?;
    println!("{md}");
    println!(
        "written: {}, {}",
        out.join("eval.json").display(),
        out.join("eval.md").display()
    );
    Ok(())
}

//! `ahc bench distill`: distillation throughput against the same envs alone, in one run.
//!
//! Runs DAgger (cpu preset) for `--iterations` from two teachers (default: throwaway teachers
//! of one iteration each; their quality does not matter for throughput), then steps the two
//! behavior pools' envs alone with random actions. Prints env steps/s with learning, the
//! physics-only rate, their ratio, and the split of an iteration: simulation (`env.step` of
//! both pools), inference (the student and the teachers labelling), update (the student's
//! epochs). Means over the iterations after the first (warm-up).

use std::path::PathBuf;

use ahc_train::distill::distill;
use ahc_train::distill_config::DistillConfig;
use ahc_train::overrides::apply_overrides;
use ahc_train::teacher_run::Preset;
use anyhow::Result;

use super::bench_finetune::{mean_after_first, start_bench};
use super::pipeline::{Plan, run_stages};

#[derive(clap::Args)]
pub struct DistillBenchArgs {
    /// The walking teacher's run (default: a throwaway one made first).
    #[arg(long, requires = "recover")]
    walk: Option<PathBuf>,
    /// The recovery teacher's run.
    #[arg(long, requires = "walk")]
    recover: Option<PathBuf>,
    /// Iterations (the first is not counted).
    #[arg(long, default_value_t = 4)]
    iterations: u64,
    /// Envs per behavior pool (default: the cpu preset's).
    #[arg(long)]
    envs_per_behavior: Option<usize>,
    /// Output folder (replaced).
    #[arg(long, default_value = "runs/bench-distill")]
    out: PathBuf,
}

pub fn bench_distill(a: DistillBenchArgs) -> Result<()> {
    start_bench(&a.out, a.iterations)?;
    let (walk, recover) = match (&a.walk, &a.recover) {
        (Some(w), Some(r)) => (w.clone(), r.clone()),
        _ => {
            eprintln!("making throwaway teachers (one iteration each) ...");
            let one = || vec!["iterations=1".to_string(), "num_envs=16".to_string()];
            let plan = Plan {
                root: a.out.join("setup"),
                preset: Preset::Cpu,
                sets: [one(), one(), Vec::new(), Vec::new()],
                budgets: [None; 4],
                command: std::env::args().collect(),
            };
            let (tree, _) = run_stages(&plan, 2)?;
            (tree.walk, tree.recover)
        }
    };
    let mut sets = vec![
        format!("iterations={}", a.iterations),
        "checkpoint_every=1000000".to_string(),
    ];
    if let Some(n) = a.envs_per_behavior {
        sets.push(format!("envs_per_behavior={n}"));
    }
    let base = DistillConfig::preset(Preset::Cpu, &walk, &recover)?;
    let cfg = apply_overrides(&base, &sets)?;
    let run = a.out.join("distill");
    distill(cfg.clone(), &run, false, std::env::args().collect(), None)?;
    let cols = ahc_run::metrics::read_csv(&run.join("metrics.csv"))?;
    let sps = mean_after_first(&cols, "perf/steps_per_second")?;
    let sim = mean_after_first(&cols, "perf/simulation_seconds")?;
    let inf = mean_after_first(&cols, "perf/inference_seconds")?;
    let upd = mean_after_first(&cols, "perf/update_seconds")?;

    eprintln!("measuring the same envs alone (physics-only rate) ...");
    let n = cfg.envs_per_behavior;
    let rate = |env: &ahc_env::EnvConfig| {
        super::bench::physics_only_rate(env, n, cfg.threads, 5.0, 2 * cfg.steps_per_env)
    };
    let (w, r) = (rate(&cfg.walk_env)?, rate(&cfg.recover_env)?);
    // The pools step in turn: both pools' env steps over the time of one step of each.
    let floor = 2.0 * n as f64 / (n as f64 / w + n as f64 / r);
    println!(
        "ahc bench distill: {n} envs per pool x {} steps, {} iterations (first not counted), {} cores",
        cfg.steps_per_env,
        a.iterations,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "  with learning {sps:.0} env steps/s; the same envs alone: walk {w:.0}, recover {r:.0}, \
         both {floor:.0}: ratio {:.2} (target >= 0.6)",
        sps / floor
    );
    println!(
        "  per iteration: simulation {sim:.2} s, inference {inf:.2} s, update {upd:.2} s (update \
         share {:.2}, target <= 0.35)",
        upd / (sim + inf + upd)
    );
    println!("runs: {}", a.out.display());
    Ok(())
}

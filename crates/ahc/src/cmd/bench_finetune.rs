//! `ahc bench finetune`: fine-tuning throughput with the two task workers (walk, recover) as
//! threads of this process and as 2 MPI ranks (`mpirun -np 2 ahc finetune ...`), in one run,
//! from the same distilled student and config.
//!
//! Prints env steps/s over both tasks and the time split of an iteration per worker:
//! simulation (`env.step`: physics, observations, rewards, AMP style reward), inference (the
//! policy and critics acting, the rollout storage), update (PPO epochs including the gradient
//! exchange) and, of it, the exchange (gather to the main worker, PCGrad, broadcast), split into
//! waiting for the other worker to arrive with its gradients, the PCGrad + optimizer step on the
//! main worker, and moving the gradients and parameters (the rest). Means over
//! the iterations after the first (warm-up). Without `--from` it first makes a throwaway
//! student (teachers and distillation of one iteration each); its quality does not matter for
//! throughput.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use ahc_train::finetune::finetune;
use ahc_train::finetune_config::FinetuneConfig;
use ahc_train::overrides::apply_overrides;
use ahc_train::teacher_run::Preset;
use anyhow::{Result, anyhow};

use super::pipeline::{Plan, run_stages};

#[derive(clap::Args)]
pub struct FinetuneBenchArgs {
    /// A distillation run to start from (default: a throwaway one made first).
    #[arg(long)]
    from: Option<PathBuf>,
    /// Iterations per mode (the first is not counted).
    #[arg(long, default_value_t = 4)]
    iterations: u64,
    /// Envs per task worker.
    #[arg(long, default_value_t = 32)]
    envs_per_task: usize,
    /// Output folder (replaced).
    #[arg(long, default_value = "runs/bench-finetune")]
    out: PathBuf,
}

/// Per-iteration means of one mode.
struct Split {
    steps_per_second: f64,
    iteration: f64,
    /// The exchange and its parts (main worker's view) [s]: (total, waiting, step, moving).
    exchange: (f64, f64, f64, f64),
    /// (task, simulation, inference, update) [s].
    tasks: Vec<(&'static str, f64, f64, f64)>,
}

pub(crate) fn mean_after_first(cols: &BTreeMap<String, Vec<f64>>, key: &str) -> Result<f64> {
    let v = cols
        .get(key)
        .ok_or_else(|| anyhow!("metrics.csv has no column {key}"))?;
    let skip = usize::from(v.len() > 1);
    let xs: Vec<f64> = v[skip..]
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if xs.is_empty() {
        return Err(anyhow!("{key}: no finite values"));
    }
    Ok(xs.iter().sum::<f64>() / xs.len() as f64)
}

fn split(run: &Path, steps_per_iteration: f64) -> Result<Split> {
    let cols = ahc_run::metrics::read_csv(&run.join("metrics.csv"))?;
    let iteration = mean_after_first(&cols, "perf/iteration_seconds")?;
    let mut tasks = Vec::new();
    for t in ["walk", "recover"] {
        tasks.push((
            t,
            mean_after_first(&cols, &format!("{t}/perf/simulation_seconds"))?,
            mean_after_first(&cols, &format!("{t}/perf/inference_seconds"))?,
            mean_after_first(&cols, &format!("{t}/perf/update_seconds"))?,
        ));
    }
    Ok(Split {
        steps_per_second: steps_per_iteration / iteration,
        iteration,
        exchange: (
            mean_after_first(&cols, "perf/exchange_seconds")?,
            mean_after_first(&cols, "perf/exchange_wait_seconds")?,
            mean_after_first(&cols, "perf/exchange_step_seconds")?,
            mean_after_first(&cols, "perf/exchange_move_seconds")?,
        ),
        tasks,
    })
}

fn mpirun_available() -> bool {
    Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Checks a bench's iteration count (the first is warm-up, so at least 2) and empties `out`.
pub(crate) fn start_bench(out: &Path, iterations: u64) -> Result<()> {
    if iterations < 2 {
        return Err(anyhow!(
            "--iterations {iterations}: needs at least 2 (the first is warm-up)"
        ));
    }
    if out.exists() {
        std::fs::remove_dir_all(out).map_err(|e| anyhow!("{}: {e}", out.display()))?;
    }
    Ok(())
}

pub fn bench_finetune(a: FinetuneBenchArgs) -> Result<()> {
    start_bench(&a.out, a.iterations)?;
    let from = match &a.from {
        Some(f) => f.clone(),
        None => {
            eprintln!("making a throwaway student (one iteration per stage) ...");
            let one = |extra: &str| vec!["iterations=1".to_string(), extra.to_string()];
            let plan = Plan {
                root: a.out.join("setup"),
                preset: Preset::Cpu,
                sets: [
                    one("num_envs=16"),
                    one("num_envs=16"),
                    one("envs_per_behavior=8"),
                    Vec::new(),
                ],
                budgets: [None; 4],
                command: std::env::args().collect(),
            };
            // Teachers and distillation only: the fine-tuning stage is the benchmark's.
            let (tree, _) = run_stages(&plan, 3)?;
            tree.student
        }
    };
    let sets = vec![
        format!("iterations={}", a.iterations),
        format!("envs_per_task={}", a.envs_per_task),
        "checkpoint_every=1000000".to_string(),
    ];
    let cfg = apply_overrides(&FinetuneConfig::preset(Preset::Cpu, &from)?, &sets)?;
    let steps = (2 * cfg.envs_per_task * cfg.ppo.steps_per_env) as f64;

    eprintln!("\n== threads: 2 task workers in this process ==");
    let threads = a.out.join("threads");
    finetune(
        cfg.clone(),
        &threads,
        false,
        std::env::args().collect(),
        None,
    )?;
    let mut rows = vec![("threads", split(&threads, steps)?)];

    let mpi = a.out.join("mpi");
    if mpirun_available() {
        eprintln!("\n== MPI: 2 ranks (mpirun -np 2 ahc finetune) ==");
        let exe = std::env::current_exe()?;
        let mut c = Command::new("mpirun");
        c.args(["--allow-run-as-root", "--oversubscribe", "-np", "2"])
            .arg(exe)
            .arg("finetune")
            .arg("--from")
            .arg(&from)
            .arg("--out")
            .arg(&mpi);
        for s in &sets {
            c.arg("--set").arg(s);
        }
        let status = c.status().map_err(|e| anyhow!("mpirun: {e}"))?;
        if !status.success() {
            return Err(anyhow!("mpirun -np 2 ahc finetune failed: {status}"));
        }
        rows.push(("2 MPI ranks", split(&mpi, steps)?));
    } else {
        eprintln!("mpirun not found: MPI row skipped (scripts/setup-mpi.sh installs OpenMPI)");
    }

    // The floor: both tasks' envs alone, stepped in turn as the two workers would share the
    // cores (same env configs, env counts and threads).
    eprintln!("\nmeasuring the same envs alone (physics-only rate) ...");
    let n = cfg.envs_per_task;
    let rate = |env: &ahc_env::EnvConfig| {
        super::bench::physics_only_rate(env, n, cfg.threads, 5.0, 2 * cfg.ppo.steps_per_env)
    };
    let (walk, recover) = (rate(&cfg.walk_env)?, rate(&cfg.recover_env)?);
    // Time for one step of each task's envs, then both tasks' env steps per second.
    let floor = 2.0 * n as f64 / (n as f64 / walk + n as f64 / recover);
    println!(
        "\nahc bench finetune: {} envs per task x {} steps, {} iterations (first not counted), {} cores",
        cfg.envs_per_task,
        cfg.ppo.steps_per_env,
        a.iterations,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "| workers | env steps/s | iteration [s] | task | simulation [s] | inference [s] | update [s] | of it exchange [s] | waiting [s] | PCGrad + step [s] | moving [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, s) in &rows {
        for (k, (task, sim, inf, upd)) in s.tasks.iter().enumerate() {
            if k == 0 {
                let (ex, wait, step, moving) = s.exchange;
                println!(
                    "| {name} | {:.0} | {:.2} | {task} | {sim:.2} | {inf:.2} | {upd:.2} | {ex:.3} | \
                     {wait:.3} | {step:.3} | {moving:.3} |",
                    s.steps_per_second, s.iteration
                );
            } else {
                println!("| | | | {task} | {sim:.2} | {inf:.2} | {upd:.2} | | | | |");
            }
        }
    }
    println!(
        "physics-only (the same envs alone): walk {walk:.0}, recover {recover:.0}, both \
         {floor:.0} env steps/s"
    );
    for (name, s) in &rows {
        let update: f64 = s.tasks.iter().map(|t| t.3).sum::<f64>() / s.tasks.len() as f64;
        println!(
            "{name}: ratio to physics-only {:.2} (target >= 0.6); update share of an \
             iteration {:.2} (target <= 0.35)",
            s.steps_per_second / floor,
            update / s.iteration
        );
    }
    if let [(_, t), (_, m)] = rows.as_slice() {
        println!(
            "MPI / threads: {:.2}x env steps/s, {:.2}x exchange time",
            m.steps_per_second / t.steps_per_second,
            m.exchange.0 / t.exchange.0.max(1e-9)
        );
    }
    println!("runs: {}", a.out.display());
    Ok(())
}

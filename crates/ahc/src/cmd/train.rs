//! `ahc train`: a stage-1 teacher with PPO (see `ahc_train::teacher_run`).

use std::path::PathBuf;

use ahc_train::overrides::apply_overrides;
use ahc_train::teacher_run::{Preset, TrainConfig, train};
use anyhow::{Result, anyhow};

use super::env::Task;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum PresetArg {
    /// What 2 cores can run: small networks, 512 envs x 24 steps, the randomization ranges through a curriculum, AMP off; walk 2000 iterations (fixed rate 1e-3, survival bonus), recover 2900 (the shipped recovery teacher's recipe: posture-scheduled action scale, standing/clip/replay starts, rate 3e-4 then 1e-4, mirrored samples).
    Cpu,
    /// The paper: 4096 envs, its networks, 10k iterations (GPU-sized).
    Paper,
}

#[derive(clap::Args)]
pub struct Args {
    /// Which teacher.
    #[arg(long, value_enum)]
    task: Task,
    /// Starting values.
    #[arg(long, value_enum, default_value = "cpu")]
    preset: PresetArg,
    /// A full config (TOML, fields of `TrainConfig`, e.g. a run's config.toml) instead of a preset.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Overrides, dotted keys with TOML values: --set ppo.learning_rate=3e-4 --set num_envs=128.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Shortcut for --set iterations=N; with --resume, the run's new total of iterations.
    #[arg(long)]
    iterations: Option<u64>,
    /// AMP on, with the reference motions of this directory of LAFAN1-style CSVs (36 columns,
    /// 30 fps) instead of the built-in clips: sets amp.enabled = true and amp.motions (stored
    /// as an absolute path). amp.clip_prefix still selects clips by file stem ("" takes all).
    #[arg(long, value_name = "DIR")]
    motions: Option<PathBuf>,
    /// Start from the weights of another teacher run of the same task and network sizes (its
    /// newest checkpoint's actor, critics and normalizers; fresh Adam, curricula and
    /// iteration count), its actions converted to this run's upright action scale: sets
    /// init_from (stored as an absolute path).
    #[arg(long, value_name = "RUN")]
    init_from: Option<PathBuf>,
    /// Run directory (default runs/<task>-<unix time>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its newest checkpoint (with its own config).
    #[arg(long, conflicts_with_all = ["config", "out", "motions", "init_from"])]
    resume: Option<PathBuf>,
    /// Print every key --set takes (type, value in this task's preset, or --config, after the
    /// --set overrides, and the first line of its doc) instead of training.
    #[arg(long, conflicts_with_all = ["resume", "out", "motions", "init_from"])]
    list_keys: bool,
}

pub fn run(a: Args) -> Result<()> {
    let task = a.task.into();
    let command: Vec<String> = std::env::args().collect();
    if let Some(dir) = &a.resume {
        let cfg: TrainConfig =
            super::resume_config(dir, &a.sets, a.iterations, |c: &mut TrainConfig| {
                &mut c.iterations
            })?;
        let s = train(cfg, dir, true, command)?;
        println!(
            "run {} at iteration {}",
            s.run_dir.display(),
            s.iterations_done
        );
        return Ok(());
    }
    let base = match &a.config {
        Some(p) => crate::io::read_toml::<TrainConfig>(p)?,
        None => TrainConfig::preset(task, a.preset.into()),
    };
    let mut sets = a.sets.clone();
    if let Some(n) = a.iterations {
        sets.push(format!("iterations={n}"));
    }
    let mut cfg = apply_overrides(&base, &sets)?;
    cfg.env.task = task;
    if a.list_keys {
        return super::print_keys(&cfg);
    }
    if let Some(dir) = &a.motions {
        let abs =
            std::fs::canonicalize(dir).map_err(|e| anyhow!("--motions {}: {e}", dir.display()))?;
        cfg.amp.enabled = true;
        cfg.amp.motions = Some(abs);
    }
    if let Some(dir) = &a.init_from {
        let abs = std::fs::canonicalize(dir)
            .map_err(|e| anyhow!("--init-from {}: {e}", dir.display()))?;
        cfg.init_from = Some(abs);
    }
    let out = a.out.unwrap_or_else(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from(format!("runs/{:?}-{t}", cfg.env.task).to_lowercase())
    });
    let s = train(cfg, &out, false, command)?;
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "run {}: {} iterations; mean reward per step {} -> {}",
        s.run_dir.display(),
        s.iterations_done,
        fmt(&s.first_reward),
        fmt(&s.last_reward)
    );
    Ok(())
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Cpu => Preset::Cpu,
            PresetArg::Paper => Preset::Paper,
        }
    }
}

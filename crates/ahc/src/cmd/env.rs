//! `ahc env`: a task's observation layout, its active reward terms (scale, group) and its
//! randomization, then a short random-action rollout with per-term means.

use std::path::PathBuf;

use ahc_env::obs::{PRIVILEGED_LAYOUT, PROPRIO_LAYOUT};
use ahc_env::{EnvConfig, TaskKind, VecEnv};
use ahc_sim::rng::stream;
use anyhow::Result;
use rand::Rng;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Task {
    Walk,
    Recover,
}

impl From<Task> for TaskKind {
    fn from(t: Task) -> Self {
        match t {
            Task::Walk => TaskKind::Walk,
            Task::Recover => TaskKind::Recover,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Which behavior.
    #[arg(long, value_enum)]
    task: Task,
    /// Env config (TOML, fields of `EnvConfig`; `task` is set by --task).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Environments in the rollout.
    #[arg(long, default_value_t = 16)]
    envs: usize,
    /// Policy steps of the rollout (0: only print the tables).
    #[arg(long, default_value_t = 250)]
    steps: usize,
    /// Amplitude of the uniform random actions.
    #[arg(long, default_value_t = 0.5)]
    noise: f32,
    /// Threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub fn load_config(task: TaskKind, path: Option<&PathBuf>) -> Result<EnvConfig> {
    let mut cfg = match path {
        Some(p) => crate::io::read_toml::<EnvConfig>(p)?,
        None => EnvConfig::for_task(task),
    };
    cfg.task = task;
    Ok(cfg)
}

pub fn run(a: Args) -> Result<()> {
    let cfg = load_config(a.task.into(), a.config.as_ref())?;
    let mut env = VecEnv::new(cfg, a.envs, a.threads, a.seed)?;
    let c = env.config();
    println!(
        "task {:?}, scene {:?}, {} envs, policy {:.0} Hz, episode {} s",
        c.task,
        c.scene,
        a.envs,
        1.0 / c.sim.policy_dt(),
        c.episode_length()
    );
    println!(
        "\nobservation (proprioception, {} values; history {} x {}):",
        env.obs_dim(),
        env.history_len(),
        env.obs_dim()
    );
    let mut at = 0;
    for (name, n) in PROPRIO_LAYOUT {
        println!("  {at:>3}..{:<3} {name}", at + n);
        at += n;
    }
    println!("privileged ({} values):", env.privileged_dim());
    at = 0;
    for (name, n) in PRIVILEGED_LAYOUT {
        println!("  {at:>3}..{:<3} {name}", at + n);
        at += n;
    }
    let terms = env.terms();
    println!(
        "\nreward terms ({}; groups: {}):",
        terms.len(),
        env.group_names().join(", ")
    );
    println!("  {:<30} {:>10}  group", "term", "scale");
    for (name, scale, group) in &terms {
        println!("  {name:<30} {scale:>10.3e}  {group}");
    }
    println!("\nrandomization (resampled every episode):");
    for (name, u) in env.config().randomization.terms() {
        println!(
            "  {name:<20} {:<4} [{}, {}]",
            if u.enabled { "on" } else { "off" },
            u.range[0],
            u.range[1]
        );
    }
    if a.steps == 0 {
        return Ok(());
    }
    let n = env.num_envs();
    let mut rngs: Vec<_> = (0..n).map(|i| stream(a.seed, i, "env-actions")).collect();
    let mut actions = vec![0.0f32; n * 20];
    let mut sums = vec![0.0f64; terms.len()];
    let mut group_sums = vec![0.0f64; env.num_groups()];
    let (mut term_count, mut resets) = (0usize, 0usize);
    let start = std::time::Instant::now();
    for _ in 0..a.steps {
        for (i, r) in rngs.iter_mut().enumerate() {
            for v in &mut actions[i * 20..(i + 1) * 20] {
                *v = r.random_range(-a.noise..=a.noise);
            }
        }
        env.step(&actions)?;
        for s in env.slots() {
            for (k, v) in s.term_values.iter().enumerate() {
                sums[k] += v;
            }
        }
        for (g, v) in env.rewards.iter().enumerate() {
            group_sums[g % env.num_groups()] += f64::from(*v);
        }
        term_count += n;
        resets += env
            .terminated
            .iter()
            .zip(&env.truncated)
            .filter(|(t, u)| **t || **u)
            .count();
    }
    let wall = start.elapsed().as_secs_f64();
    let ep = env.drain_episodes();
    println!(
        "\nrollout: {} steps x {n} envs of random actions (+-{}) in {wall:.2} s ({:.0} env steps/s); {resets} resets ({} failures, {} time-outs, {} divergences)",
        a.steps,
        a.noise,
        (a.steps * n) as f64 / wall,
        ep.failures,
        ep.time_outs,
        ep.divergences
    );
    for r in ep.divergence_reasons.iter().take(5) {
        println!("  diverged: {r}");
    }
    println!("  {:<30} {:>12}", "mean per step", "value");
    for ((name, _, _), s) in terms.iter().zip(&sums) {
        println!("  {name:<30} {:>12.4e}", s / term_count as f64);
    }
    for (g, s) in env.group_names().iter().zip(&group_sums) {
        println!("  group {g:<24} {:>12.4e}", s / term_count as f64);
    }
    Ok(())
}

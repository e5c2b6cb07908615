//! `ahc bench sim`: the batched simulator against the bare MuJoCo floor, in one run.
//!
//! The floor is the cheapest correct loop: one `MjData`, PD computed in Rust, `mj_step`, no
//! read-out, no checks. The batch runs the same schedule (every env starts standing in the
//! default pose, holds it by PD, topples, lies; reset every `--episode` policy steps), with the
//! full state read-out and divergence checks. Throughput is policy steps per second of wall
//! time, best of `--repeats`; ratios are what to compare across machines.

use std::time::Instant;

use ahc_sim::mujoco_rs::prelude::*;
use ahc_sim::{BatchSim, G1Model, NUM_JOINTS, ResetState, SimConfig};
use anyhow::Result;
use serde::Serialize;

use crate::scene::{self, SceneKind};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// Bare mj_step floor vs the batched simulator on 1 thread and on all threads.
    Sim(SimArgs),
    /// The environments (observations, rewards, resets) against the bare batched simulator.
    Env(EnvArgs),
    /// Train a teacher on the cpu preset for a wall-clock budget; print where its curve starts and ends.
    Learn(LearnArgs),
    /// Fine-tuning steps/s and time split, task workers as threads and as 2 MPI ranks.
    Finetune(super::bench_finetune::FinetuneBenchArgs),
    /// Distillation steps/s against the same envs alone, and the time split.
    Distill(super::bench_distill::DistillBenchArgs),
}

#[derive(clap::Args)]
struct LearnArgs {
    /// Which teacher.
    #[arg(long, value_enum)]
    task: super::env::Task,
    /// Wall-clock budget [min].
    #[arg(long, default_value_t = 30.0)]
    minutes: f64,
    /// Run directory (default runs/bench-learn-<task>-<unix time>).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Overrides of the cpu preset (as `ahc train --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Print the measurements as JSON (after the run) instead of text.
    #[arg(long)]
    json: bool,
    /// Seconds of the physics-only measurement after the run.
    #[arg(long, default_value_t = 10.0)]
    floor_seconds: f64,
}

/// What `ahc bench learn` measured, in one process: the learning run's rate and time split
/// (medians over its iterations, the first left out as warm-up), then the same envs stepped
/// alone (same config, env count and threads; random actions) for the physics-only rate.
#[derive(Serialize)]
struct LearnReport {
    task: String,
    cores: usize,
    num_envs: usize,
    steps_per_env: usize,
    iterations: u64,
    /// Env steps per second of wall time with learning.
    learning_steps_per_second: f64,
    /// The same envs alone.
    physics_only_steps_per_second: f64,
    /// learning / physics-only (issue 12's target: >= 0.6).
    ratio: f64,
    /// Per iteration [s]: collection (simulation + inference), and the PPO update.
    simulation_seconds: f64,
    inference_seconds: f64,
    update_seconds: f64,
    /// update / (collection + update) (target: <= 0.35).
    update_share: f64,
    /// Arithmetic of one iteration's update (the networks' products, forward and backward,
    /// every epoch) [GFLOP], and the rate the measured update reached with it [GFLOP/s].
    update_gflop: f64,
    update_gflop_per_second: f64,
    /// The same products alone, timed bare on one thread per update shard [s per iteration]:
    /// the floor of the update at these network sizes.
    products_floor_seconds: f64,
    /// products_floor_seconds / update_seconds: how near the update runs to its floor.
    floor_ratio: f64,
    /// The learning metric's mean over the first and the last 10 % of iterations.
    metric: String,
    metric_start: f64,
    metric_end: f64,
}

/// Env steps per second of `num_envs` envs of `cfg` alone on `threads` threads, stepped with
/// uniform random actions in [-1, 1] for about `seconds` (at least `min_steps` steps).
pub(crate) fn physics_only_rate(
    cfg: &ahc_env::EnvConfig,
    num_envs: usize,
    threads: usize,
    seconds: f64,
    min_steps: usize,
) -> Result<f64> {
    use rand::Rng;
    let mut env = ahc_env::VecEnv::new(cfg.clone(), num_envs, threads, 1)?;
    let mut rng = ahc_sim::rng::stream(1, 0, "bench-actions");
    let mut actions = vec![0.0f32; num_envs * NUM_JOINTS];
    env.step(&actions)?; // warm-up
    let (t0, mut steps) = (Instant::now(), 0usize);
    while steps < min_steps || t0.elapsed().as_secs_f64() < seconds {
        actions
            .iter_mut()
            .for_each(|a| *a = rng.random_range(-1.0..1.0));
        env.step(&actions)?;
        env.drain_episodes();
        steps += 1;
    }
    Ok((steps * num_envs) as f64 / t0.elapsed().as_secs_f64())
}

/// One iteration's update arithmetic [GFLOP] and its products' floor [s]: the products of one
/// shard's rows timed on this thread, times the minibatch steps (shards run side by side).
fn update_floor(cfg: &ahc_train::teacher_run::TrainConfig) -> Result<(f64, f64)> {
    use ahc_train::update_floor::{flop_per_sample, products_seconds, teacher_layers};
    let env = ahc_env::VecEnv::new(cfg.env.clone(), 1, 1, 0)?;
    let (d, p) = (env.obs_dim(), env.privileged_dim());
    let layers = teacher_layers(
        &cfg.net,
        env.history_len() * d,
        d + p,
        d + p,
        NUM_JOINTS,
        env.num_groups(),
    );
    let samples = cfg.num_envs * cfg.ppo.steps_per_env;
    let steps = cfg.ppo.epochs * cfg.ppo.minibatches;
    let rows = (samples / cfg.ppo.minibatches.max(1) / cfg.update_shards.max(1)).max(1);
    let gflop = flop_per_sample(&layers) * (samples * cfg.ppo.epochs) as f64 / 1e9;
    Ok((gflop, products_seconds(&layers, rows, 3) * steps as f64))
}

fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The metric that says how far a teacher got: velocity tracking for walk, standing up and
/// holding it for recover.
fn learn_metric(task: ahc_env::TaskKind) -> (&'static str, &'static str) {
    match task {
        ahc_env::TaskKind::Walk => (
            "episode_term/track_lin_vel",
            "linear-velocity tracking reward per episode (max 2.0 x 20 s = 40)",
        ),
        ahc_env::TaskKind::Recover => (
            "episode/stood_share",
            "share of episodes ending with the head above 1 m after 10 s",
        ),
    }
}

fn bench_learn(a: LearnArgs) -> Result<()> {
    use ahc_train::overrides::apply_overrides;
    use ahc_train::teacher_run::{Preset, TrainConfig, train_until};
    let task: ahc_env::TaskKind = a.task.into();
    let mut sets = a.sets.clone();
    sets.push("iterations=1000000".into());
    let cfg = apply_overrides(&TrainConfig::preset(task, Preset::Cpu), &sets)
        .map_err(|e| anyhow::anyhow!(e))?;
    let (env_cfg, num_envs, threads) = (cfg.env.clone(), cfg.num_envs, cfg.threads);
    let cfg_for_floor = cfg.clone();
    let steps_per_env = cfg.ppo.steps_per_env;
    let out = a.out.unwrap_or_else(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        std::path::PathBuf::from(format!("runs/bench-learn-{:?}-{t}", task).to_lowercase())
    });
    let s = train_until(
        cfg,
        &out,
        false,
        std::env::args().collect(),
        Some(a.minutes * 60.0),
    )
    .map_err(|e| anyhow::anyhow!(e))?;
    let cols = ahc_run::metrics::read_csv(&out.join("metrics.csv"))?;
    let (key, what) = learn_metric(task);
    let curve: Vec<f64> = cols
        .get(key)
        .map(|v| v.iter().copied().filter(|x| x.is_finite()).collect())
        .unwrap_or_default();
    let window = (curve.len() / 10).max(1);
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let (start, end) = (
        mean(&curve[..window.min(curve.len())]),
        mean(&curve[curve.len().saturating_sub(window)..]),
    );
    // Medians over the iterations after the first (warm-up: allocations, page faults).
    let col = |k: &str| {
        let v = cols.get(k).map_or(&[][..], |v| &v[..]);
        median(v.get(1..).filter(|r| !r.is_empty()).unwrap_or(v))
    };
    let sps = col("perf/steps_per_second");
    let (sim, inf, upd) = (
        col("perf/simulation_seconds"),
        col("perf/inference_seconds"),
        col("perf/update_seconds"),
    );
    if !a.json {
        eprintln!("measuring the same envs alone (physics-only rate) ...");
    }
    let floor = physics_only_rate(
        &env_cfg,
        num_envs,
        threads,
        a.floor_seconds,
        2 * steps_per_env,
    )?;
    let floor_update = update_floor(&cfg_for_floor)?;
    let r = LearnReport {
        task: format!("{task:?}").to_lowercase(),
        cores: std::thread::available_parallelism().map_or(1, usize::from),
        num_envs,
        steps_per_env,
        iterations: s.iterations_done,
        learning_steps_per_second: sps,
        physics_only_steps_per_second: floor,
        ratio: sps / floor,
        simulation_seconds: sim,
        inference_seconds: inf,
        update_seconds: upd,
        update_share: upd / (sim + inf + upd),
        update_gflop: floor_update.0,
        update_gflop_per_second: floor_update.0 / upd,
        products_floor_seconds: floor_update.1,
        floor_ratio: floor_update.1 / upd,
        metric: key.into(),
        metric_start: start,
        metric_end: end,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!(
        "ahc bench learn: {task:?}, cpu preset, {:.1} min, {} iterations, {} cores",
        a.minutes, s.iterations_done, r.cores
    );
    println!(
        "  with learning {sps:.0} env steps/s, the same {num_envs} envs alone {floor:.0}: ratio \
         {:.2} (target >= 0.6)",
        r.ratio
    );
    println!(
        "  per iteration: simulation {sim:.2} s, inference {inf:.2} s, update {upd:.2} s \
         (update share {:.2}, target <= 0.35)",
        r.update_share
    );
    println!(
        "  update arithmetic {:.0} GFLOP per iteration at {:.1} GFLOP/s; the bare products \
         alone {:.2} s (floor ratio {:.2})",
        r.update_gflop, r.update_gflop_per_second, r.products_floor_seconds, r.floor_ratio
    );
    println!("  {what}: {start:.3} (first 10 % of iterations) -> {end:.3} (last 10 %)");
    println!(
        "  the whole curve: {} (column {key})",
        out.join("metrics.csv").display()
    );
    let report = ahc_report::run_report::write(&out, &out.join("report"))?;
    for chart in &report.charts {
        println!("  chart: {}", chart.display());
    }
    Ok(())
}

#[derive(clap::Args)]
struct EnvArgs {
    /// Environments.
    #[arg(long, default_value_t = 64)]
    envs: usize,
    /// Policy steps per measurement.
    #[arg(long, default_value_t = 150)]
    steps: usize,
    /// Measurements; the best of each is reported.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct EnvResult {
    task: &'static str,
    /// Bare BatchSim, env steps/s.
    sim: f64,
    /// VecEnv with observations, rewards, resets, randomization, env steps/s.
    env: f64,
    /// env / sim (target >= 0.85).
    ratio: f64,
}

/// The env set up so that its physics matches a bare batch driven by the same actions: no
/// randomization (no model copies, delays or gain changes), no terminations or time-outs, motors
/// on from the start. What remains is the env's own work: observations with noise, history,
/// privileged observations, every reward term, feet bookkeeping.
fn same_physics(mut cfg: ahc_env::EnvConfig) -> ahc_env::EnvConfig {
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.walk.episode_length = 1e6;
    cfg.walk.min_base_height = f64::NEG_INFINITY;
    cfg.walk.max_gravity_z = 2.0;
    cfg.walk.terminate_contacts.clear();
    cfg.recover.episode_length = 1e6;
    cfg.recover.unactuated = 0.0;
    cfg.recover.max_joint_speed = f64::INFINITY;
    cfg.recover.max_base_speed = f64::INFINITY;
    cfg
}

fn bench_env(a: EnvArgs) -> Result<()> {
    use ahc_env::{EnvConfig, VecEnv};
    use ahc_sim::rng::stream;
    use rand::Rng;
    let mut results = Vec::new();
    for (name, cfg) in [
        ("walk", same_physics(EnvConfig::walk())),
        ("recover", same_physics(EnvConfig::recover())),
    ] {
        let n = a.envs;
        let mut env = VecEnv::new(cfg.clone(), n, a.threads, 0)?;
        let g1 = ahc_sim::build_g1(&cfg.sim, ahc_sim::Ground::Plane)?;
        let mut sim = BatchSim::new(g1, cfg.sim.clone(), n, &[], a.threads)?;
        let mut rng = stream(0, 0, "bench-env");
        // The same random actions for both, drawn before timing.
        let actions: Vec<Vec<f32>> = (0..a.steps)
            .map(|_| {
                (0..n * NUM_JOINTS)
                    .map(|_| rng.random_range(-0.5f32..=0.5))
                    .collect()
            })
            .collect();
        let (mut best_sim, mut best_env) = (0.0f64, 0.0f64);
        for r in 0..a.repeats.max(1) {
            if !a.json {
                eprintln!("bench env: {name}: repeat {}/{} ...", r + 1, a.repeats);
            }
            // New episodes for the env; the bare batch starts from the same states.
            env.reset_all();
            for (i, slot) in env.slots().iter().enumerate() {
                sim.reset(i, slot.sim.reset_state().clone());
            }
            let t = Instant::now();
            for act in &actions {
                sim.step(act)?;
            }
            best_sim = best_sim.max((a.steps * n) as f64 / t.elapsed().as_secs_f64());
            let t = Instant::now();
            for act in &actions {
                env.step(act)?;
            }
            best_env = best_env.max((a.steps * n) as f64 / t.elapsed().as_secs_f64());
        }
        results.push(EnvResult {
            task: name,
            sim: best_sim,
            env: best_env,
            ratio: best_env / best_sim,
        });
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        println!(
            "ahc bench env: {} envs x {} policy steps, random actions, plane (env steps/s, best of {})",
            a.envs, a.steps, a.repeats
        );
        println!(
            "{:<8} {:>12} {:>12} {:>10}",
            "task", "bare sim", "env", "env / sim"
        );
        for r in &results {
            println!(
                "{:<8} {:>12.0} {:>12.0} {:>10.3}",
                r.task, r.sim, r.env, r.ratio
            );
        }
        println!(
            "target: env / sim >= 0.85 (same start states and actions; env randomization and terminations off)"
        );
    }
    Ok(())
}

#[derive(clap::Args)]
struct SimArgs {
    /// Environments in the batch (more envs per thread, less waiting at each step's barrier).
    #[arg(long, default_value_t = 64)]
    envs: usize,
    /// Policy steps per env per measurement (a multiple of --episode).
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Policy steps between resets (the robot stands, topples and lies within 100 steps).
    #[arg(long, default_value_t = 100)]
    episode: usize,
    /// Measurements per configuration; the best is reported.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Threads for the "all threads" row (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Scenes to measure.
    #[arg(long, value_enum, value_delimiter = ',', default_values = ["plane", "grid"])]
    scenes: Vec<SceneKind>,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct SceneResult {
    scene: SceneKind,
    /// Bare floor, policy steps/s on one thread.
    floor: f64,
    /// Batched simulator on one thread, policy steps/s.
    batch_1_thread: f64,
    /// Batched simulator on all threads, policy steps/s.
    batch_n_threads: f64,
    threads: usize,
    /// batch_1_thread / floor (target >= 0.9).
    ratio_1_thread_to_floor: f64,
    /// batch_n_threads / batch_1_thread (target >= 1.8 for 2 threads).
    speedup_n_threads: f64,
}

#[derive(Serialize)]
struct Report {
    envs: usize,
    steps: usize,
    dt: f64,
    decimation: usize,
    cores: usize,
    results: Vec<SceneResult>,
}

pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Sim(a) => bench_sim(a),
        What::Env(a) => bench_env(a),
        What::Learn(a) => bench_learn(a),
        What::Finetune(a) => super::bench_finetune::bench_finetune(a),
        What::Distill(a) => super::bench_distill::bench_distill(a),
    }
}

fn bench_sim(a: SimArgs) -> Result<()> {
    let cfg = SimConfig::default();
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let threads = if a.threads == 0 { cores } else { a.threads };
    let mut results = Vec::new();
    for &kind in &a.scenes {
        let scene = scene::build(kind, &cfg, a.envs, 0)?;
        if !a.json {
            eprintln!("bench sim: {kind:?}: floor ...");
        }
        // Interleave the three measurements in each repeat, so noise from other tenants of the
        // machine hits all three alike; keep the best of each.
        let mut sims = Vec::new();
        for t in [1, threads] {
            sims.push(BatchSim::new(
                scene.g1.clone(),
                cfg.clone(),
                a.envs,
                &scene.origins,
                t,
            )?);
        }
        let (mut floor, mut rates) = (0.0f64, [0.0f64; 2]);
        for r in 0..a.repeats.max(1) {
            if !a.json {
                eprintln!(
                    "bench sim: {kind:?}: repeat {}/{}: floor, batch on 1 thread, on {threads} ...",
                    r + 1,
                    a.repeats
                );
            }
            floor = floor.max(floor_rate(&scene.g1, &cfg, &scene.origins, a.episode));
            for (rate, sim) in rates.iter_mut().zip(&mut sims) {
                *rate = rate.max(batch_rate(sim, a.steps, a.episode));
            }
        }
        results.push(SceneResult {
            scene: kind,
            floor,
            batch_1_thread: rates[0],
            batch_n_threads: rates[1],
            threads,
            ratio_1_thread_to_floor: rates[0] / floor,
            speedup_n_threads: rates[1] / rates[0],
        });
    }
    let report = Report {
        envs: a.envs,
        steps: a.steps,
        dt: cfg.dt,
        decimation: cfg.decimation,
        cores,
        results,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &Report) {
    println!(
        "ahc bench sim: {} envs x {} policy steps, dt {} s x {} (policy steps/s, best of runs; {} cores)",
        r.envs, r.steps, r.dt, r.decimation, r.cores
    );
    println!(
        "{:<6} {:>12} {:>14} {:>16} {:>16} {:>14}",
        "scene", "floor", "batch 1 thr", "batch N thr", "1 thr / floor", "N thr / 1 thr"
    );
    for s in &r.results {
        println!(
            "{:<6} {:>12.0} {:>14.0} {:>12.0} (N={}) {:>14.3} {:>14.2}",
            format!("{:?}", s.scene).to_lowercase(),
            s.floor,
            s.batch_1_thread,
            s.batch_n_threads,
            s.threads,
            s.ratio_1_thread_to_floor,
            s.speedup_n_threads
        );
    }
    println!("targets: 1 thr / floor >= 0.9; N thr / 1 thr >= 1.8 for 2 threads");
}

/// The floor: one MjData, PD in Rust (the same law and implicit damping), `mj_step`; one
/// episode from each of the batch's start points, so both see the same terrain on average.
fn floor_rate(g1: &G1Model, cfg: &SimConfig, origins: &[[f64; 3]], episode: usize) -> f64 {
    let steps = origins.len() * episode;
    let l = &g1.layout;
    let (kp, kd) = cfg.gains.per_joint();
    let effort = ahc_sim::robot::effort_limits();
    let target = cfg.default_q();
    let damping: [f64; NUM_JOINTS] = std::array::from_fn(|i| g1.model.dof_damping()[l.dof_adr[i]]);
    let mut data = MjData::new(g1.model.clone());
    let do_reset = |data: &mut MjData<std::sync::Arc<MjModel>>, origin: &[f64; 3]| {
        let reset = ResetState::standing(*origin, cfg.standing_height, target);
        data.reset();
        let qpos = data.qpos_mut();
        qpos[0..3].copy_from_slice(&reset.base_pos);
        qpos[3..7].copy_from_slice(&reset.base_quat);
        for i in 0..NUM_JOINTS {
            qpos[l.qpos_adr[i]] = reset.q[i];
        }
        data.forward();
    };
    let start = Instant::now();
    for step in 0..steps {
        if step % episode == 0 {
            do_reset(&mut data, &origins[step / episode]);
        }
        for _ in 0..cfg.decimation {
            let mut ctrl = [0.0; NUM_JOINTS];
            {
                let (qpos, qvel) = (data.qpos(), data.qvel());
                for i in 0..NUM_JOINTS {
                    let (q, qd) = (qpos[l.qpos_adr[i]], qvel[l.dof_adr[i]]);
                    ctrl[i] = (kp[i] * (target[i] - q) - kd[i] * qd).clamp(-effort[i], effort[i])
                        + damping[i] * qd;
                }
            }
            let c = data.ctrl_mut();
            for i in 0..NUM_JOINTS {
                c[l.actuator[i]] = ctrl[i];
            }
            data.step();
        }
    }
    steps as f64 / start.elapsed().as_secs_f64()
}

/// The batch on the same schedule, zero actions (PD toward the default pose).
fn batch_rate(sim: &mut BatchSim, steps: usize, episode: usize) -> f64 {
    let n = sim.num_envs();
    let zero = vec![0.0f32; n * NUM_JOINTS];
    let start = Instant::now();
    for step in 0..steps {
        if step % episode == 0 {
            sim.reset_all();
        }
        sim.step(&zero).expect("action length matches");
    }
    (steps * n) as f64 / start.elapsed().as_secs_f64()
}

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

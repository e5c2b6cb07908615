//! `ahc rollout`: a short simulated rollout on the plane and on the terrain grid that writes a
//! small report (JSON + Markdown + the terrain's height map). No policy yet: every env holds the
//! default pose by PD with small random actions from its own seeded stream, so what the report
//! shows is the simulator: step rates, when the unbalanced robots topple, contact forces,
//! divergences.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use ahc_sim::rng::stream;
use ahc_sim::{BatchSim, NUM_JOINTS, SimConfig};
use anyhow::Result;
use rand::Rng;
use serde::Serialize;

use crate::scene::{self, SceneKind};

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created; files are replaced atomically).
    #[arg(long, default_value = "runs/rollout")]
    out: PathBuf,
    /// Environments per scene.
    #[arg(long, default_value_t = 16)]
    envs: usize,
    /// Simulated seconds per scene.
    #[arg(long, default_value_t = 4.0)]
    seconds: f64,
    /// Amplitude of the uniform random actions (policy units; x action_scale = rad).
    #[arg(long, default_value_t = 0.2)]
    noise: f32,
    /// Threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Seed of the terrain and of the action streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Simulator config (TOML, fields of `SimConfig`); defaults are the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
}

#[derive(Serialize)]
struct SceneReport {
    scene: SceneKind,
    envs: usize,
    policy_steps: usize,
    wall_seconds: f64,
    env_steps_per_second: f64,
    realtime_factor: f64,
    /// Envs whose base fell below 0.4 m during the rollout.
    fallen: usize,
    /// Mean time of the first fall over fallen envs [s].
    mean_fall_time: Option<f64>,
    /// Mean over envs and steps of the summed vertical foot force while upright, over weight.
    upright_foot_force_over_weight: Option<f64>,
    mean_contacts: f64,
    divergences: u64,
    final_mean_base_height: f64,
    final_mean_head_height: f64,
}

#[derive(Serialize)]
struct Report {
    ahc_version: &'static str,
    seed: u64,
    sim: SimConfig,
    mass_kg: f64,
    scenes: Vec<SceneReport>,
}

pub fn run(args: Args) -> Result<()> {
    let cfg: SimConfig = match &args.config {
        Some(p) => crate::io::read_toml(p)?,
        None => SimConfig::default(),
    };
    cfg.validate()?;
    std::fs::create_dir_all(&args.out)?;
    ahc_atomic::write(
        &args.out.join("sim.toml"),
        toml::to_string(&cfg)?.as_bytes(),
    )?;
    let steps = (args.seconds / cfg.policy_dt()).round().max(1.0) as usize;
    let mut scenes = Vec::new();
    let mut mass = 0.0;
    for kind in [SceneKind::Plane, SceneKind::Grid] {
        eprintln!("rollout: {kind:?}: building the scene ...");
        let sc = scene::build(kind, &cfg, args.envs, args.seed)?;
        mass = sc.g1.layout.mass;
        if let Some(terrain) = &sc.terrain {
            let png = args.out.join("terrain.png");
            ahc_terrain::write_terrain_png(terrain, &png)?;
        }
        let mut sim = BatchSim::new(
            sc.g1.clone(),
            cfg.clone(),
            args.envs,
            &sc.origins,
            args.threads,
        )?;
        scenes.push(rollout_scene(kind, &mut sim, &args, steps, mass)?);
    }
    let report = Report {
        ahc_version: env!("CARGO_PKG_VERSION"),
        seed: args.seed,
        sim: cfg,
        mass_kg: mass,
        scenes,
    };
    let json = args.out.join("report.json");
    ahc_atomic::write(&json, serde_json::to_string_pretty(&report)?.as_bytes())?;
    let md = args.out.join("report.md");
    ahc_atomic::write(&md, markdown(&report).as_bytes())?;
    println!("{}", markdown(&report));
    println!(
        "wrote {}, {} and {}",
        md.display(),
        json.display(),
        args.out.join("terrain.png").display()
    );
    Ok(())
}

fn rollout_scene(
    kind: SceneKind,
    sim: &mut BatchSim,
    args: &Args,
    steps: usize,
    mass: f64,
) -> Result<SceneReport> {
    let n = sim.num_envs();
    let weight = mass * 9.81;
    let mut rngs: Vec<_> = (0..n)
        .map(|i| stream(args.seed, i, "rollout-actions"))
        .collect();
    let mut actions = vec![0.0f32; n * NUM_JOINTS];
    let mut fall_time: Vec<Option<f64>> = vec![None; n];
    let (mut force_ratio_sum, mut force_samples, mut contacts_sum) = (0.0, 0usize, 0.0);
    let start = Instant::now();
    let report_every = (steps / 4).max(1);
    for step in 0..steps {
        for (i, r) in rngs.iter_mut().enumerate() {
            for a in &mut actions[i * NUM_JOINTS..(i + 1) * NUM_JOINTS] {
                *a = r.random_range(-args.noise..=args.noise);
            }
        }
        sim.step(&actions)?;
        for e in sim.divergences() {
            eprintln!(
                "rollout: {kind:?}: env {} diverged at t={:.2} s ({}); reset",
                e.env, e.time, e.reason
            );
        }
        for (i, s) in sim.states().enumerate() {
            let ground = sim.env(i).reset_state().base_pos[2] - sim.config().standing_height;
            contacts_sum += s.ncon as f64;
            if fall_time[i].is_none() && s.base_pos[2] - ground < 0.4 {
                fall_time[i] = Some(s.time);
            }
            if fall_time[i].is_none() && s.gravity[2] < -0.97 && s.time > 0.2 {
                force_ratio_sum += (s.feet_force[0][2] + s.feet_force[1][2]) / weight;
                force_samples += 1;
            }
        }
        if (step + 1) % report_every == 0 {
            let elapsed = start.elapsed().as_secs_f64();
            eprintln!(
                "rollout: {kind:?}: {}/{} steps, {:.0} env steps/s, {} of {n} fallen",
                step + 1,
                steps,
                ((step + 1) * n) as f64 / elapsed,
                fall_time.iter().filter(|t| t.is_some()).count()
            );
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let falls: Vec<f64> = fall_time.iter().flatten().copied().collect();
    let mean = |v: &mut dyn Iterator<Item = f64>| {
        let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
        s / c.max(1) as f64
    };
    Ok(SceneReport {
        scene: kind,
        envs: n,
        policy_steps: steps,
        wall_seconds: wall,
        env_steps_per_second: (steps * n) as f64 / wall,
        realtime_factor: (steps * n) as f64 * sim.config().policy_dt() / wall,
        fallen: falls.len(),
        mean_fall_time: (!falls.is_empty()).then(|| falls.iter().sum::<f64>() / falls.len() as f64),
        upright_foot_force_over_weight: (force_samples > 0)
            .then(|| force_ratio_sum / force_samples as f64),
        mean_contacts: contacts_sum / (steps * n) as f64,
        divergences: sim.total_divergences(),
        final_mean_base_height: mean(&mut sim.states().map(|s| s.base_pos[2])),
        final_mean_head_height: mean(&mut sim.states().map(|s| s.head_height)),
    })
}

fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# ahc rollout report\n");
    let _ = writeln!(
        s,
        "Simulator only, no policy: each env holds the default pose by PD (dt {} s x {}, {:.0} Hz) \
         with small random actions. PD alone cannot balance the G1, so the robots topple within \
         about a second: that is expected. G1 mass {:.2} kg, seed {}.\n",
        r.sim.dt,
        r.sim.decimation,
        1.0 / r.sim.policy_dt(),
        r.mass_kg,
        r.seed
    );
    let _ = writeln!(
        s,
        "| scene | envs | steps | env steps/s | x real time | fallen | mean fall time [s] | foot force / weight (upright) | contacts | divergences |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for sc in &r.scenes {
        let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |x| format!("{x:.p$}"));
        let _ = writeln!(
            s,
            "| {:?} | {} | {} | {:.0} | {:.1} | {} | {} | {} | {:.1} | {} |",
            sc.scene,
            sc.envs,
            sc.policy_steps,
            sc.env_steps_per_second,
            sc.realtime_factor,
            sc.fallen,
            opt(sc.mean_fall_time, 2),
            opt(sc.upright_foot_force_over_weight, 3),
            sc.mean_contacts,
            sc.divergences
        );
    }
    let _ = writeln!(
        s,
        "\nThe terrain grid's height map is `terrain.png` (levels along x, terrain columns along y)."
    );
    s
}

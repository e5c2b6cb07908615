//! How a recovery teacher does alone: its own env config with no lift force, no randomization
//! (unless `+rand` below) and full 10 s episodes from the fallen start, the actions drawn around the mean with the
//! policy's standard deviation times each factor given (0 = the deterministic policy; `zero`:
//! the zero action, the PD on the posture schedule's targets alone, no policy). Prints
//! per factor: the share of episodes whose head stood above 1 m at the end, the share whose
//! head ever reached 1 m, the share that fell (base below 0.5 m) after reaching it, the mean
//! number of such falls per episode (the rule re-arms when the head is up again), the share
//! that succeeded by the evaluation's rule (up at the end, never fallen after reaching 1 m;
//! its 95 % Wilson interval on the next line: 256 envs pin a rate near 0.5 to about +-0.06),
//! the mean final head height, and the mean seconds from first reaching 1 m to the first fall
//! (to the end without one). Then, of the episodes that end with the head below 1 m, how many
//! end with the pelvis upright (uprightness >= 0.9: sitting or kneeling), and their mean
//! uprightness, RMS leg deviation from the default pose, shin uprightness and action scale
//! (`sim.upright_action_scale`); and, at each env's first step with the head at 1 m, the mean
//! base vertical speed, the pelvis's xy distance from the feet's mean, the base's tilting rate,
//! the feet on the ground, the legs' deviation from the default pose and the action scale: a
//! jump arrives fast with the feet off, a topple off the feet; and the mean over the envs of
//! each episode's peak base vertical speed.
//! START `standing` starts every episode standing in the default pose instead
//! (`recover.standing_start_share = 1`): the balance alone; `crouch` starts them crouched by
//! a depth drawn in [0, 1] toward the deep squat (`recover.standing_start_crouch = 1`);
//! `clip:LO-HI` starts them at rest in a stand-up clip's pose at a phase drawn in [LO, HI] of
//! the clip (`recover.clip_start_share = 1`, `clip_start_phase = [LO, HI]`; `clip` alone: 0-1).
//! `+rand=TERM@LEVEL` after START (`fallen+rand=kp@1`) randomizes that term of the table
//! (`all`: every term) at LEVEL, the share of its range the curriculum draws from, instead of
//! nothing; `+blind` after it (`fallen+rand=kd@1+blind`) hands the policy the nominal robot's
//! privileged values (friction, Kp and Kd scales, payload, CoM shift) instead of the drawn ones:
//! the physics randomized, the teacher's inputs not. `+lift` last (`fallen+lift`) keeps the training's lift force at its initial value
//! (each env's force moves only on its resets, which a probe has none of). `+eval` after all
//! (`fallen+eval`) runs the same env in the evaluation scene's plane patch (a height field)
//! instead of the training's plane.
//! BALANCE, a second teacher run, hands each env over to it while the robot stands (pelvis
//! uprightness >= 0.9 and RMS leg deviation from the default pose <= LEGS rad) and back to
//! RUN once the uprightness drops below 0.7 or the base below 0.5 m: a two-behaviour switch
//! (its mean converted into RUN's action units; both draw noise of their own std x factor).
//!
//! ```sh
//! cargo run --release -p ahc-train --example recover_probe -- RUN [ENVS=64] [FACTORS=0,0.5,1] [START=fallen] [BALANCE] [LEGS=0.3]
//! ```

use std::path::PathBuf;

use ahc_env::VecEnv;
use ahc_train::teacher_env::write_actor_rows;
use ahc_train::teacher_policy::TeacherPolicy;
use rand::{Rng, SeedableRng};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let run = PathBuf::from(
        args.first()
            .ok_or("usage: recover_probe RUN [ENVS] [FACTORS]")?,
    );
    let envs: usize = args
        .get(1)
        .map_or(Ok(64), |s| s.parse())
        .map_err(|e| format!("ENVS: {e}"))?;
    // `zero` (None): the zero action, the PD holding the posture schedule's base alone.
    let factors: Vec<Option<f32>> = args
        .get(2)
        .map_or("0,0.5,1", String::as_str)
        .split(',')
        .map(|s| match s {
            "zero" => Ok(None),
            _ => s
                .parse()
                .map(Some)
                .map_err(|e| format!("FACTORS ({s}): {e}")),
        })
        .collect::<Result<_, String>>()?;
    let start = args.get(3).map_or("fallen", String::as_str);
    let (start, eval_scene) = match start.strip_suffix("+eval") {
        Some(s) => (s, true),
        None => (start, false),
    };
    let (start, lift) = match start.strip_suffix("+lift") {
        Some(s) => (s, true),
        None => (start, false),
    };
    let (start, blind) = match start.strip_suffix("+blind") {
        Some(s) => (s, true),
        None => (start, false),
    };
    let (start, randomize) = match start.split_once("+rand=") {
        None => (start, None),
        Some((s, spec)) => {
            let bad = || format!("START: +rand={spec} (+rand=TERM@LEVEL, e.g. +rand=kp@1)");
            let (term, level) = spec.split_once('@').ok_or_else(bad)?;
            let level: f64 = level.parse().map_err(|_| bad())?;
            (s, Some((term.to_string(), level)))
        }
    };
    let (standing, crouch) = match start {
        "fallen" => (false, 0.0),
        "standing" => (true, 0.0),
        "crouch" => (true, 1.0),
        _ if start.starts_with("clip") => (false, 0.0),
        other => {
            return Err(format!("START: {other} (fallen, standing, crouch or clip:LO-HI)").into());
        }
    };
    let clip_phase = match start.strip_prefix("clip") {
        None => None,
        Some("") => Some([0.0, 1.0]),
        Some(range) => {
            let bad = || format!("START: {start} (clip:LO-HI, e.g. clip:0.5-1)");
            let (lo, hi) = range
                .strip_prefix(':')
                .and_then(|r| r.split_once('-'))
                .ok_or_else(bad)?;
            Some([
                lo.parse().map_err(|_| bad())?,
                hi.parse().map_err(|_| bad())?,
            ])
        }
    };
    let policy = TeacherPolicy::load(&run)?;
    let balance = args
        .get(4)
        .map(|b| TeacherPolicy::load(b.as_ref()))
        .transpose()?;
    let legs_max: f64 = args
        .get(5)
        .map_or(Ok(0.3), |s| s.parse())
        .map_err(|e| format!("LEGS: {e}"))?;
    let mut cfg = policy.cfg.env.clone();
    cfg.recover.standing_start_share = if standing { 1.0 } else { 0.0 };
    cfg.recover.standing_start_crouch = crouch;
    if let Some(phase) = clip_phase {
        cfg.recover.clip_start_share = 1.0;
        cfg.recover.clip_start_phase = phase;
    } else {
        cfg.recover.clip_start_share = 0.0;
    }
    // Only the START's kind (a single episode would never reach a replay start anyway).
    cfg.recover.replay_start_share = 0.0;
    // The START's phases as given, not the training's clip curriculum.
    cfg.recover.clip_curriculum.enabled = false;
    cfg.random_initial_episode_length = false;
    cfg.randomization.set_all(false);
    if let Some((term, level)) = &randomize {
        let names = cfg.randomization.terms().map(|(n, _)| n);
        if term != "all" && !names.contains(&term.as_str()) {
            return Err(
                format!("START: +rand={term}: not a term of the table {names:?} or all").into(),
            );
        }
        for (name, u) in cfg.randomization.terms_mut() {
            u.enabled = term == "all" || name == term;
        }
        // The level is the curriculum's: on, starting (and staying, over one episode) there.
        cfg.randomization.curriculum.enabled = true;
        cfg.randomization.curriculum.initial_level = *level;
    }
    // The privileged slices a randomization draws (those before the base's velocity), as the
    // nominal robot has them: what `+blind` hands the policy.
    let nominal_privileged: Option<Vec<f32>> = if blind {
        let drawn: usize = ahc_env::obs::PRIVILEGED_LAYOUT
            .iter()
            .take_while(|(name, _)| *name != "base_lin_vel")
            .map(|(_, n)| n)
            .sum();
        let mut nominal = cfg.clone();
        nominal.randomization.set_all(false);
        Some(VecEnv::new(nominal, 1, 0, 7)?.privileged[..drawn].to_vec())
    } else {
        None
    };
    cfg.recover.force_curriculum.enabled &= lift;
    if eval_scene {
        // The eval scene takes its ranges as configured (`+rand` levels are not for it).
        if randomize.is_some() || lift {
            return Err("START: +eval goes with neither +rand nor +lift".into());
        }
        cfg.randomization.curriculum.enabled = false;
        cfg.scene = ahc_env::SceneKind::Eval;
        cfg.eval = Some(ahc_env::EvalSceneConfig {
            patch: ahc_terrain::TerrainKind::Flat,
            task: ahc_terrain::EvalTask::Recovery,
            ..Default::default()
        });
    }
    let steps = (cfg.recover.episode_length / cfg.sim.policy_dt()).round() as usize;
    let std: Vec<f32> = policy.log_std().iter().map(|v| v.exp()).collect();
    let balance_std: Vec<f32> = match &balance {
        Some(b) => b
            .log_std_for_env(&cfg.sim)?
            .iter()
            .map(|v| v.exp())
            .collect(),
        None => Vec::new(),
    };
    if let Some(b) = &balance {
        println!(
            "switching to {} (iteration {}) while standing",
            b.run.display(),
            b.iteration
        );
    }
    println!(
        "{} (iteration {}): {envs} envs x {} s from {} starts, {}, {}",
        run.display(),
        policy.iteration,
        cfg.recover.episode_length,
        match (standing, crouch > 0.0, clip_phase) {
            (_, _, Some([lo, hi])) => format!("clip ({lo}-{hi} of the stand-up)"),
            (true, true, _) => "crouched".into(),
            (true, false, _) => "standing".into(),
            (false, _, None) => "fallen".into(),
        },
        if cfg.recover.force_curriculum.enabled {
            "the training's initial lift (fixed)"
        } else {
            "no lift"
        },
        match &randomize {
            Some((term, level)) => format!(
                "randomized: {term} at level {level}{}",
                if blind {
                    " (the policy sees the nominal privileged values)"
                } else {
                    ""
                }
            ),
            None => "no randomization".into(),
        }
    );
    println!(
        "{:>7} {:>10} {:>10} {:>11} {:>6} {:>8} {:>11} {:>6}",
        "factor", "stood_end", "reached_1m", "fell_after", "falls", "success", "final_head", "up_s"
    );
    for &f in &factors {
        let mut env = VecEnv::new(cfg.clone(), envs, 0, 7)?;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut rows = Vec::new();
        let (mut reached, mut fell) = (vec![false; envs], vec![false; envs]);
        let (mut up, mut falls) = (vec![false; envs], vec![0usize; envs]);
        // Steps from first reaching 1 m to the first fall (counted while `up_steps` runs).
        let (mut up_steps, mut first_fall) = (vec![0usize; envs], vec![false; envs]);
        // Which envs the balance teacher drives, and how often it took over.
        let (mut balancing, mut handovers) = (vec![false; envs], 0usize);
        // At each env's first step with the head at 1 m: (base vertical speed [m/s], pelvis to
        // the feet's mean xy [m], |base angular velocity xy| [rad/s], feet on the ground).
        // Then the leg deviation [rad] and the action scale [rad per unit action] there, and
        // per env the peak base vertical speed [m/s] over the episode.
        let mut arrival: Vec<[f64; 6]> = Vec::new();
        let mut peak_rise = vec![f64::NEG_INFINITY; envs];
        let d = cfg.sim.default_q();
        let posture = cfg.sim.posture_scale();
        let a_dim = std.len();
        for _ in 0..steps - 1 {
            if let Some(nominal) = &nominal_privileged {
                let p = env.privileged_dim();
                for i in 0..envs {
                    env.privileged[i * p..i * p + nominal.len()].copy_from_slice(nominal);
                }
            }
            write_actor_rows(&env.history, &env.obs, &env.privileged, envs, &mut rows);
            let mut a = match f {
                Some(_) => policy.mean(&rows),
                None => vec![0.0; envs * a_dim],
            };
            if let Some(b) = &balance {
                let base = env.base_heights();
                for (i, on) in balancing.iter_mut().enumerate() {
                    let st = env.slots()[i].sim.state();
                    let upright = -st.gravity[2];
                    if !*on && upright >= 0.9 && ahc_sim::pd::leg_deviation(&st.q, &d) <= legs_max {
                        *on = true;
                        handovers += 1;
                    } else if *on && (upright < 0.7 || base[i] < 0.5) {
                        *on = false;
                    }
                }
                let m = b.mean_for_env(&rows, &cfg.sim)?;
                for i in (0..envs).filter(|&i| balancing[i]) {
                    a[i * a_dim..(i + 1) * a_dim].copy_from_slice(&m[i * a_dim..(i + 1) * a_dim]);
                }
            }
            for (k, v) in a.iter_mut().enumerate() {
                // Box-Muller: one standard normal per action.
                let (u1, u2): (f32, f32) = (rng.random::<f32>().max(1e-12), rng.random());
                let z = (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos();
                let s = if balancing[k / a_dim] {
                    &balance_std
                } else {
                    &std
                };
                *v += f.unwrap_or(0.0) * s[k % a_dim] * z;
            }
            env.step(&a)?;
            let (base, head) = (env.base_heights(), env.head_heights());
            for i in 0..envs {
                let st = env.slots()[i].sim.state();
                peak_rise[i] = peak_rise[i].max(st.base_lin_vel_world[2]);
                if !reached[i] && head[i] >= 1.0 {
                    let feet: [f64; 2] =
                        std::array::from_fn(|k| 0.5 * (st.feet_pos[0][k] + st.feet_pos[1][k]));
                    let offset = (st.base_pos[0] - feet[0]).hypot(st.base_pos[1] - feet[1]);
                    let on_ground = (0..2).filter(|&k| st.foot_in_contact(k, 1.0)).count();
                    arrival.push([
                        st.base_lin_vel_world[2],
                        offset,
                        st.base_ang_vel[0].hypot(st.base_ang_vel[1]),
                        on_ground as f64,
                        ahc_sim::pd::leg_deviation(&st.q, &d),
                        posture.at(&st.q, &d, &st.gravity),
                    ]);
                }
                reached[i] |= head[i] >= 1.0;
                fell[i] |= reached[i] && base[i] < 0.5;
                up[i] |= head[i] >= 1.0;
                if up[i] && base[i] < 0.5 {
                    up[i] = false;
                    falls[i] += 1;
                    first_fall[i] = true;
                }
                if reached[i] && !first_fall[i] {
                    up_steps[i] += 1;
                }
            }
        }
        let head = env.head_heights();
        let share = |c: usize| c as f64 / envs as f64;
        let success = (0..envs).filter(|&i| head[i] >= 1.0 && !fell[i]).count();
        let label = f.map_or("zero".to_string(), |f| format!("{f:.2}"));
        println!(
            "{label:>7} {:>10.3} {:>10.3} {:>11.3} {:>6.2} {:>8.3} {:>11.3} {:>6.2}",
            share(head.iter().filter(|h| **h >= 1.0).count()),
            share(reached.iter().filter(|r| **r).count()),
            share(fell.iter().filter(|r| **r).count()),
            falls.iter().sum::<usize>() as f64 / envs as f64,
            share(success),
            head.iter().map(|h| f64::from(*h)).sum::<f64>() / envs as f64,
            up_steps.iter().sum::<usize>() as f64 * cfg.sim.policy_dt() / envs as f64
        );
        let [lo, hi] = ahc_eval::wilson_interval(success, envs, 1.96);
        println!("        success: 95 % interval {lo:.3}-{hi:.3} (Wilson, {envs} envs)");
        if !arrival.is_empty() {
            let m = |k: usize| arrival.iter().map(|a| a[k]).sum::<f64>() / arrival.len() as f64;
            println!(
                "        on first reaching 1 m ({} envs): base rising at {:.2} m/s, pelvis {:.2} m \
                 from the feet's mean (xy), tilting at {:.2} rad/s, {:.2} feet on the ground; \
                 legs {:.2} rad from the default pose, action scale {:.3}",
                arrival.len(),
                m(0),
                m(1),
                m(2),
                m(3),
                m(4),
                m(5)
            );
        }
        println!(
            "        peak base rising speed over the episode: {:.2} m/s (mean of the envs)",
            peak_rise.iter().sum::<f64>() / envs as f64
        );
        if balance.is_some() {
            println!(
                "        balance teacher: {handovers} handovers, driving {} of {envs} at the end",
                balancing.iter().filter(|b| **b).count()
            );
        }
        // Of the episodes down at the end: (uprightness, leg deviation, shin uprightness,
        // action scale).
        let down: Vec<[f64; 4]> = (0..envs)
            .filter(|&i| head[i] < 1.0)
            .map(|i| env.slots()[i].sim.state())
            .map(|st| {
                let legs = ahc_sim::pd::leg_deviation(&st.q, &d);
                let shins = ahc_sim::pd::shin_uprightness(&st.q, &st.gravity);
                [
                    -st.gravity[2],
                    legs,
                    shins,
                    posture.at(&st.q, &d, &st.gravity),
                ]
            })
            .collect();
        let mean = |k: usize| down.iter().map(|p| p[k]).sum::<f64>() / down.len().max(1) as f64;
        println!(
            "        down at the end: {} of {envs}, {} with the pelvis upright (>= 0.9); mean \
             uprightness {:.2}, leg deviation {:.2} rad, shin uprightness {:.2}, action scale \
             {:.3}",
            down.len(),
            down.iter().filter(|p| p[0] >= 0.9).count(),
            mean(0),
            mean(1),
            mean(2),
            mean(3)
        );
    }
    Ok(())
}

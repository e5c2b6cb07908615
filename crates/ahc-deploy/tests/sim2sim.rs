//! Sim-to-sim: a short evaluation in both simulators gives finite metrics and a gap table, and
//! both simulators' envs write the same policy rows for the same MuJoCo state.

mod common;

use ahc_deploy::{Bundle, Sim2SimConfig, export_bundle, run_sim2sim, sim2sim_eval_configs};
use ahc_env::EnvConfig;
use ahc_eval::{EvalConfig, PatchRun};
use ahc_sim::SimConfig;
use ahc_terrain::{EvalTask, TerrainKind};
use common::{random_student, temp_dir};

/// A bundle trained with a pose of its own (knees 0.7, elbows 0.5 rad), unlike the default
/// that `Sim2SimConfig::default().sim` carries: the second simulator must take the bundle's.
fn bundle(tag: &str) -> Bundle {
    let dir = temp_dir(tag);
    let mut env = EnvConfig::walk();
    for (joint, q) in [
        ("left_knee_joint", 0.7),
        ("right_knee_joint", 0.7),
        ("left_elbow_joint", 0.5),
        ("right_elbow_joint", 0.5),
    ] {
        env.sim.default_pose.insert(joint.into(), q);
    }
    let b = export_bundle(random_student(5), &env, &dir).expect("export");
    // The bundle is loaded; its folder name labels the rows.
    std::fs::remove_dir_all(&dir).expect("clean up");
    b
}

fn short_eval() -> EvalConfig {
    EvalConfig {
        envs_per_patch: 2,
        threads: 1,
        locomotion_seconds: 0.4,
        recovery_seconds: 0.8,
        progress: false,
        ..EvalConfig::default()
    }
}

#[test]
fn short_run_gives_finite_metrics_in_both_simulators() {
    let dir = temp_dir("s2s-run");
    export_bundle(random_student(5), &EnvConfig::walk(), &dir).expect("export");
    let cfg = Sim2SimConfig {
        gain_scale: [0.9, 1.1],
        latency_ms: 20.0,
        ..Sim2SimConfig::default()
    };
    let start = std::time::Instant::now();
    let r = run_sim2sim(&dir, &cfg, &short_eval()).expect("sim2sim");
    std::fs::remove_dir_all(&dir).expect("clean up");
    println!(
        "sim2sim: {:.1} s wall\n{}",
        start.elapsed().as_secs_f64(),
        r.to_markdown()
    );
    assert_eq!(
        (r.training.config.sim.dt, r.sim2sim.config.sim.dt),
        (0.005, 0.002)
    );
    assert_eq!(
        r.sim2sim.config.randomization.action_delay_ms.range,
        [20.0, 20.0]
    );
    for (which, rep) in [("training", &r.training), ("sim2sim", &r.sim2sim)] {
        assert!(rep.multi_behavior, "{which}");
        assert_eq!(
            (rep.locomotion.len(), rep.recovery.len()),
            (4, 4),
            "{which}"
        );
        for p in rep.locomotion.iter().chain(&rep.recovery) {
            assert_eq!(p.trials, 2, "{which} {:?}", p.terrain);
            assert!(
                (0.0..=1.0).contains(&p.success_rate),
                "{which} {:?}",
                p.terrain
            );
            assert!(p.mean_episode_time.is_finite() && p.mean_episode_time > 0.0);
        }
        for p in &rep.locomotion {
            let d = p.mean_distance.expect("locomotion has a distance");
            assert!(
                d.is_finite() && d.abs() < 2.0,
                "{which} {:?}: {d} m in 0.4 s",
                p.terrain
            );
        }
    }
    let md = r.to_markdown();
    let rows = md
        .lines()
        .filter(|l| l.starts_with("| locomotion") || l.starts_with("| recovery"));
    assert_eq!(
        rows.count(),
        4 * 2 + 4,
        "Succ. and Dist. per locomotion patch, Succ. per recovery"
    );
    assert!(
        md.contains("@ sim2sim (dt 0.002 s x 10, kp x0.9, kd x1.1, friction 0.6, latency 20 ms)")
    );
}

#[test]
fn both_simulators_write_the_same_rows_for_the_same_state() {
    let b = bundle("s2s-rows");
    // Friction fixed in both runs: the randomization streams then draw the same numbers, so
    // env i starts in the same MuJoCo state with the same command and noise in both.
    let mut eval = short_eval();
    eval.randomization.friction.enabled = false;
    let cfg = Sim2SimConfig::default();
    let (a, s) = sim2sim_eval_configs(&b, &cfg, &eval).expect("configs");
    assert_ne!((a.sim.dt, a.sim.decimation), (s.sim.dt, s.sim.decimation));
    assert_eq!(
        s.sim.default_q(),
        b.sidecar.default_q(),
        "the bundle's pose"
    );
    assert_ne!(cfg.sim.default_q(), b.sidecar.default_q());
    for (task, kind) in [
        (EvalTask::Locomotion, TerrainKind::Flat),
        (EvalTask::Recovery, TerrainKind::Slope),
    ] {
        let ra = PatchRun::new(&a, task, kind, true).expect("training sim");
        let rs = PatchRun::new(&s, task, kind, true).expect("second sim");
        let (ea, es) = (ra.env(), rs.env());
        for i in 0..eval.envs_per_patch {
            let (sa, ss) = (ea.slots()[i].sim.state(), es.slots()[i].sim.state());
            assert_eq!(
                (sa.base_quat, sa.q),
                (ss.base_quat, ss.q),
                "{task:?} env {i}: state"
            );
        }
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&ea.obs),
            bits(&es.obs),
            "{task:?}: proprioception rows"
        );
        assert_eq!(
            bits(&ea.history),
            bits(&es.history),
            "{task:?}: history rows"
        );
        // The rows are not trivial: the joints sit away from the default pose.
        assert!(
            ea.obs
                .chunks(69)
                .all(|o| o[9..29].iter().any(|&x| x != 0.0))
        );
    }
}

#[test]
fn settings_that_cannot_work_are_named() {
    let b = bundle("s2s-bad");
    let eval = short_eval();
    let cases = [
        (
            Sim2SimConfig {
                latency_ms: 500.0,
                ..Sim2SimConfig::default()
            },
            "latency_ms = 500: must be in [0, 140",
        ),
        (
            Sim2SimConfig {
                gain_scale: [0.0, 1.0],
                ..Sim2SimConfig::default()
            },
            "gain_scale[0] (kp) = 0",
        ),
        (
            Sim2SimConfig {
                sim: SimConfig {
                    dt: 0.002,
                    decimation: 5,
                    ..SimConfig::default()
                },
                ..Sim2SimConfig::default()
            },
            "sim.dt x sim.decimation = 0.002 s x 5 = 0.01 s: must be the training policy step 0.02 s",
        ),
    ];
    for (cfg, want) in cases {
        let e = sim2sim_eval_configs(&b, &cfg, &eval)
            .expect_err(want)
            .to_string();
        assert!(e.contains(want), "{e}");
    }
}

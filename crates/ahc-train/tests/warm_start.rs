//! `init_from`: a new teacher run starts from another run's weights, its actions converted so
//! that the upright posture keeps its joint targets (here a balance policy at `q_default +
//! 0.25 a` into the posture schedule 1.0 -> 0.075).

use ahc_env::TaskKind;
use ahc_train::teacher_ac::teacher;
use ahc_train::teacher_policy::TeacherPolicy;
use ahc_train::teacher_run::{Preset, TrainConfig, train};
use ahc_train::warm_start::warm_start;

fn tiny(scale: f64) -> TrainConfig {
    let mut cfg = TrainConfig::preset(TaskKind::Recover, Preset::Cpu);
    cfg.num_envs = 4;
    cfg.ppo.steps_per_env = 4;
    cfg.iterations = 1;
    cfg.threads = 1;
    // A fixed scale (the preset schedules it by posture: 1.0 lying, 0.075 upright).
    cfg.env.sim.action_scale = scale;
    cfg.env.sim.upright_action_scale = None;
    cfg
}

fn metric(run: &std::path::Path, column: &str) -> f64 {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == column).unwrap();
    row[i].parse().unwrap()
}

#[test]
fn a_warm_start_keeps_the_upright_joint_targets_and_checks_its_source() {
    let base = std::env::temp_dir().join(format!("ahc-warm-start-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let src = base.join("balance");
    train(tiny(0.25), &src, false, Vec::new()).unwrap();
    let a = TeacherPolicy::load(&src).unwrap();

    // The target: 1.0 lying, 0.075 upright, so k = 0.25 / 0.075.
    let mut cfg = tiny(1.0);
    cfg.env.sim.upright_action_scale = Some(0.075);
    let k = 0.25 / 0.075;
    let w = a.input_dim();
    let cur = ahc_env::obs::PROPRIO_DIM + ahc_env::obs::PRIVILEGED_DIM;
    let mut b = teacher(
        &cfg.net,
        w - cur,
        cur,
        cur,
        ahc_sim::NUM_JOINTS,
        4,
        cfg.ppo.max_grad_norm,
        7,
    );
    // As `ahc train` builds it: the privileged values' std floored as `TeacherPolicy` has it.
    b.floor_privileged(&cfg.env.randomization);
    let line = warm_start(&mut b, &cfg, &src).unwrap();
    assert!(line.contains("x 3.3333"), "{line}");

    // Rows in the source's units; the same rows in the target's: every last action (49..69 of
    // each 69-value block: 10 history steps and the current observation) k times larger.
    let n = 3;
    let rows: Vec<f32> = (0..n * w)
        .map(|i| ((i * 7919) % 200) as f32 / 100.0 - 1.0)
        .collect();
    let mut scaled = rows.clone();
    for row in scaled.chunks_mut(w) {
        for blk in 0..11 {
            for v in &mut row[blk * 69 + 49..(blk + 1) * 69] {
                *v *= k as f32;
            }
        }
    }
    let want: Vec<f32> = a.mean(&rows).iter().map(|m| m * k as f32).collect();
    let got = b.mean(&scaled);
    assert_eq!(got.len(), n * ahc_sim::NUM_JOINTS);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-4 * (1.0 + w.abs()), "{g} vs {w}");
    }
    for (s, l) in b.action_std().iter().zip(a.log_std()) {
        assert!((s - l.exp() * k as f32).abs() < 1e-5, "{s} vs {}", l.exp());
    }

    // Through `train`: the run starts at the converted std (one iteration moves it a little).
    cfg.init_from = Some(src.clone());
    let dst = base.join("posture");
    train(cfg.clone(), &dst, false, Vec::new()).unwrap();
    let own: f64 = a.log_std().iter().map(|l| f64::from(l.exp())).sum::<f64>() / 20.0;
    let std0 = metric(&dst, "ppo/action_std");
    assert!(
        (std0 / (own * k) - 1.0).abs() < 0.05,
        "std {std0} after the first iteration, source {own} x {k}"
    );
    let saved: TrainConfig = ahc_train::run_setup::read_config(&dst).unwrap();
    assert_eq!(saved.init_from.as_deref(), Some(src.as_path()));

    // Other network sizes: an error naming the file and the reason.
    cfg.net.actor_hidden = vec![32, 32];
    let e = train(cfg, &base.join("other"), false, Vec::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("model.safetensors") && e.contains("network sizes"),
        "{e}"
    );
    // A new run that fails to start leaves no run directory behind to block its retry.
    assert!(
        !base.join("other").exists(),
        "a failed start left its run directory"
    );
    let _ = std::fs::remove_dir_all(&base);
}

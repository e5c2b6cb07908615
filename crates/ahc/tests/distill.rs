//! `ahc distill` end to end on two tiny (1-iteration, fixed) teachers: the loss falls within the
//! stated budget, the teachers are selected by base height, the gate's weights sum to one, and
//! teacher runs of the wrong task are refused.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::column;

fn ahc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ahc"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-distill-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Fails the test with the command's stderr unless it succeeded.
fn succeeded(st: &std::process::Output) {
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
}

fn teacher(task: &str, out: &Path, sets: &[&str]) {
    let st = ahc()
        .args(["train", "--task", task, "--out", out.to_str().unwrap()])
        .args(["--iterations", "1", "--set", "num_envs=8"])
        .args(["--set", "ppo.steps_per_env=8", "--set", "threads=1"])
        .args(sets.iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap();
    succeeded(&st);
}

/// Two one-iteration teachers; the recovery one at the walker's fixed 0.25 (a posture
/// schedule of one value): every label in the student's units as it is, so a loss measures
/// the fit alone. (With the preset's schedule, 1.0 lying and 0.075 standing, the student's one
/// log std cannot follow the labels' state-dependent std:
/// `distillation_converts_a_posture_scheduled_teacher`.)
fn fixed_scale_teachers(walk: &Path, recover: &Path) {
    teacher("walk", walk, &[]);
    teacher(
        "recover",
        recover,
        &[
            "env.sim.action_scale=0.25",
            "env.sim.upright_action_scale=0.25",
        ],
    );
}

#[test]
fn distillation_loss_falls_on_fixed_teachers() {
    let root = scratch("falls");
    let (walk, recover, out) = (
        root.join("walk"),
        root.join("recover"),
        root.join("student"),
    );
    fixed_scale_teachers(&walk, &recover);

    // Budget: 12 iterations x 2 pools x 8 envs x 16 steps = 3072 labelled states.
    let st = ahc()
        .args(["distill", "--walk", walk.to_str().unwrap()])
        .args([
            "--recover",
            recover.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--iterations", "12", "--set", "envs_per_behavior=8"])
        .args(["--set", "steps_per_env=16", "--set", "threads=1"])
        .output()
        .unwrap();
    succeeded(&st);
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let lw = column(&csv, "distill/loss_walk");
    let lr = column(&csv, "distill/loss_recover");
    assert_eq!(lw.len(), 12);
    let mean2 = |v: &[f64]| (v[0] + v[1]) / 2.0;
    let (first, last) = (mean2(&lw) + mean2(&lr), mean2(&lw[10..]) + mean2(&lr[10..]));
    // Threshold: the loss over the last two iterations is below 75 % of the first two.
    assert!(last < 0.75 * first, "loss {first:.4} -> {last:.4}");

    // The standing pool starts standing (walking teacher); the recovery pool's starts are
    // fallen, crouched or part-way up a stand-up clip (the cpu preset's mix), so fewer of its
    // states are above the threshold.
    let w_share = column(&csv, "select/walk_pool/walk_teacher_share");
    let r_share = column(&csv, "select/recover_pool/walk_teacher_share");
    assert!(
        w_share[0] > 0.9,
        "standing pool labelled by walk: {}",
        w_share[0]
    );
    assert!(
        r_share[0] < 0.8 * w_share[0],
        "recovery pool labelled by walk: {} (standing pool {})",
        r_share[0],
        w_share[0]
    );

    // The gate's mean weights per behavior sum to one.
    for b in ["walk", "recover"] {
        let g0 = column(&csv, &format!("gate/{b}/expert_0"));
        let g1 = column(&csv, &format!("gate/{b}/expert_1"));
        for (a, c) in g0.iter().zip(&g1) {
            assert!(
                !a.is_finite() || (a + c - 1.0).abs() < 1e-4,
                "{b}: {a} + {c}"
            );
        }
    }
    assert!(out.join("checkpoints").exists());

    // Teachers swapped: a clear error naming the run.
    let st = ahc()
        .args(["distill", "--walk", recover.to_str().unwrap()])
        .args(["--recover", walk.to_str().unwrap()])
        .args(["--out", root.join("bad").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("not a walking teacher run"), "{err}");
    assert!(
        !root.join("bad").exists(),
        "nothing written for a refused run"
    );
}

/// The shipped teachers (`policies/`): the recovery teacher's scale moves with the posture
/// (1.0 lying, 0.075 standing), the walker's is 0.25. Distillation takes them, the student
/// acts at 1.0 lying and 0.25 standing in both pools, and over the budget the fallen pool's
/// labels come from the recovery teacher and its loss falls.
#[test]
fn distillation_converts_a_posture_scheduled_teacher() {
    let policies = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies");
    let out = scratch("posture");
    // Budget: 6 iterations x 2 pools x 32 envs x 32 steps = 12,288 labelled states.
    let st = ahc()
        .args(["distill", "--walk"])
        .arg(policies.join("walk-teacher"))
        .arg("--recover")
        .arg(policies.join("recover-teacher"))
        .args(["--out", out.to_str().unwrap(), "--iterations", "6"])
        .args(["--set", "envs_per_behavior=32", "--set", "steps_per_env=32"])
        .args(["--set", "threads=1"])
        .output()
        .unwrap();
    succeeded(&st);
    let cfg: toml::Value =
        toml::from_str(&std::fs::read_to_string(out.join("config.toml")).unwrap()).unwrap();
    for pool in ["walk_env", "recover_env"] {
        let sim = &cfg[pool]["sim"];
        assert_eq!(sim["action_scale"].as_float(), Some(1.0), "{pool}");
        assert_eq!(sim["upright_action_scale"].as_float(), Some(0.25), "{pool}");
        assert_eq!(sim["upright_leg_band"][1].as_float(), Some(1.3), "{pool}");
    }
    // Each pool's randomization is held at the level its teacher trained at last (their
    // checkpoints' curriculum.json: walk 0.4, recover 0.1), not the full ranges.
    for (pool, level) in [("walk_env", 0.4), ("recover_env", 0.1)] {
        let cur = &cfg[pool]["randomization"]["curriculum"];
        assert_eq!(cur["enabled"].as_bool(), Some(true), "{pool}");
        assert_eq!(cur["initial_level"].as_float(), Some(level), "{pool}");
        assert_eq!(cur["step"].as_float(), Some(0.0), "{pool}");
    }
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let share = column(&csv, "select/recover_pool/walk_teacher_share");
    let standing = column(&csv, "select/walk_pool/walk_teacher_share");
    assert!(
        share[0] < 0.8 * standing[0],
        "recovery pool labelled by walk: {} (standing pool {})",
        share[0],
        standing[0]
    );
    // The evaluation's rule is logged beside `stood_share`: a recovered episode stood.
    let stood = column(&csv, "recover_pool/episode/stood_share");
    let recovered = column(&csv, "recover_pool/episode/recovered_share");
    for (s, r) in stood.iter().zip(&recovered) {
        assert_eq!(s.is_nan(), r.is_nan(), "stood {s}, recovered {r}");
        assert!(
            s.is_nan() || (0.0..=*s).contains(r),
            "stood {s}, recovered {r}"
        );
    }
    let lr = column(&csv, "distill/loss_recover");
    assert_eq!(lr.len(), 6);
    // Threshold: the recovery loss of the last two iterations below 75 % of the first two's
    // (seeds 0-2 by hand: 230 -> 89, 362 -> 104, 397 -> 64).
    let (first, last) = (lr[0] + lr[1], lr[4] + lr[5]);
    assert!(last < 0.75 * first, "recovery loss {first:.3} -> {last:.3}");
    // It resumes from its run state (the pools and the label factors).
    let st = ahc()
        .args([
            "distill",
            "--resume",
            out.to_str().unwrap(),
            "--iterations",
            "7",
        ])
        .output()
        .unwrap();
    succeeded(&st);
    assert_eq!(
        column(
            &std::fs::read_to_string(out.join("metrics.csv")).unwrap(),
            "distill/loss_recover"
        )
        .len(),
        7
    );
    // One rule for every stage: a checkpoint without its Adam state is refused by name, not
    // resumed with a fresh optimizer.
    std::fs::remove_file(out.join("checkpoints/ckpt_00000007/optimizer.bpk")).unwrap();
    let st = ahc()
        .args(["distill", "--resume", out.to_str().unwrap()])
        .args(["--iterations", "8"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(!st.status.success(), "resumed without optimizer.bpk");
    assert!(err.contains("ckpt_00000007/optimizer.bpk"), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The bytes of the newest checkpoint's run state (the pools and the label factors) under
/// `run`.
fn run_state(run: &Path) -> Vec<u8> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(run.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path().join("run_state.cbor"))
        .filter(|p| p.exists())
        .collect();
    found.sort();
    std::fs::read(found.last().expect("a checkpoint with a run state")).unwrap()
}

/// DAgger's beta (`teacher_action_share`): envs driven by their teacher follow the teachers'
/// trajectories whatever the student learns, so two students trained at learning rates a
/// hundred times apart leave the pools in the same state at beta 1 and in different states
/// at beta 0; the logged share falls linearly.
#[test]
fn teacher_driven_envs_follow_the_teachers_whatever_the_student() {
    let root = scratch("beta");
    let (walk, recover) = (root.join("walk"), root.join("recover"));
    fixed_scale_teachers(&walk, &recover);
    let distill = |name: &str, share: &str, over: &str, lr: &str| {
        let out = root.join(name);
        let st = ahc()
            .args(["distill", "--walk", walk.to_str().unwrap()])
            .args(["--recover", recover.to_str().unwrap()])
            .args(["--out", out.to_str().unwrap(), "--iterations", "3"])
            .args(["--set", "envs_per_behavior=8", "--set", "steps_per_env=8"])
            .args([
                "--set",
                "threads=1",
                "--set",
                &format!("learning_rate={lr}"),
            ])
            .args(["--set", &format!("teacher_action_share={share}")])
            .args(["--set", &format!("teacher_action_iterations={over}")])
            // 0.2 s recovery episodes (0.05 s unactuated): some end within the budget.
            .args(["--set", "recover_env.recover.episode_length=0.2"])
            .args(["--set", "recover_env.recover.unactuated=0.05"])
            .output()
            .unwrap();
        succeeded(&st);
        out
    };
    let share = |run: &Path| {
        column(
            &std::fs::read_to_string(run.join("metrics.csv")).unwrap(),
            "distill/teacher_action_share",
        )
    };
    // Over 1000 iterations beta stays above 0.99: all 8 envs of each pool teacher-driven.
    let (a, b) = (
        distill("a", "1", "1000", "1e-3"),
        distill("b", "1", "1000", "1e-1"),
    );
    assert_eq!(share(&a), vec![1.0; 3]);
    assert!(
        run_state(&a) == run_state(&b),
        "beta 1: the pools' states depend on the student"
    );
    let (c, d) = (
        distill("c", "0", "0", "1e-3"),
        distill("d", "0", "0", "1e-1"),
    );
    assert_eq!(share(&c), vec![0.0; 3]);
    assert!(
        run_state(&c) != run_state(&d),
        "beta 0: the pools' states do not depend on the student"
    );
    // The recovery evaluation's rule is logged beside `stood_share` once episodes end: a
    // recovered episode stood.
    let csv = std::fs::read_to_string(a.join("metrics.csv")).unwrap();
    let count = column(&csv, "recover_pool/episode/count");
    let stood = column(&csv, "recover_pool/episode/stood_share");
    let recovered = column(&csv, "recover_pool/episode/recovered_share");
    let falls = column(&csv, "recover_pool/episode/falls_after_standing");
    assert!(
        count.iter().any(|c| *c > 0.0),
        "no episode ended: {count:?}"
    );
    for (i, c) in count.iter().enumerate() {
        let (s, r, f) = (stood[i], recovered[i], falls[i]);
        let ok = if *c > 0.0 {
            (0.0..=s).contains(&r) && f >= 0.0
        } else {
            r.is_nan() && f.is_nan()
        };
        assert!(
            ok,
            "iteration {i}: {c} episodes, stood {s}, recovered {r}, falls {f}"
        );
    }
    // Falling linearly over 10 iterations: round(8 x (1 - it / 10)) of 8 envs: 8, 7 (7.2), 6
    // (6.4).
    assert_eq!(
        share(&distill("e", "1", "10", "1e-3")),
        vec![1.0, 0.875, 0.75]
    );
    // A share outside [0, 1] is refused, naming the key.
    let st = ahc()
        .args(["distill", "--walk", walk.to_str().unwrap()])
        .args(["--recover", recover.to_str().unwrap()])
        .args(["--out", root.join("bad").to_str().unwrap()])
        .args(["--set", "teacher_action_share=1.5"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("teacher_action_share"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

//! `ahc finetune` end to end on tiny teachers and a tiny student: the workers as two threads
//! and as two MPI ranks (`mpirun -np 2`) give the same shared-actor parameters after the same
//! updates; the gradient cosine (the paper's Table 2) and per-task columns are logged; a
//! stopped run resumes from its newest checkpoint; then the fine-tuned student exports.

use std::path::{Path, PathBuf};
use std::process::Command;

fn ahc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ahc"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-finetune-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        c,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Two 1-iteration teachers and a 2-iteration student in `root`.
fn student(root: &Path) -> PathBuf {
    for task in ["walk", "recover"] {
        ok(ahc()
            .args([
                "train",
                "--task",
                task,
                "--out",
                root.join(task).to_str().unwrap(),
            ])
            .args(["--iterations", "1", "--set", "num_envs=8"])
            .args(["--set", "ppo.steps_per_env=8", "--set", "threads=1"]));
    }
    let d = root.join("student");
    ok(ahc()
        .args(["distill", "--walk", root.join("walk").to_str().unwrap()])
        .args(["--recover", root.join("recover").to_str().unwrap()])
        .args(["--out", d.to_str().unwrap(), "--iterations", "2"])
        .args(["--set", "envs_per_behavior=8", "--set", "steps_per_env=8"])
        .args(["--set", "threads=1"]));
    d
}

fn finetune_args(from: &Path, out: &Path, iterations: u64) -> Vec<String> {
    [
        "finetune",
        "--from",
        from.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--iterations",
        &iterations.to_string(),
        "--set",
        "envs_per_task=8",
        "--set",
        "ppo.steps_per_env=8",
        "--set",
        "threads=1",
        "--set",
        "checkpoint_every=1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn threads_and_mpi_agree_and_a_killed_run_resumes() {
    let root = scratch("agree");
    let d = student(&root);

    // --list-keys: the keys with the values after --ablation and --set, and no run.
    let keys = ok(ahc()
        .args([
            "finetune",
            "--from",
            d.to_str().unwrap(),
            "--ablation",
            "sc-nopc",
        ])
        .args(["--set", "actor_learning_rate=0.0002", "--list-keys"]));
    let row = |key: &str| {
        keys.lines()
            .find(|l| l.split_whitespace().next() == Some(key))
            .unwrap_or_else(|| panic!("{key} not listed:\n{keys}"))
            .to_string()
    };
    assert!(
        row("actor_learning_rate").contains("0.0002"),
        "{}",
        row("actor_learning_rate")
    );
    assert!(row("critics").contains("\"shared\""), "{}", row("critics"));
    assert!(row("recover_env.recover.episode_length").contains("float"));
    assert!(!keys.contains("gradient cosine"), "it fine-tuned: {keys}");

    // Threads.
    let t = root.join("threads");
    ok(ahc().args(finetune_args(&d, &t, 2)));
    let csv = std::fs::read_to_string(t.join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "pcgrad/cos_before",
        "pcgrad/cos_after",
        "walk/value_loss/walk",
        "walk/episode_return/walk",
        "recover/episode_return/task",
        "recover/value_loss/regularization",
        "walk/terrain/level",
        "recover/terrain/level",
        "perf/exchange_seconds",
        "perf/exchange_wait_seconds",
        "perf/exchange_step_seconds",
        "perf/exchange_move_seconds",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "missing {col}: {header}"
        );
    }
    assert_eq!(csv.lines().count(), 3, "two iterations logged");
    // The walk and recovery gradients are different directions: |cos| < 1.
    let c = header
        .split(',')
        .position(|h| h == "pcgrad/cos_before")
        .unwrap();
    for l in csv.lines().skip(1) {
        let v: f64 = l.split(',').nth(c).unwrap().parse().unwrap();
        assert!(v.abs() < 0.999 && v.is_finite(), "cos {v}");
    }
    // The exchange's parts add up to it, and the main worker's optimizer steps take time.
    let col = |name: &str| header.split(',').position(|h| h == name).unwrap();
    for l in csv.lines().skip(1) {
        let v: Vec<f64> = l
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        let [total, wait, step, moving] = [
            "perf/exchange_seconds",
            "perf/exchange_wait_seconds",
            "perf/exchange_step_seconds",
            "perf/exchange_move_seconds",
        ]
        .map(|c| v[col(c)]);
        assert!(
            wait >= 0.0 && step > 0.0 && moving >= 0.0,
            "{wait} {step} {moving}"
        );
        assert!(
            (wait + step + moving - total).abs() < 1e-6,
            "{wait}+{step}+{moving} != {total}"
        );
    }
    assert!(t.join("workers/rank_1/checkpoints/ckpt_00000002").exists());

    // Two MPI ranks, same seed: the same actor after the same updates.
    let m = root.join("mpi");
    ok(Command::new("mpirun")
        .args(["--allow-run-as-root", "--oversubscribe", "-np", "2"])
        .arg(env!("CARGO_BIN_EXE_ahc"))
        .args(finetune_args(&d, &m, 2)));
    // Compare the exported networks (plain data, deterministic JSON; the safetensors header's
    // key order is not).
    let spec = |run: &Path, name: &str| {
        let b = root.join(name);
        ok(ahc().args([
            "export",
            "--policy",
            run.to_str().unwrap(),
            "--out",
            b.to_str().unwrap(),
        ]));
        std::fs::read(b.join("policy.json")).unwrap()
    };
    assert!(
        spec(&t, "bt") == spec(&m, "bm"),
        "threads and MPI ranks diverged"
    );
    assert!(spec(&t, "bt2") != spec(&d, "bd"), "the actor was updated");
    // Resume: a run stopped after iteration 2 continues to 3 and loses nothing.
    let r = root.join("resume");
    ok(ahc().args(finetune_args(&d, &r, 2)));
    let cfg = std::fs::read_to_string(r.join("config.toml")).unwrap();
    std::fs::write(
        r.join("config.toml"),
        cfg.replace("iterations = 2\n", "iterations = 3\n"),
    )
    .unwrap();
    let out = ok(ahc().args(["finetune", "--resume", r.to_str().unwrap()]));
    assert!(out.contains("3 iterations"), "{out}");
    let rows: Vec<u64> = std::fs::read_to_string(r.join("metrics.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(rows, [0, 1, 2]);
    // The resumed iteration left a complete checkpoint for the actor and both workers.
    for d in ["", "workers/rank_0/", "workers/rank_1/"] {
        assert!(
            r.join(format!("{d}checkpoints/ckpt_00000003/COMPLETE"))
                .exists(),
            "{d}ckpt 3"
        );
    }

    // Deployment path on the fine-tuned student: export the bundle and the ONNX file.
    let b = root.join("bundle");
    let onnx = root.join("policy.onnx");
    ok(ahc()
        .args([
            "export",
            "--policy",
            r.to_str().unwrap(),
            "--out",
            b.to_str().unwrap(),
        ])
        .args(["--onnx", onnx.to_str().unwrap()]));
    for f in ["policy.onnx", "policy.json", "deploy.json"] {
        assert!(b.join(f).exists(), "{f}");
    }
    assert!(std::fs::metadata(&onnx).unwrap().len() > 10_000);
    // A teacher is not deployable: clear error.
    let o = ahc()
        .args(["export", "--policy", root.join("walk").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a distillation or fine-tuning run"));
}

#[test]
fn unknown_ablation_is_an_error() {
    let o = ahc()
        .args(["finetune", "--from", "/nonexistent", "--ablation", "xx"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("/nonexistent") || e.contains("--ablation = xx"),
        "{e}"
    );
}

//! Same seed, same run (issue 17): each stage run twice with one seed writes byte-identical
//! checkpoints (weights, optimizer states, normalizers) and metrics (timing columns aside); a
//! second seed gives other weights (teachers, distillation, fine-tuning); one simulation thread gives the same run as two. Stages: walk and recover teachers (2 iterations, AMP on),
//! distillation from those teachers, fine-tuning from that student (threads). A teacher run
//! a distillation or a fine-tuning killed after a checkpoint and resumed writes what the
//! uninterrupted run writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn ahc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ahc"))
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(c: &mut Command) {
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        c,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every file under `dir/checkpoints`, by relative path.
fn checkpoint_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, &dir.join("checkpoints"), &mut out);
    assert!(
        out.keys().any(|k| k.ends_with(".safetensors")),
        "{}: no weights",
        dir.display()
    );
    out
}

/// metrics.csv without the columns that measure wall time.
fn metrics_without_timing(dir: &Path) -> Vec<Vec<String>> {
    let csv = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !header[i].contains("perf/") && !header[i].contains("seconds"))
        .collect();
    let mut rows = vec![keep.iter().map(|&i| header[i].to_string()).collect()];
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        rows.push(keep.iter().map(|&i| cells[i].to_string()).collect());
    }
    assert!(rows.len() > 1, "{}: no metrics rows", dir.display());
    rows
}

fn assert_same_run(a: &Path, b: &Path) {
    let (fa, fb) = (checkpoint_files(a), checkpoint_files(b));
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "same checkpoint files"
    );
    for (name, bytes) in &fa {
        assert!(
            *bytes == fb[name],
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(metrics_without_timing(a), metrics_without_timing(b));
}

fn teacher(task: &str, out: &Path, seed: u64, threads: usize) {
    ok(ahc()
        .args(["train", "--task", task, "--out", out.to_str().unwrap()])
        .args(["--iterations", "2", "--set", "num_envs=8"])
        .args(["--set", "ppo.steps_per_env=8", "--set", "amp.enabled=true"])
        .args(["--set", &format!("threads={threads}")])
        .args(["--set", &format!("seed={seed}")]));
}

#[test]
fn each_stage_twice_with_one_seed_is_byte_identical() {
    let root = scratch("reproducible");
    let d = |n: &str| root.join(n);
    for task in ["walk", "recover"] {
        teacher(task, &d(&format!("{task}-a")), 0, 2);
        teacher(task, &d(&format!("{task}-b")), 0, 2);
        assert_same_run(&d(&format!("{task}-a")), &d(&format!("{task}-b")));
    }
    // Another seed: other initial weights, so other trained weights.
    // One simulation thread instead of two: the same run (the envs step independently and the
    // networks' arithmetic does not depend on the simulation threads).
    teacher("walk", &d("walk-1thread"), 0, 1);
    assert_same_run(&d("walk-a"), &d("walk-1thread"));
    teacher("walk", &d("walk-seed1"), 1, 2);
    let w0 = checkpoint_files(&d("walk-a"));
    let w1 = checkpoint_files(&d("walk-seed1"));
    let key = "checkpoints/ckpt_00000002/model.safetensors";
    assert!(w0[key] != w1[key], "seeds 0 and 1 trained the same weights");

    for (s, seed) in [("a", 0), ("b", 0), ("seed1", 1)] {
        ok(ahc()
            .args(["distill", "--walk", d("walk-a").to_str().unwrap()])
            .args(["--recover", d("recover-a").to_str().unwrap()])
            .args(["--out", d(&format!("student-{s}")).to_str().unwrap()])
            .args(["--iterations", "2", "--set", "envs_per_behavior=8"])
            .args(["--set", "steps_per_env=8", "--set", "threads=2"])
            .args(["--set", &format!("seed={seed}")]));
    }
    assert_same_run(&d("student-a"), &d("student-b"));
    let differs = |a: &str, b: &str, file: &str| {
        let (fa, fb) = (checkpoint_files(&d(a)), checkpoint_files(&d(b)));
        let key = fa
            .keys()
            .find(|k| k.ends_with(file))
            .expect("weights")
            .clone();
        assert!(
            fa[&key] != fb[&key],
            "{a} and {b} (seeds 0 and 1) trained the same {key}"
        );
    };
    differs("student-a", "student-seed1", ".safetensors");

    for (s, seed) in [("a", 0), ("b", 0), ("seed1", 1)] {
        ok(ahc()
            .args(["finetune", "--from", d("student-a").to_str().unwrap()])
            .args(["--out", d(&format!("ahc-{s}")).to_str().unwrap()])
            .args(["--iterations", "2", "--set", "envs_per_task=8"])
            .args(["--set", "ppo.steps_per_env=8", "--set", "threads=1"])
            .args(["--set", &format!("seed={seed}")]));
    }
    assert_same_run(&d("ahc-a"), &d("ahc-b"));
    differs("ahc-a", "ahc-seed1", ".safetensors");
    let _ = std::fs::remove_dir_all(&root);
}

/// A teacher run of `iterations` with a checkpoint every 2, short episodes (resets inside the
/// window), AMP and every curriculum of the cpu preset on.
fn teacher_segment(task: &str, out: &Path, iterations: u64) {
    ok(ahc()
        .args(["train", "--task", task, "--out", out.to_str().unwrap()])
        .args(["--iterations", &iterations.to_string()])
        .args(["--set", "num_envs=8", "--set", "ppo.steps_per_env=8"])
        .args(["--set", "checkpoint_every=2", "--set", "amp.enabled=true"])
        .args(["--set", "env.walk.episode_length=0.3"])
        .args(["--set", "env.recover.episode_length=0.3"])
        .args(["--set", "env.recover.unactuated=0.1"]));
}

#[test]
fn a_killed_run_resumed_is_the_uninterrupted_run() {
    let root = scratch("resume");
    for task in ["walk", "recover"] {
        let (a, b) = (
            root.join(format!("{task}-a")),
            root.join(format!("{task}-b")),
        );
        teacher_segment(task, &a, 4);
        // B stops after its checkpoint at 2 and has logged part of iteration 2 when killed.
        teacher_segment(task, &b, 2);
        let csv = b.join("metrics.csv");
        let mut text = std::fs::read_to_string(&csv).unwrap();
        text.push_str("2,0.5,0.5\n");
        std::fs::write(&csv, text).unwrap();
        ok(ahc()
            .args(["train", "--task", task, "--resume", b.to_str().unwrap()])
            .args(["--iterations", "4"]));
        assert_same_run(&a, &b);
        assert!(
            checkpoint_files(&b)
                .keys()
                .any(|k| k.ends_with("ckpt_00000004/run_state.cbor")),
            "the env state is saved with each checkpoint"
        );
    }
    // Distillation from those teachers: the same, with both pools' env states.
    let distill = |out: &Path, iterations: &str| {
        ok(ahc()
            .args(["distill", "--walk", root.join("walk-a").to_str().unwrap()])
            .args(["--recover", root.join("recover-a").to_str().unwrap()])
            .args(["--out", out.to_str().unwrap(), "--iterations", iterations])
            .args(["--set", "envs_per_behavior=8", "--set", "steps_per_env=8"])
            .args(["--set", "checkpoint_every=2"])
            .args(["--set", "walk_env.walk.episode_length=0.3"])
            .args(["--set", "recover_env.recover.episode_length=0.3"]));
    };
    let (a, b) = (root.join("student-a"), root.join("student-b"));
    distill(&a, "4");
    distill(&b, "2");
    ok(ahc()
        .args(["distill", "--resume", b.to_str().unwrap()])
        .args(["--iterations", "4"]));
    assert_same_run(&a, &b);
    // Fine-tuning from that student (two task workers on threads), each worker with its env.
    let finetune = |out: &Path, iterations: &str| {
        ok(ahc()
            .args([
                "finetune",
                "--from",
                root.join("student-a").to_str().unwrap(),
            ])
            .args(["--out", out.to_str().unwrap(), "--iterations", iterations])
            .args(["--set", "envs_per_task=8", "--set", "ppo.steps_per_env=8"])
            .args(["--set", "checkpoint_every=2", "--set", "threads=1"])
            .args(["--set", "walk_env.walk.episode_length=0.3"])
            .args(["--set", "recover_env.recover.episode_length=0.3"]));
    };
    let (a, b) = (root.join("ahc-a"), root.join("ahc-b"));
    finetune(&a, "4");
    finetune(&b, "2");
    ok(ahc()
        .args(["finetune", "--resume", b.to_str().unwrap()])
        .args(["--iterations", "4"]));
    assert_same_run(&a, &b);
    // Only --iterations may change on resume.
    let o = ahc()
        .args(["train", "--task", "walk", "--resume"])
        .arg(root.join("walk-b"))
        .args(["--set", "num_envs=16"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("keeps its own config.toml"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

//! `ahc train` end to end on the real simulator: the run directory, metrics and checkpoints; a
//! SIGKILL mid-run loses at most one checkpoint interval and `--resume` continues; a corrupt
//! checkpoint is a clear error.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn ahc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ahc"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-train-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A tiny run: 8 envs x 8 steps per iteration, small networks.
fn small(task: &str, out: &Path, iterations: u64) -> Command {
    let mut c = ahc();
    c.args([
        "train",
        "--task",
        task,
        "--out",
        out.to_str().unwrap(),
        "--iterations",
        &iterations.to_string(),
    ])
    .args([
        "--set",
        "num_envs=8",
        "--set",
        "ppo.steps_per_env=8",
        "--set",
        "checkpoint_every=1",
        "--set",
        "threads=1",
    ]);
    c
}

fn metric_rows(run: &Path) -> usize {
    std::fs::read_to_string(run.join("metrics.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn a_short_run_writes_its_directory() {
    let out = scratch("short");
    let o = small("recover", &out, 2).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["config.toml", "meta.json", "metrics.csv"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["seed"], 0);
    assert_eq!(metric_rows(&out), 2);
    let header = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    for col in [
        "reward/task",
        "value_loss/post_task",
        "ppo/kl",
        "perf/steps_per_second",
    ] {
        assert!(header.lines().next().unwrap().contains(col), "{col}");
    }
    assert!(
        out.join("checkpoints/ckpt_00000002/model.safetensors")
            .is_file()
    );
    assert!(std::fs::read_dir(out.join("tb")).unwrap().count() >= 1);
    // The same directory again without --resume is refused, nothing overwritten.
    let o = small("recover", &out, 2).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--resume"));
}

/// `ppo.learning_rate_schedule` through the runner and across a resume: a fixed 3e-4 until
/// the pair's iteration, the pair's rate from it on, in the logged per-iteration mean rate.
#[test]
fn a_rate_schedule_steps_the_logged_rate_across_a_resume() {
    let out = scratch("schedule");
    let o = small("recover", &out, 2)
        .args([
            "--set",
            "ppo.adaptive_lr=false",
            "--set",
            "ppo.learning_rate=3e-4",
        ])
        .args(["--set", "ppo.learning_rate_schedule=[[2, 5e-5]]"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = ahc()
        .args([
            "train",
            "--task",
            "recover",
            "--resume",
            out.to_str().unwrap(),
        ])
        .args(["--iterations", "4"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let rates = common::column(&text, "ppo/learning_rate");
    let want = [3e-4, 3e-4, 5e-5, 5e-5];
    assert_eq!(rates.len(), 4);
    assert!(
        rates.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{rates:?}"
    );
}

#[test]
fn sigkill_then_resume_loses_at_most_one_interval() {
    let out = scratch("kill");
    let mut child = small("walk", &out, 30)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = |n: u64| out.join(format!("checkpoints/ckpt_{n:08}/COMPLETE"));
    let start = Instant::now();
    while !ckpt(2).exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no second checkpoint within 120 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let latest = (1..=30).rev().find(|n| ckpt(*n).exists()).unwrap();
    assert!(
        latest < 30,
        "killed before the end (latest checkpoint {latest})"
    );
    let rows = metric_rows(&out) as u64;
    assert!(
        rows <= latest + 1,
        "at most one iteration past the newest checkpoint: {rows} rows, checkpoint {latest}"
    );
    let o = ahc()
        .args(["train", "--task", "walk", "--resume", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains(&format!("at iteration {latest}")), "{err}");
    assert!(ckpt(30).exists());
    // The CSV's last row is the last iteration.
    let text = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(
        text.lines().last().unwrap().starts_with("29,"),
        "{}",
        text.lines().last().unwrap()
    );
}

#[test]
fn corrupt_checkpoint_is_a_clear_error() {
    let out = scratch("corrupt");
    assert!(small("walk", &out, 1).status().unwrap().success());
    // Pretend the run was longer, then break its checkpoint.
    let cfg = out.join("config.toml");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("iterations = 1\n", "iterations = 3\n");
    std::fs::write(&cfg, text).unwrap();
    let weights = out.join("checkpoints/ckpt_00000001/model.safetensors");
    std::fs::write(&weights, b"not a safetensors file").unwrap();
    let o = ahc()
        .args(["train", "--task", "walk", "--resume", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("model.safetensors"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&weights).unwrap(),
        b"not a safetensors file",
        "nothing overwritten"
    );
}

#[test]
fn amp_trains_from_a_directory_of_lafan_csvs() {
    use ahc_motion::{LAFAN_FPS, default_library, write_csv};
    let root = scratch("motions");
    let dir = root.join("motions");
    std::fs::create_dir_all(&dir).unwrap();
    // Two walking clips written as LAFAN1-style CSVs, one 0.05 rad past the left knee's upper
    // limit in one frame (retargeted data overshoots like this): clamped and counted.
    let lib = default_library(LAFAN_FPS);
    let walks: Vec<_> = lib.iter().filter(|c| c.name.starts_with("walk")).collect();
    let mut over = walks[1].clone();
    over.joints[3][3] = 2.8798 + 0.05; // left knee (paper order 3)
    write_csv(walks[0], dir.join("walk1_subject1.csv")).unwrap();
    write_csv(&over, dir.join("walk2_subject1.csv")).unwrap();
    let run = |out: &Path| {
        small("walk", out, 2)
            .args(["--motions", dir.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let out = root.join("run");
    let o = run(&out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("2 clips") && err.contains("1 joint values clamped"),
        "{err}"
    );
    let cfg = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(cfg.contains("motions = ") && cfg.contains("walk"), "{cfg}");
    let m = ahc_run::metrics::read_csv(&out.join("metrics.csv")).unwrap();
    assert!(m["amp/d_reference"].iter().all(|v| v.is_finite()));
    assert!(
        m["amp/style_reward"].iter().any(|v| *v > 0.0),
        "AMP did not score"
    );

    // A clip shorter than one AMP window (2 frames at 30 fps) is an error naming it.
    let mut short = walks[0].clone();
    short.name = "walk3_short".into();
    short.joints.truncate(2);
    short.root_pos.truncate(2);
    short.root_quat_xyzw.truncate(2);
    write_csv(&short, dir.join("walk3_short.csv")).unwrap();
    let o = run(&root.join("run-short"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a 2-frame clip was accepted");
    assert!(
        err.contains("walk3_short") && err.contains("AMP window"),
        "{err}"
    );
    std::fs::remove_file(dir.join("walk3_short.csv")).unwrap();

    // A value far outside its range is a layout error, not clamped.
    let mut bad = walks[0].clone();
    bad.joints[5][3] = 2.8798 + 1.0; // left knee, 1 rad past its limit
    write_csv(&bad, dir.join("walk4_bad.csv")).unwrap();
    let o = run(&root.join("run-bad"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("walk4_bad.csv: frame 5"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

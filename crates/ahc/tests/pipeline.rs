//! `ahc pipeline` end to end on tiny stages: the four stage directories with `STAGE_DONE`; the
//! process aborted in the fine-tuning stage at a fixed point (`AHC_ABORT_AFTER_ROW`: right
//! after an iteration's metrics row, before its checkpoint: no unwinding, as under SIGKILL),
//! then the same command again: finished stages are skipped untouched, the killed stage
//! resumes from its newest checkpoint (the one iteration past it logged again) and completes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-pipeline-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const FINETUNE_ITERATIONS: u64 = 8;

/// 8 envs x 8 steps per iteration everywhere, a checkpoint every iteration.
fn pipeline(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ahc"));
    c.args(["pipeline", "--out", out.to_str().unwrap()]);
    for stage in ["--walk", "--recover"] {
        for s in [
            "iterations=2",
            "num_envs=8",
            "ppo.steps_per_env=8",
            "threads=1",
            "checkpoint_every=1",
        ] {
            c.args([stage, s]);
        }
    }
    for s in [
        "iterations=2",
        "envs_per_behavior=8",
        "steps_per_env=8",
        "threads=1",
        "checkpoint_every=1",
    ] {
        c.args(["--distill", s]);
    }
    let it = format!("iterations={FINETUNE_ITERATIONS}");
    for s in [
        it.as_str(),
        "envs_per_task=8",
        "ppo.steps_per_env=8",
        "threads=1",
        "checkpoint_every=1",
    ] {
        c.args(["--finetune", s]);
    }
    c
}

fn rows(run: &Path) -> u64 {
    std::fs::read_to_string(run.join("metrics.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1) as u64)
}

/// The fine-tuning iteration whose row is the last one written before the abort (the
/// teacher and student stages run 2 iterations, rows 0 and 1, so only fine-tuning reaches it).
const ABORT_AFTER: u64 = 4;

#[test]
fn killed_pipeline_resumes_where_it_stopped() {
    let out = scratch("kill");
    let ft = out.join("ahc");
    let ckpt = |n: u64| ft.join(format!("checkpoints/ckpt_{n:08}/COMPLETE"));
    let o = pipeline(&out)
        .env("AHC_ABORT_AFTER_ROW", ABORT_AFTER.to_string())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the pipeline was not aborted: {err}");
    assert!(err.contains("aborting after this row"), "{err}");
    for s in ["teacher-walk", "teacher-recover", "student"] {
        assert!(out.join(s).join("STAGE_DONE").is_file(), "{s} finished");
    }
    assert!(!ft.join("STAGE_DONE").exists(), "killed during fine-tuning");
    // Checkpoint n holds n iterations: the abort after row 4 left checkpoints 1..=4.
    let latest = (1..=FINETUNE_ITERATIONS)
        .rev()
        .find(|n| ckpt(*n).exists())
        .unwrap();
    assert_eq!(
        latest, ABORT_AFTER,
        "the newest checkpoint before the aborted iteration's"
    );
    assert_eq!(
        rows(&ft),
        ABORT_AFTER + 1,
        "rows 0..=4: one past the checkpoint"
    );
    let teacher_csv = std::fs::read(out.join("teacher-walk/metrics.csv")).unwrap();
    let student_rows = rows(&out.join("student"));

    // The same command again.
    let o = pipeline(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for s in ["teacher-walk", "teacher-recover", "student"] {
        assert!(
            err.contains(&format!("{s} done before")),
            "{s} skipped: {err}"
        );
    }
    assert!(
        err.contains(&format!("at iteration {latest}")),
        "resumed from checkpoint {latest}: {err}"
    );
    assert!(ft.join("STAGE_DONE").is_file());
    assert_eq!(
        std::fs::read(out.join("teacher-walk/metrics.csv")).unwrap(),
        teacher_csv,
        "a finished stage is not touched"
    );
    assert_eq!(rows(&out.join("student")), student_rows);
    // Every iteration logged once, in order, ending at the last one.
    let text = std::fs::read_to_string(ft.join("metrics.csv")).unwrap();
    let its: Vec<u64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(its, (0..FINETUNE_ITERATIONS).collect::<Vec<_>>(), "{text}");

    // A third time: everything is done, nothing runs.
    let o = pipeline(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("done before").count(), 4, "{err}");
}

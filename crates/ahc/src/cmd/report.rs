//! `ahc report RUN... [--out DIR] [--no-rollout]`: per run, PNG charts and a Markdown summary
//! of its metrics (`ahc_report::run_report`) in RUN/report; for a policy that gets up (a
//! recovery teacher, a student, a fine-tuned policy) also one recovery trial on the plane with
//! the hip and knee joint accelerations (the paper's joint-acceleration figure,
//! `joint_acceleration.png` and `.csv`). With several fine-tuning runs (the ablations), prints
//! the paper's Table 2 over all of them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ahc_terrain::{EvalTask, TerrainKind};
use anyhow::{Result, anyhow};

#[derive(clap::Args)]
pub struct Args {
    /// Run directories (each holding metrics.csv).
    #[arg(required = true, num_args = 1..)]
    runs: Vec<PathBuf>,
    /// Where to write the charts and report.md (default RUN/report; one run only).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Skip the recovery trial (charts from the logs only).
    #[arg(long)]
    no_rollout: bool,
}

/// Seconds of the joint-acceleration trial.
const TRIAL_SECONDS: f64 = 8.0;

/// Writes the report of `run` into `out`; returns the files written and the run's Table 2
/// row (fine-tuning runs).
pub fn write_report(
    run: &Path,
    out: &Path,
    rollout: bool,
) -> Result<(Vec<PathBuf>, Option<ahc_report::table2::Row>)> {
    let w = ahc_report::run_report::write(run, out)?;
    let mut files = w.charts.clone();
    if rollout && run.join("checkpoints").is_dir() {
        let mut player = super::play::load_player(run)?;
        let task = player.task;
        if task == EvalTask::Recovery {
            let played = super::play::play(
                player.policy.as_mut(),
                &super::play::PlayOptions {
                    task,
                    kind: TerrainKind::Flat,
                    seconds: TRIAL_SECONDS,
                    seed: 0,
                    video: None,
                    view: false,
                    hold: None,
                    size: (0, 0),
                    fps: 0.0,
                    randomization: super::eval::RandomizationArg::Table,
                    sim: &player.sim,
                },
            )?;
            let png = out.join("joint_acceleration.png");
            let csv = super::play::write_accel(
                &played,
                "Recovery on the plane: hip and knee joint accelerations",
                &png,
            )?;
            let mut md = std::fs::read_to_string(&w.markdown)
                .map_err(|e| anyhow!("{}: {e}", w.markdown.display()))?;
            let _ = writeln!(
                md,
                "\n## Joint accelerations during a recovery trial\n\nOne trial of the Table 1 recovery protocol on the plane ({:.1} s, outcome: {}); data in `joint_acceleration.csv`.\n\n![joint_acceleration.png](joint_acceleration.png)",
                played.seconds, played.outcome
            );
            ahc_atomic::replace(&w.markdown, md.as_bytes())?;
            files.extend([png, csv]);
        }
    }
    files.push(w.markdown);
    Ok((files, w.table2))
}

pub fn run(a: Args) -> Result<()> {
    if a.out.is_some() && a.runs.len() > 1 {
        return Err(anyhow!("--out works with one run only"));
    }
    let mut rows = Vec::new();
    for run in &a.runs {
        let out = a.out.clone().unwrap_or_else(|| run.join("report"));
        let (files, row) = write_report(run, &out, !a.no_rollout)?;
        for f in files {
            println!("{}", f.display());
        }
        rows.extend(row);
    }
    if rows.len() > 1 {
        println!("\n{}", ahc_report::table2::markdown(&rows));
    }
    Ok(())
}

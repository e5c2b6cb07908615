//! `ahc pipeline [--preset cpu|paper] [--out DIR]`: the paper's training pipeline in one run
//! tree, each stage a run directory of its own:
//!
//! ```text
//! DIR/teacher-walk     ahc train --task walk       (stage 1)
//! DIR/teacher-recover  ahc train --task recover    (stage 1)
//! DIR/student          ahc distill                 (stage 2a, from both teachers)
//! DIR/ahc              ahc finetune                (stage 2b, from the student)
//! ```
//!
//! Stages are resumable: a stage that finished holds `STAGE_DONE` and is skipped; a started one
//! (its `meta.json` exists) continues from its newest checkpoint with its own `config.toml`; a
//! missing one starts from the preset and the `--walk`, `--recover`, `--distill` and
//! `--finetune` overrides. Run the same command again after a crash or a kill and it goes on.
//! `ahc demo` runs the same stages under wall-clock budgets.

use std::path::{Path, PathBuf};

use ahc_env::TaskKind;
use ahc_train::distill::distill;
use ahc_train::distill_config::DistillConfig;
use ahc_train::finetune::finetune;
use ahc_train::finetune_config::FinetuneConfig;
use ahc_train::overrides::apply_overrides;
use ahc_train::run_setup::read_config;
use ahc_train::teacher_run::{Preset, TrainConfig, train_until};
use anyhow::{Result, anyhow};

use super::train::PresetArg;

#[derive(clap::Args)]
pub struct Args {
    /// Starting values of every stage.
    #[arg(long, value_enum, default_value = "cpu")]
    preset: PresetArg,
    /// The run tree (created, or continued if it exists).
    #[arg(long, default_value = "runs/pipeline")]
    out: PathBuf,
    /// Overrides of the walking teacher's config (KEY=VALUE, as `ahc train --set`).
    #[arg(long = "walk", value_name = "KEY=VALUE")]
    walk: Vec<String>,
    /// Overrides of the recovery teacher's config.
    #[arg(long = "recover", value_name = "KEY=VALUE")]
    recover: Vec<String>,
    /// Overrides of the distillation config.
    #[arg(long = "distill", value_name = "KEY=VALUE")]
    distill: Vec<String>,
    /// Overrides of the fine-tuning config.
    #[arg(long = "finetune", value_name = "KEY=VALUE")]
    finetune: Vec<String>,
}

/// Stage directory names inside the tree, in pipeline order.
pub const STAGES: [&str; 4] = ["teacher-walk", "teacher-recover", "student", "ahc"];

/// The file that marks a finished stage.
pub const DONE: &str = "STAGE_DONE";

/// What to run: the preset, each stage's overrides and optional wall-clock budgets.
pub struct Plan {
    pub root: PathBuf,
    pub preset: Preset,
    /// Overrides per stage, in [`STAGES`] order.
    pub sets: [Vec<String>; 4],
    /// Wall-clock budget per stage [s]; a stage stopped by its budget is not marked done.
    pub budgets: [Option<f64>; 4],
    pub command: Vec<String>,
}

/// The stage directories of a tree.
pub struct Tree {
    pub walk: PathBuf,
    pub recover: PathBuf,
    pub student: PathBuf,
    pub ahc: PathBuf,
}

impl Tree {
    pub fn new(root: &Path) -> Self {
        let d = |i: usize| root.join(STAGES[i]);
        Self {
            walk: d(0),
            recover: d(1),
            student: d(2),
            ahc: d(3),
        }
    }
}

/// How a stage ended.
#[derive(Debug, PartialEq)]
pub enum StageEnd {
    /// Already done before this call.
    Skipped,
    /// Reached its configured iterations now.
    Finished,
    /// Stopped by its wall-clock budget (resumable).
    Stopped,
}

/// The config of the stage in `dir`: the run's own when it was started, else `fresh()`.
fn stage_config<C: serde::de::DeserializeOwned>(
    dir: &Path,
    fresh: impl FnOnce() -> Result<C>,
) -> Result<(C, bool)> {
    if dir.join("meta.json").is_file() {
        Ok((read_config(dir)?, true))
    } else {
        Ok((fresh()?, false))
    }
}

/// Runs one stage unless it is done; `go(resume)` returns (iterations done, configured).
fn stage(
    name: &str,
    dir: &Path,
    budget: Option<f64>,
    go: impl FnOnce() -> Result<(u64, u64, bool)>,
) -> Result<StageEnd> {
    if dir.join(DONE).is_file() {
        eprintln!(
            "== pipeline: {name} done before ({}), skipped ==",
            dir.display()
        );
        return Ok(StageEnd::Skipped);
    }
    let budget_text = budget.map_or(String::new(), |s| format!(", {:.1} min budget", s / 60.0));
    eprintln!("\n== pipeline: {name} -> {}{budget_text} ==", dir.display());
    let (done, target, resumed) = go()?;
    if resumed {
        eprintln!("({name} continued from its own config.toml)");
    }
    if done >= target {
        let marker = format!("{{\"iterations\": {done}}}\n");
        ahc_atomic::write(&dir.join(DONE), marker.as_bytes())?;
        Ok(StageEnd::Finished)
    } else {
        Ok(StageEnd::Stopped)
    }
}

fn teacher(plan: &Plan, i: usize, task: TaskKind, dir: &Path) -> Result<StageEnd> {
    stage(STAGES[i], dir, plan.budgets[i], || {
        let (cfg, resume) = stage_config(dir, || {
            apply_overrides(&TrainConfig::preset(task, plan.preset), &plan.sets[i])
                .map_err(|e| anyhow!("{} overrides: {e}", STAGES[i]))
        })?;
        let target = cfg.iterations;
        let s = train_until(cfg, dir, resume, plan.command.clone(), plan.budgets[i])
            .map_err(|e| anyhow!("{}: {e}", STAGES[i]))?;
        Ok((s.iterations_done, target, resume))
    })
}

/// Runs the stages of `plan` in order; returns the tree and how each stage ended.
pub fn run_plan(plan: &Plan) -> Result<(Tree, Vec<StageEnd>)> {
    run_stages(plan, STAGES.len())
}

/// Runs the first `n` stages of `plan` (teachers, then distillation, then fine-tuning).
pub fn run_stages(plan: &Plan, n: usize) -> Result<(Tree, Vec<StageEnd>)> {
    let t = Tree::new(&plan.root);
    let mut ends = Vec::new();
    if n > 0 {
        ends.push(teacher(plan, 0, TaskKind::Walk, &t.walk)?);
    }
    if n > 1 {
        ends.push(teacher(plan, 1, TaskKind::Recover, &t.recover)?);
    }
    if n > 2 {
        ends.push(stage(STAGES[2], &t.student, plan.budgets[2], || {
            let (cfg, resume) = stage_config(&t.student, || {
                let base = DistillConfig::preset(plan.preset, &t.walk, &t.recover)?;
                apply_overrides(&base, &plan.sets[2]).map_err(|e| anyhow!("distill overrides: {e}"))
            })?;
            let target = cfg.iterations;
            let s = distill(
                cfg,
                &t.student,
                resume,
                plan.command.clone(),
                plan.budgets[2],
            )
            .map_err(|e| anyhow!("distillation: {e}"))?;
            Ok((s.iterations_done, target, resume))
        })?);
    }
    if n > 3 {
        ends.push(stage(STAGES[3], &t.ahc, plan.budgets[3], || {
            let (cfg, resume) = stage_config(&t.ahc, || {
                let base = FinetuneConfig::preset(plan.preset, &t.student)?;
                apply_overrides(&base, &plan.sets[3])
                    .map_err(|e| anyhow!("finetune overrides: {e}"))
            })?;
            let target = cfg.iterations;
            let s = finetune(cfg, &t.ahc, resume, plan.command.clone(), plan.budgets[3])
                .map_err(|e| anyhow!("fine-tuning: {e}"))?
                .ok_or_else(|| anyhow!("fine-tuning: this process is not the main worker"))?;
            Ok((s.iterations_done, target, resume))
        })?);
    }
    Ok((t, ends))
}

pub fn run(a: Args) -> Result<()> {
    if ahc_exchange::launched_under_mpi() {
        return Err(anyhow!(
            "ahc pipeline runs its workers as threads; for MPI run the stages one by one (mpirun ... ahc finetune)"
        ));
    }
    let plan = Plan {
        root: a.out.clone(),
        preset: a.preset.into(),
        sets: [a.walk, a.recover, a.distill, a.finetune],
        budgets: [None; 4],
        command: std::env::args().collect(),
    };
    let (tree, ends) = run_plan(&plan)?;
    for (name, end) in STAGES.iter().zip(&ends) {
        println!("{name}: {end:?}");
    }
    println!(
        "pipeline done: fine-tuned policy in {}; next: ahc eval --policy {} --compare {} {} {}",
        tree.ahc.display(),
        tree.ahc.display(),
        tree.student.display(),
        tree.walk.display(),
        tree.recover.display()
    );
    Ok(())
}

//! `ahc demo [--minutes M]`: the whole pipeline on the `cpu` preset within a wall-clock budget
//! (default 20 minutes on 2 cores): walking and recovery teachers, distillation, fine-tuning,
//! the Table 1 evaluation of the result, and a report (`runs/demo/README.md`, charts per stage).
//!
//! The budget is split 30 / 30 / 15 / 15 % over the four training stages; the evaluation runs
//! on few envs. What such a budget reaches is stated in the report: the paper trains each stage
//! on ~1e9 steps, this runs ~1e5-1e6.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ahc_env::TaskKind;
use ahc_eval::{EvalConfig, compare_markdown};
use ahc_train::distill::distill;
use ahc_train::distill_config::DistillConfig;
use ahc_train::finetune::finetune;
use ahc_train::finetune_config::FinetuneConfig;
use ahc_train::teacher_run::{Preset, TrainConfig, apply_overrides, train_until};
use anyhow::{Result, anyhow};

#[derive(clap::Args)]
pub struct Args {
    /// Wall-clock budget of the four training stages [min].
    #[arg(long, default_value_t = 20.0)]
    minutes: f64,
    /// Output folder (a fresh run tree; an existing one is replaced only with --force).
    #[arg(long, default_value = "runs/demo")]
    out: PathBuf,
    /// Replace an existing output folder.
    #[arg(long)]
    force: bool,
    /// Envs per patch in the evaluation.
    #[arg(long, default_value_t = 8)]
    eval_envs: usize,
}

fn stage(name: &str, minutes: f64) {
    eprintln!("\n== ahc demo: {name} ({minutes:.1} min) ==");
}

fn report(run: &Path) -> Result<()> {
    ahc_report::run_report::write(run, &run.join("report"))?;
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if a.out.exists() {
        if !a.force {
            return Err(anyhow!(
                "{} exists: pass --force to replace it, or --out another folder",
                a.out.display()
            ));
        }
        std::fs::remove_dir_all(&a.out).map_err(|e| anyhow!("{}: {e}", a.out.display()))?;
    }
    let t0 = std::time::Instant::now();
    let cmd: Vec<String> = std::env::args().collect();
    let budget = |share: f64| a.minutes * share * 60.0;
    let small = |task| -> Result<TrainConfig> {
        // Smaller batches than the cpu preset so even a 2-minute demo gets several iterations.
        apply_overrides(
            &TrainConfig::preset(task, Preset::Cpu),
            &["iterations=100000".into(), "checkpoint_every=5".into()],
        )
        .map_err(|e| anyhow!(e))
    };
    let (walk, recover) = (a.out.join("teacher-walk"), a.out.join("teacher-recover"));
    stage("walking teacher", a.minutes * 0.3);
    train_until(
        small(TaskKind::Walk)?,
        &walk,
        false,
        cmd.clone(),
        Some(budget(0.3)),
    )
    .map_err(|e| anyhow!(e))?;
    report(&walk)?;
    stage("recovery teacher", a.minutes * 0.3);
    train_until(
        small(TaskKind::Recover)?,
        &recover,
        false,
        cmd.clone(),
        Some(budget(0.3)),
    )
    .map_err(|e| anyhow!(e))?;
    report(&recover)?;

    stage("distillation", a.minutes * 0.15);
    let student = a.out.join("student");
    let mut d = DistillConfig::preset(Preset::Cpu, &walk, &recover).map_err(|e| anyhow!(e))?;
    d.iterations = 100_000;
    d.checkpoint_every = 5;
    distill(d, &student, false, cmd.clone(), Some(budget(0.15))).map_err(|e| anyhow!(e))?;
    report(&student)?;

    stage("fine-tuning", a.minutes * 0.15);
    let ahc_run = a.out.join("ahc");
    let mut f = FinetuneConfig::preset(Preset::Cpu, &student).map_err(|e| anyhow!(e))?;
    f.iterations = 100_000;
    f.checkpoint_every = 5;
    f.envs_per_task = 32;
    finetune(f, &ahc_run, false, cmd, Some(budget(0.15))).map_err(|e| anyhow!(e))?;
    report(&ahc_run)?;
    let train_minutes = t0.elapsed().as_secs_f64() / 60.0;

    stage("evaluation (Table 1 protocol, few envs)", 0.0);
    let cfg = EvalConfig {
        envs_per_patch: a.eval_envs,
        ..EvalConfig::default()
    };
    let mut reports = Vec::new();
    for r in [&walk, &recover, &student, &ahc_run] {
        reports.push(super::eval::evaluate(r, &cfg)?);
    }
    let table = compare_markdown(&reports);
    let bundle = a.out.join("bundle");
    let (spec, env) = ahc_train::export::load_student_spec(&ahc_run).map_err(|e| anyhow!(e))?;
    ahc_deploy::export_bundle(spec, &env, &bundle).map_err(|e| anyhow!("{e}"))?;

    let mut md = String::new();
    let _ = writeln!(md, "# ahc demo\n");
    let _ = writeln!(
        md,
        "The whole AHC pipeline on the `cpu` preset: {train_minutes:.1} min of training on this machine ({} threads), then the paper's Table 1 protocol on {} envs per patch.\n",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        a.eval_envs
    );
    let _ = writeln!(
        md,
        "## Table 1 layout (success rate, distance [m])\n\n{table}\n"
    );
    let _ = writeln!(
        md,
        "## What this budget can and cannot reach\n\nThe paper trains each stage for about 1e9 environment steps on a GPU. This demo gives each stage minutes of 2 CPU cores, about 1e5-1e6 steps: the teachers only begin to learn (the recovery teacher lifts its torso, the walking teacher survives a little longer), so the student and the fine-tuned policy inherit teachers that neither stand up nor walk. The numbers above show that every stage runs end to end and is measured the way the paper measures it; they are not the paper's results.\n\nTo run the paper's budget: `ahc train --task walk --preset paper`, `ahc train --task recover --preset paper`, `ahc distill --walk RUN --recover RUN --preset paper`, `ahc finetune --from RUN --preset paper` (4096 envs per task; a GPU or many cores), then `ahc eval --policy RUN --compare ...`.\n"
    );
    let _ = writeln!(md, "## Stages\n");
    for (name, r) in [
        ("walking teacher", &walk),
        ("recovery teacher", &recover),
        ("distilled student", &student),
        ("fine-tuned AHC policy", &ahc_run),
    ] {
        let rel = r
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let _ = writeln!(
            md,
            "- {name}: `{rel}/` (charts and summary in `{rel}/report/report.md`)"
        );
    }
    let _ = writeln!(
        md,
        "- deployable bundle of the fine-tuned policy: `bundle/` (`policy.onnx`, `policy.json`, `deploy.json`); next: `ahc sim2sim --bundle {}`",
        bundle.display()
    );
    let readme = a.out.join("README.md");
    crate::io::write_atomic(&readme, md.as_bytes())?;
    println!("{table}");
    println!("ahc demo: report in {}", readme.display());
    Ok(())
}

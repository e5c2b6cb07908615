//! `ahc demo [--minutes M]`: first the policies the project trained and ships (`policies/`,
//! `--shipped`): their Table 1 rows and a video of each on the plane (minutes); then the whole
//! pipeline on the `cpu` preset within a wall-clock budget (default 20 minutes on 2 cores),
//! clearly a budget demonstration: walking and recovery teachers, distillation, fine-tuning,
//! the Table 1 evaluation of the result, and a report (`runs/demo/README.md`, charts per stage).
//!
//! The budget is split 30 / 30 / 15 / 15 % over the four training stages; the evaluation runs
//! on few envs. What such a budget reaches is stated in the report: the paper trains each stage
//! on ~1e9 steps, this runs ~1e5-1e6.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ahc_eval::{EvalConfig, compare_markdown};
use ahc_train::teacher_run::Preset;

use super::pipeline::{Plan, Tree, run_plan};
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
    /// Trained runs shipped with the repository, evaluated and played first (missing ones are
    /// skipped with a note; `--shipped` with no value skips this part).
    #[arg(
        long,
        num_args = 0..,
        default_values_t = [
            String::from("policies/walk-teacher"),
            String::from("policies/recover-teacher"),
            String::from("policies/student"),
        ]
    )]
    shipped: Vec<String>,
}

/// One trial of the policy of `run` on the plane (its own task unless `task` says), rendered
/// to `video` (320 x 240, 25 fps).
fn video_on_plane(
    run: &Path,
    task: Option<ahc_terrain::EvalTask>,
    seconds: f64,
    video: &Path,
    randomization: super::eval::RandomizationArg,
) -> Result<(ahc_terrain::EvalTask, super::play::Played)> {
    let mut player = super::play::load_player(run)?;
    let task = task.unwrap_or(player.task);
    let played = super::play::play(
        player.policy.as_mut(),
        &super::play::PlayOptions {
            task,
            kind: ahc_terrain::TerrainKind::Flat,
            seconds,
            seed: 0,
            video: Some(video),
            view: false,
            hold: None,
            size: (320, 240),
            fps: 25.0,
            randomization,
            sim: &player.sim,
        },
    )?;
    Ok((task, played))
}

/// The shipped policies' part: Table 1 rows and a video each. Returns (rows, Markdown).
fn shipped_part(a: &Args) -> Result<(Vec<ahc_eval::EvalReport>, String)> {
    let mut reports = Vec::new();
    let mut md = String::new();
    let cfg = EvalConfig {
        envs_per_patch: a.eval_envs,
        ..EvalConfig::default()
    };
    for dir in a.shipped.iter().map(PathBuf::from) {
        if !dir.join("config.toml").is_file() {
            eprintln!("ahc demo: {} is not here: skipped", dir.display());
            continue;
        }
        let name = dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        eprintln!("\n== ahc demo: the shipped policy {} ==", dir.display());
        reports.push(super::eval::evaluate(&dir, &cfg)?);
        let (task, played) =
            // On the nominal robot: the table's Kp/Kd ranges still topple the shipped walker.
            video_on_plane(
                &dir,
                None,
                12.0,
                &a.out.join(format!("shipped-{name}.mp4")),
                super::eval::RandomizationArg::Off,
            )?;
        let _ = writeln!(
            md,
            "- `{}`: video [`shipped-{name}.mp4`](shipped-{name}.mp4) ({:?} trial on the plane, nominal robot, {:.1} s, {}); the table above is with the paper's randomization; what it is: `{}/README.md`",
            dir.display(),
            task,
            played.seconds,
            played.outcome,
            dir.display()
        );
    }
    Ok((reports, md))
}

/// Charts, summary and (for policies that get up) the joint-acceleration trial of a stage.
fn report(run: &Path) -> Result<()> {
    super::report::write_report(run, &run.join("report"), true)?;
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
    std::fs::create_dir_all(&a.out).map_err(|e| anyhow!("{}: {e}", a.out.display()))?;
    let (shipped, shipped_md) = shipped_part(&a)?;
    if !shipped.is_empty() {
        eprintln!("{}", compare_markdown(&shipped));
    }
    eprintln!(
        "\n== ahc demo: budget demonstration: the whole pipeline in {} minutes ==",
        a.minutes
    );
    let t0 = std::time::Instant::now();
    // Large iteration counts: the wall-clock budgets end the stages (30 / 30 / 15 / 15 %).
    // Checkpoints every 5 iterations and 32 envs per fine-tuning task so that even a 2-minute
    // demo gets several iterations of every stage.
    let long = |extra: &[&str]| -> Vec<String> {
        ["iterations=100000", "checkpoint_every=5"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let plan = Plan {
        root: a.out.clone(),
        preset: Preset::Cpu,
        sets: [long(&[]), long(&[]), long(&[]), long(&["envs_per_task=32"])],
        budgets: [0.3, 0.3, 0.15, 0.15].map(|s| Some(a.minutes * s * 60.0)),
        command: std::env::args().collect(),
    };
    let (tree, _) = run_plan(&plan)?;
    let Tree {
        walk,
        recover,
        student,
        ahc: ahc_run,
    } = &tree;
    for r in [walk, recover, student, ahc_run] {
        report(r)?;
    }
    let train_minutes = t0.elapsed().as_secs_f64() / 60.0;

    eprintln!(
        "\n== ahc demo: evaluation (Table 1 protocol, {} envs per patch) ==",
        a.eval_envs
    );
    let cfg = EvalConfig {
        envs_per_patch: a.eval_envs,
        ..EvalConfig::default()
    };
    let mut reports = Vec::new();
    for r in [walk, recover, student, ahc_run] {
        reports.push(super::eval::evaluate(r, &cfg)?);
    }
    let table = compare_markdown(&reports);

    eprintln!("\n== ahc demo: video and joint accelerations of the fine-tuned policy ==");
    let (_, played) = video_on_plane(
        ahc_run,
        Some(ahc_terrain::EvalTask::Recovery),
        8.0,
        &a.out.join("ahc-recovery.mp4"),
        super::eval::RandomizationArg::Table,
    )?;

    let bundle = a.out.join("bundle");
    let (spec, env) = ahc_train::export::load_student_spec(ahc_run)?;
    ahc_deploy::export_bundle(spec, &env, &bundle).map_err(|e| anyhow!("{e}"))?;

    let mut md = String::new();
    let _ = writeln!(md, "# ahc demo\n");
    if !shipped.is_empty() {
        let _ = writeln!(
            md,
            "## The shipped policies (trained by this project, `policies/`)\n\nThe paper's Table 1 protocol on {} envs per patch (success rate, distance [m]):\n\n{}\n\n{shipped_md}",
            a.eval_envs,
            compare_markdown(&shipped)
        );
    }
    let _ = writeln!(
        md,
        "## Budget demonstration: the whole pipeline in {} minutes\n",
        a.minutes
    );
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
        "## What this budget can and cannot reach\n\nThe paper trains each stage for about 1e9 environment steps on a GPU. This demo gives each stage minutes of 2 CPU cores, about 1e5-1e6 steps: the teachers only begin to learn (the recovery teacher lifts its torso, the walking teacher survives a little longer), so the student and the fine-tuned policy inherit teachers that neither stand up nor walk. The numbers above show that every stage runs end to end and is measured the way the paper measures it; they are not the paper's results.\n\nTo run the paper's budget: `ahc pipeline --preset paper --out runs/paper` (the same four stages with the paper's sizes, 4096 envs per task and its iteration counts; resumable: run it again after an interruption; a GPU or many cores), then `ahc eval --policy runs/paper/ahc --compare runs/paper/student runs/paper/teacher-walk runs/paper/teacher-recover`.\n"
    );
    let _ = writeln!(
        md,
        "## The fine-tuned policy, getting up on the plane\n\nVideo: [`ahc-recovery.mp4`](ahc-recovery.mp4) ({} frames, {:.1} s, trial: {}). Hip and knee joint accelerations over the same trial (the paper's joint-acceleration figure; data in `ahc/report/joint_acceleration.csv`):\n\n![joint accelerations](ahc/report/joint_acceleration.png)\n\nMake more with `ahc play --policy {} --terrain hurdle --task locomotion --video walk.mp4`.\n",
        played.frames,
        played.seconds,
        played.outcome,
        ahc_run.display()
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
    ahc_atomic::write(&readme, md.as_bytes())?;
    println!("{table}");
    println!("ahc demo: report in {}", readme.display());
    Ok(())
}

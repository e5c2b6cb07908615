//! The `ahc` program end to end: every subcommand documents itself, the terrain is drawn, the
//! rollout writes its report, the benchmark prints its JSON, bad input names what is wrong.

use std::path::PathBuf;
use std::process::Command;

fn ahc(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ahc"))
        .args(args)
        .output()
        .expect("ahc runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The subcommand names a `--help` text lists under "Commands:" (without `help`).
fn listed_subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// The `--list-keys` line of `key`.
fn listed_key(listing: &str, key: &str) -> String {
    listing
        .lines()
        .find(|l| l.split_whitespace().next() == Some(key))
        .unwrap_or_else(|| panic!("{key} not listed:\n{listing}"))
        .to_string()
}

#[test]
fn train_lists_its_keys_with_the_overridden_values_and_trains_nothing() {
    let (ok, out, err) = ahc(&[
        "train",
        "--task",
        "walk",
        "--set",
        "ppo.learning_rate=0.0005",
        "--set",
        "ppo.learning_rate_schedule=[[100, 1e-4]]",
        "--list-keys",
    ]);
    assert!(ok, "{err}");
    let row = |key: &str| listed_key(&out, key);
    let lr = row("ppo.learning_rate");
    assert!(lr.contains("float") && lr.contains("0.0005"), "{lr}");
    // A list of tuples: the items' kinds in order.
    let schedule = row("ppo.learning_rate_schedule");
    assert!(
        schedule.contains("[[integer, float]]") && schedule.contains("[[100, 0.0001]]"),
        "{schedule}"
    );
    assert!(row("num_envs").contains("integer"), "{}", row("num_envs"));
    assert!(out.lines().count() > 150, "{} keys", out.lines().count());
    assert!(
        !out.contains("mean reward per step") && !err.contains("train walk"),
        "it trained: {out}{err}"
    );
    let (ok, _, err) = ahc(&["train", "--task", "walk", "--list-keys", "--resume", "x"]);
    assert!(!ok && err.contains("--resume"), "{err}");
}

#[test]
fn distill_lists_its_keys_with_the_overridden_values_and_distills_nothing() {
    let policies = concat!(env!("CARGO_MANIFEST_DIR"), "/../../policies");
    let (walk, recover) = (
        format!("{policies}/walk-teacher"),
        format!("{policies}/recover-in-training"),
    );
    let (ok, out, err) = ahc(&[
        "distill",
        "--walk",
        &walk,
        "--recover",
        &recover,
        "--set",
        "kl_coef=2.5",
        "--list-keys",
    ]);
    assert!(ok, "{err}");
    let row = |key: &str| listed_key(&out, key);
    assert!(row("kl_coef").contains("2.5"), "{}", row("kl_coef"));
    assert!(row("walk_env.sim.action_scale").contains("float"));
    assert!(row("net.moe_experts").contains("integer"));
    assert!(!out.contains("distillation loss"), "it distilled: {out}");
}

#[test]
fn every_subcommand_has_help_and_a_readme_row() {
    let (ok, out, _) = ahc(&["--help"]);
    assert!(ok);
    let top = listed_subcommands(&out);
    assert!(top.len() >= 17, "top-level help lists {top:?}");
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    // Every subcommand, and every subcommand of those (bench ...), answers --help.
    let mut checked = 0;
    for sub in &top {
        assert!(
            readme.contains(&format!("`ahc {sub}")),
            "README documents no `ahc {sub} ...`"
        );
        let (ok, out, err) = ahc(&[sub, "--help"]);
        assert!(ok && out.contains("Usage: ahc"), "{sub} --help: {out}{err}");
        checked += 1;
        for inner in listed_subcommands(&out) {
            let (ok, out, err) = ahc(&[sub, &inner, "--help"]);
            assert!(
                ok && out.contains("Usage: ahc"),
                "{sub} {inner} --help: {out}{err}"
            );
            assert!(
                readme.contains(&format!("`ahc {sub} {inner}")),
                "README documents no `ahc {sub} {inner} ...`"
            );
            checked += 1;
        }
    }
    assert!(checked > top.len(), "no nested subcommand checked");
    let (ok, out, _) = ahc(&["bench", "sim", "--help"]);
    assert!(ok && out.contains("--json"));
}

#[test]
fn terrain_png_is_written() {
    let dir = scratch("terrain");
    let png = dir.join("grid.png");
    let (ok, out, err) = ahc(&["terrain", "--png", png.to_str().unwrap(), "--seed", "4"]);
    assert!(ok, "{err}");
    assert!(out.contains("120 patches"), "{out}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(
        bytes.len() > 10_000,
        "a 961 x 1121 picture, {} bytes",
        bytes.len()
    );
}

#[test]
fn rollout_writes_a_report_that_adds_up() {
    let dir = scratch("rollout");
    let (ok, _, err) = ahc(&[
        "rollout",
        "--envs",
        "2",
        "--seconds",
        "0.6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    let scenes = report["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2, "plane and grid");
    for s in scenes {
        assert_eq!(s["policy_steps"], 30, "0.6 s at 50 Hz");
        assert_eq!(s["divergences"], 0);
        // Standing for 0.2-0.6 s: the feet carry the robot's weight (within 20 %).
        let ratio = s["upright_foot_force_over_weight"].as_f64().unwrap();
        assert!((0.8..1.2).contains(&ratio), "{ratio}");
    }
    assert!(
        dir.join("report.md").is_file()
            && dir.join("terrain.png").is_file()
            && dir.join("sim.toml").is_file()
    );
}

#[test]
fn bench_prints_comparable_json() {
    let args = [
        "bench",
        "sim",
        "--envs",
        "2",
        "--steps",
        "10",
        "--episode",
        "10",
        "--repeats",
        "1",
        "--scenes",
        "plane",
        "--json",
    ];
    let (ok, out, err) = ahc(&args);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v["results"][0];
    for key in [
        "floor",
        "batch_1_thread",
        "batch_n_threads",
        "ratio_1_thread_to_floor",
        "speedup_n_threads",
    ] {
        assert!(r[key].as_f64().unwrap() > 0.0, "{key}: {r}");
    }
}

#[test]
fn bench_learn_reports_the_ratio_to_the_physics_only_rate() {
    let dir = scratch("bench-learn");
    let out = dir.join("run");
    let args = [
        "bench",
        "learn",
        "--task",
        "walk",
        "--minutes",
        "0.05",
        "--json",
        "--floor-seconds",
        "1",
        "--set",
        "num_envs=8",
        "--set",
        "ppo.steps_per_env=8",
        "--out",
    ];
    let mut all: Vec<&str> = args.to_vec();
    all.push(out.to_str().unwrap());
    let (ok, stdout, err) = ahc(&all);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let (learn, floor) = (
        f("learning_steps_per_second"),
        f("physics_only_steps_per_second"),
    );
    assert!(learn > 0.0 && floor > learn, "{v}");
    assert!((f("ratio") - learn / floor).abs() < 1e-9, "{v}");
    let share = f("update_share");
    let split = f("simulation_seconds") + f("inference_seconds") + f("update_seconds");
    assert!(share > 0.0 && share < 1.0 && split > 0.0, "{v}");
    assert!(v["iterations"].as_u64().unwrap() >= 1, "{v}");
}

#[test]
fn bench_distill_reports_the_ratio_to_the_physics_only_rate() {
    let dir = scratch("bench-distill");
    let out = dir.join("bench");
    let (ok, stdout, err) = ahc(&[
        "bench",
        "distill",
        "--iterations",
        "2",
        "--envs-per-behavior",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let ratio: f64 = stdout
        .split("ratio ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no ratio in {stdout}"));
    assert!(ratio > 0.0 && ratio < 1.0, "{stdout}");
    assert!(stdout.contains("update share"), "{stdout}");
}

#[test]
fn bad_config_names_the_file_and_field() {
    let dir = scratch("badcfg");
    let cfg = dir.join("sim.toml");
    std::fs::write(&cfg, "dt = 0.005\ndecimaton = 4\n").unwrap();
    let (ok, _, err) = ahc(&["robot", "--config", cfg.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("sim.toml") && err.contains("decimaton"),
        "{err}"
    );
    std::fs::write(&cfg, "dt = 0.5\n").unwrap();
    let (ok, _, err) = ahc(&["robot", "--config", cfg.to_str().unwrap()]);
    assert!(!ok && err.contains("dt = 0.5"), "{err}");
}

#[test]
fn motion_library_is_generated_checked_and_plotted() {
    let dir = scratch("motion");
    let (ok, out, err) = ahc(&["motion", "--generate", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert_eq!(
        out.lines().filter(|l| l.starts_with("wrote")).count(),
        5,
        "{out}"
    );
    let clip = dir.join("walk_0.6mps.csv");
    let png = dir.join("walk.png");
    let (ok, out, err) = ahc(&[
        "motion",
        clip.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("AMP windows"), "{out}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    // A broken clip: the error names the file, row and column.
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "0,0,0.7,0,0,0,1\n").unwrap();
    let (ok, _, err) = ahc(&["motion", bad.to_str().unwrap()]);
    assert!(
        !ok && err.contains("bad.csv") && err.contains("row 1"),
        "{err}"
    );
}

/// A teacher with a posture-dependent action scale (`policies/recover-shin-probe`) has no
/// factor into the evaluation's action units: `ahc play` and `ahc eval` run it in its own
/// simulator settings instead of refusing it.
#[test]
fn a_posture_scheduled_teacher_plays_and_evaluates_in_its_own_convention() {
    let policy = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../policies/recover-shin-probe"
    );
    let dir = scratch("own-sim");
    let png = dir.join("accel.png");
    let (ok, out, err) = ahc(&[
        "play",
        "--policy",
        policy,
        "--accel",
        png.to_str().unwrap(),
        "--seconds",
        "1",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("trial:"), "{out}");
    assert!(png.is_file(), "{} not written", png.display());
    let (ok, out, err) = ahc(&[
        "eval",
        "--policy",
        policy,
        "--envs",
        "4",
        "--randomization",
        "off",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    // The report's config holds the sim the trials ran in: the teacher's schedule.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("eval.json")).unwrap()).unwrap();
    let sim = &json[0]["config"]["sim"];
    assert_eq!(sim["upright_action_scale"], 0.075, "{out}\n{sim}");
    assert_eq!(
        sim["upright_shin_band"],
        serde_json::json!([0.35, 0.6]),
        "{sim}"
    );
}

//! The CLI's entry points up to the robot link: bundle loading, config checks and the
//! interface lookup happen before any DDS participant exists (no traffic on the network).

mod common;

use ahc_deploy::{Sim2SimConfig, export_bundle, run_robot, run_sim2sim};
use ahc_env::EnvConfig;
use ahc_eval::EvalConfig;
use ahc_g1::Control;
use common::{random_student, temp_dir};

#[test]
fn run_robot_checks_command_bundle_and_interface() {
    let dir = temp_dir("workflow");
    export_bundle(random_student(6), &EnvConfig::walk(), &dir).expect("export");
    let control = Control::new();
    let e = run_robot(&dir, "lo", [f64::NAN, 0.0, 0.0], &control)
        .expect_err("NaN command")
        .to_string();
    assert_eq!(e, "policy input: command[0] = NaN: must be finite");
    let e = run_robot(&dir, "ahc-no-such-if0", [0.3, 0.0, 0.0], &control)
        .expect_err("no such interface")
        .to_string();
    assert!(e.contains("'ahc-no-such-if0' not found"), "{e}");
    let missing = dir.join("missing");
    let e = run_robot(&missing, "lo", [0.3, 0.0, 0.0], &control)
        .expect_err("no bundle")
        .to_string();
    assert!(
        e.contains("missing") && e.contains("not a bundle folder"),
        "{e}"
    );
    let e = run_sim2sim(&missing, &Sim2SimConfig::default(), &EvalConfig::default())
        .expect_err("no bundle")
        .to_string();
    assert!(e.contains("not a bundle folder"), "{e}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// The robot's binary (`ahc-deploy`, built lean with `--no-default-features`; here with the
/// workspace's features) describes its arguments, and refuses a missing bundle by name before
/// it opens any network interface.
#[test]
fn the_robot_binary_prints_its_help_and_names_a_missing_bundle() {
    let exe = env!("CARGO_BIN_EXE_ahc-deploy");
    let help = std::process::Command::new(exe)
        .arg("--help")
        .output()
        .unwrap();
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    for arg in ["--bundle", "--iface", "--vx", "--vy", "--wz"] {
        assert!(text.contains(arg), "{arg} missing from:\n{text}");
    }
    let missing = std::env::temp_dir().join("ahc-deploy-no-such-bundle");
    let run = std::process::Command::new(exe)
        .arg("--bundle")
        .arg(&missing)
        .args(["--iface", "lo"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("ahc-deploy-no-such-bundle"), "{err}");
}

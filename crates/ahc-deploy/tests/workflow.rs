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

//! The bundle folder: what the sidecar holds, the round trip, and errors that name the file
//! and the field.

mod common;

use std::path::Path;

use ahc_deploy::{
    Bundle, DEPLOY_JSON, POLICY_JSON, POLICY_ONNX, Sidecar, export_bundle, write_bundle,
};
use ahc_env::EnvConfig;
use ahc_sim::SimConfig;
use common::{random_student, temp_dir};

fn exported(tag: &str) -> (std::path::PathBuf, Bundle) {
    let dir = temp_dir(tag);
    let bundle = export_bundle(random_student(1), &EnvConfig::walk(), &dir).expect("export");
    (dir, bundle)
}

fn edit_deploy_json(dir: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = dir.join(DEPLOY_JSON);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    edit(&mut v);
    std::fs::write(&path, serde_json::to_string_pretty(&v).expect("json")).expect("write");
}

fn load_error(dir: &Path) -> String {
    Bundle::load(dir).expect_err("must not load").to_string()
}

#[test]
fn sidecar_holds_the_training_interface() {
    let s = Sidecar::from_env(&EnvConfig::walk());
    assert_eq!(s.joints.len(), 20);
    let knee = &s.joints[3];
    assert_eq!(
        (knee.name.as_str(), knee.motor_index),
        ("left_knee_joint", 3)
    );
    assert_eq!((knee.default_q, knee.kp, knee.kd), (0.669, 200.0, 6.0));
    let shoulder = &s.joints[12];
    assert_eq!(
        (shoulder.name.as_str(), shoulder.motor_index),
        ("left_shoulder_pitch_joint", 15)
    );
    assert_eq!(s.action_scale, 0.25);
    assert_eq!((s.history_len, s.proprio_dim, s.input_dim), (10, 69, 759));
    assert_eq!(s.policy_hz, 50.0);
    assert!(!s.obs_noise.enabled && s.trained_with_noise);
    let held: Vec<usize> = s.held.iter().map(|h| h.motor_index).collect();
    assert_eq!(held, [12, 13, 14, 19, 20, 21, 26, 27, 28]);
    assert_eq!((s.held[0].kp, s.held[0].kd), (200.0, 5.0), "waist yaw");
    assert_eq!((s.held[3].kp, s.held[3].kd), (20.0, 1.0), "left wrist roll");
    // The 500 Hz set-up keeps the 50 Hz policy and records its timing.
    let mut env = EnvConfig::walk();
    env.sim = SimConfig::pd_500hz();
    let s = Sidecar::from_env(&env);
    assert_eq!((s.sim.dt, s.sim.decimation), (0.002, 10));
    assert!((s.policy_hz - 50.0).abs() < 1e-9);
}

#[test]
fn export_writes_three_files_that_load_back_equal() {
    let (dir, bundle) = exported("roundtrip");
    for f in [POLICY_JSON, POLICY_ONNX, DEPLOY_JSON] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let names = std::fs::read_dir(&dir).expect("list").count();
    assert_eq!(names, 3, "no temporary files are left");
    let again = Bundle::load(&dir).expect("load");
    assert_eq!(again, bundle);
    assert_eq!(again.spec, random_student(1));
    assert_eq!(again.sidecar, Sidecar::from_env(&EnvConfig::walk()));
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn sidecar_errors_name_the_file_and_field() {
    let (dir, _) = exported("bad-sidecar");
    edit_deploy_json(&dir, |v| v["joints"][3]["kp"] = 201.0.into());
    let e = load_error(&dir);
    assert!(
        e.contains(
            "deploy.json: joints[3].kp = 201: differs from sim.gains (200 for left_knee_joint)"
        ),
        "{e}"
    );
    edit_deploy_json(&dir, |v| {
        v["joints"][3]["kp"] = 200.0.into();
        v["obs_noise"]["enabled"] = true.into();
    });
    let e = load_error(&dir);
    assert!(
        e.contains("deploy.json: obs_noise.enabled = true: must be false"),
        "{e}"
    );
    edit_deploy_json(&dir, |v| {
        v["obs_noise"]["enabled"] = false.into();
        v["held"][1]["pose"] = 2.0.into();
    });
    let e = load_error(&dir);
    assert!(
        e.contains("held[1].pose = 2: must lie in the joint range [-0.52"),
        "{e}"
    );
    edit_deploy_json(&dir, |v| {
        v["held"][1]["pose"] = 0.0.into();
        v["kp_scale"] = 2.0.into();
    });
    let e = load_error(&dir);
    assert!(e.contains("deploy.json") && e.contains("kp_scale"), "{e}");
    edit_deploy_json(&dir, |v| {
        v.as_object_mut().expect("object").remove("kp_scale");
        v["policy_hz"] = 100.0.into();
    });
    let e = load_error(&dir);
    assert!(
        e.contains("policy_hz = 100: must be 1 / (sim.dt x sim.decimation)"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn onnx_and_spec_problems_name_their_file() {
    let (dir, _) = exported("bad-onnx");
    let onnx = dir.join(POLICY_ONNX);
    let mut bytes = std::fs::read(&onnx).expect("read");
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    std::fs::write(&onnx, &bytes).expect("write");
    let e = load_error(&dir);
    assert!(
        e.contains("policy.onnx: (contents)")
            && e.contains("is not the ONNX export of policy.json"),
        "{e}"
    );
    std::fs::remove_file(&onnx).expect("remove");
    let e = load_error(&dir);
    assert!(e.contains("policy.onnx"), "{e}");
    std::fs::remove_file(dir.join(POLICY_JSON)).expect("remove");
    let e = load_error(&dir);
    assert!(e.contains("policy.json"), "{e}");
    let e = load_error(&dir.join("nope"));
    assert!(
        e.contains("nope") && e.contains("not a bundle folder"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_network_of_the_wrong_width_is_refused_before_writing() {
    let root = temp_dir("wrong-width");
    let dir = root.join("bundle");
    let sidecar = Sidecar::from_env(&EnvConfig::walk());
    let mut spec = random_student(2);
    // A 5-step history instead of 10: 6 x 69 = 414 inputs.
    spec.normalizer.mean.truncate(414);
    spec.normalizer.inv_std.truncate(414);
    if let ahc_onnx::Body::Moe { experts, gate } = &mut spec.body {
        for m in experts.iter_mut().chain(std::iter::once(gate)) {
            let l = &mut m.layers[0];
            l.weight.truncate(414 * l.out_dim);
            l.in_dim = 414;
        }
    }
    let e = write_bundle(&dir, &spec, &sidecar)
        .expect_err("759 expected")
        .to_string();
    assert!(
        e.contains("policy.json: normalizer.mean (input width) = 414: must be deploy.json's input_dim = 759"),
        "{e}"
    );
    assert!(!dir.exists(), "nothing written");
    std::fs::remove_dir_all(&root).expect("clean up");
}

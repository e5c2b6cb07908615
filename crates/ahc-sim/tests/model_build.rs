//! The 20-DoF G1 as built from mjlab's g1.xml (issue 2: "the model has exactly 20 actuated joints
//! in paper order with the G1 limits"; bad input gives a clear error).

// The URDF numbers are copied as printed, not as multiples of pi.
#![allow(clippy::approx_constant)]

use ahc_sim::mujoco_rs::prelude::*;
use ahc_sim::{Ground, JOINTS, SimConfig, SimError, build_g1};

/// Joint limits [rad] from Unitree's g1_29dof.urdf (shared/design/reference-facts.md), paper order.
const URDF_RANGES: [(f64, f64); 20] = [
    (-2.5307, 2.8798),   // left hip pitch
    (-0.5236, 2.9671),   // left hip roll
    (-2.7576, 2.7576),   // left hip yaw
    (-0.087267, 2.8798), // left knee
    (-0.87267, 0.5236),  // left ankle pitch
    (-0.2618, 0.2618),   // left ankle roll
    (-2.5307, 2.8798),   // right hip pitch
    (-2.9671, 0.5236),   // right hip roll
    (-2.7576, 2.7576),   // right hip yaw
    (-0.087267, 2.8798), // right knee
    (-0.87267, 0.5236),  // right ankle pitch
    (-0.2618, 0.2618),   // right ankle roll
    (-3.0892, 2.6704),   // left shoulder pitch
    (-1.5882, 2.2515),   // left shoulder roll
    (-2.618, 2.618),     // left shoulder yaw
    (-1.0472, 2.0944),   // left elbow
    (-3.0892, 2.6704),   // right shoulder pitch
    (-2.2515, 1.5882),   // right shoulder roll
    (-2.618, 2.618),     // right shoulder yaw
    (-1.0472, 2.0944),   // right elbow
];
/// Effort limits [N m] from the same URDF, paper order.
const URDF_EFFORT: [f64; 20] = [
    88., 88., 88., 139., 50., 50., 88., 88., 88., 139., 50., 50., 25., 25., 25., 25., 25., 25.,
    25., 25.,
];

#[test]
fn twenty_actuated_joints_in_paper_order_with_g1_limits() {
    let g1 = build_g1(&SimConfig::default(), Ground::Plane).unwrap();
    let m = g1.model.ffi();
    assert_eq!(
        (m.nq, m.nv, m.nu),
        (27, 26, 20),
        "free base 7/6 + 20 hinges, 20 motors"
    );
    assert_eq!(m.njnt, 21, "the free joint and 20 hinges");
    for (i, joint) in JOINTS.iter().enumerate() {
        let id = g1
            .model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, joint.name)
            .unwrap();
        assert_eq!(
            id,
            i + 1,
            "{} is joint {} of the model (after the free joint)",
            joint.name,
            i + 1
        );
        let r = g1.layout.range[i];
        assert!(
            (r[0] - URDF_RANGES[i].0).abs() < 1e-4 && (r[1] - URDF_RANGES[i].1).abs() < 1e-4,
            "{}: {r:?}",
            joint.name
        );
        let act = g1.layout.actuator[i];
        assert_eq!(
            g1.model.actuator_ctrlrange()[act],
            [-URDF_EFFORT[i], URDF_EFFORT[i]],
            "{}",
            joint.name
        );
        assert_eq!(
            g1.model.actuator_trnid()[act][0] as usize,
            id,
            "motor {i} drives {}",
            joint.name
        );
    }
    for locked in [
        "waist_yaw_joint",
        "left_wrist_roll_joint",
        "right_wrist_yaw_joint",
    ] {
        assert!(
            g1.model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, locked)
                .is_none(),
            "{locked} is deleted"
        );
    }
    // Waist and wrist links are fused into the pelvis and the elbows.
    assert!(g1.layout.body("torso_link").is_none());
    assert!(g1.layout.body("left_wrist_yaw_link").is_none());
    let mass = g1.layout.mass;
    assert!((30.0..40.0).contains(&mass), "G1 mass {mass} kg");
}

#[test]
fn torques_clamp_at_effort_limits() {
    // One substep from rest, so qd = 0 and the torque is Kp * 3 rad before the clamp.
    let cfg = SimConfig {
        fixed_base: true,
        decimation: 1,
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = ahc_sim::RobotSim::new(&g1, &cfg, [0.0; 3]);
    // Targets 3 rad away: Kp * 3 is far above every effort limit (e.g. hip 150 * 3 = 450 > 88).
    let target: [f64; 20] =
        std::array::from_fn(|i| sim.state().q[i] + if i % 2 == 0 { 3.0 } else { -3.0 });
    sim.step_targets(&target);
    for i in 0..20 {
        let expected = if i % 2 == 0 {
            URDF_EFFORT[i]
        } else {
            -URDF_EFFORT[i]
        };
        assert!(
            (sim.state().tau[i] - expected).abs() < 1e-9,
            "joint {i}: tau {} vs {expected}",
            sim.state().tau[i]
        );
    }
}

#[test]
fn missing_model_path_says_what_to_run() {
    let cfg = SimConfig {
        model_path: "/nonexistent/g1.xml".into(),
        ..SimConfig::default()
    };
    let err = build_g1(&cfg, Ground::Plane).err().unwrap();
    assert!(matches!(err, SimError::ModelNotFound { .. }));
    let msg = err.to_string();
    assert!(
        msg.contains("/nonexistent/g1.xml") && msg.contains("make setup"),
        "{msg}"
    );
}

#[test]
fn malformed_model_names_the_file() {
    let dir = std::env::temp_dir().join(format!("ahc-bad-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("g1.xml");
    std::fs::write(&path, "<mujoco><worldbody><body name='pelvis'>").unwrap();
    let cfg = SimConfig {
        model_path: path.clone(),
        ..SimConfig::default()
    };
    let msg = build_g1(&cfg, Ground::Plane).err().unwrap().to_string();
    assert!(msg.contains(&path.display().to_string()), "{msg}");

    // Well-formed MuJoCo XML that is not the G1.
    std::fs::write(&path, "<mujoco><worldbody><body name='pelvis'><freejoint/><geom size='0.1'/></body></worldbody></mujoco>").unwrap();
    let msg = build_g1(&cfg, Ground::Plane).err().unwrap().to_string();
    assert!(
        msg.contains("left_hip_pitch_joint") && msg.contains(&path.display().to_string()),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_config_names_the_field() {
    let cfg = SimConfig {
        dt: -0.01,
        ..SimConfig::default()
    };
    let msg = build_g1(&cfg, Ground::Plane).err().unwrap().to_string();
    assert!(msg.contains("dt") && msg.contains("-0.01"), "{msg}");
    let mut cfg = SimConfig::default();
    cfg.default_pose.insert("left_wrist_roll_joint".into(), 0.1);
    let msg = cfg.validate().unwrap_err().to_string();
    assert!(
        msg.contains("default_pose") && msg.contains("left_wrist_roll_joint"),
        "{msg}"
    );
    let parsed: Result<SimConfig, _> = toml::from_str("dt = 0.005\ndecimaton = 4\n");
    assert!(parsed.unwrap_err().to_string().contains("decimaton"));
}

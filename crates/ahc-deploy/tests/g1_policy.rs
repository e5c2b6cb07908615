//! The G1 adapter on synthetic observations: motor -> policy column mapping, held joints,
//! finite outputs, and the robot config built from the sidecar.

mod common;

use ahc_deploy::{
    Bundle, FixedCommand, G1Policy, PolicyRuntime, export_bundle, g1_config_from_sidecar,
};
use ahc_env::EnvConfig;
use ahc_g1::motors::{MOTORS, NUM_MOTORS, held_motors};
use ahc_g1::{Policy, RobotObservation};
use ahc_sim::JOINTS;
use common::{random_student, temp_dir};

fn bundle() -> Bundle {
    let dir = temp_dir("g1");
    let b = export_bundle(random_student(4), &EnvConfig::walk(), &dir).expect("export");
    std::fs::remove_dir_all(&dir).expect("clean up");
    b
}

/// Standing still in the sidecar's default pose, held motors at 0.
fn standing(b: &Bundle) -> RobotObservation {
    let mut q = [0.0f32; NUM_MOTORS];
    for j in &b.sidecar.joints {
        q[j.motor_index] = j.default_q as f32;
    }
    RobotObservation {
        q,
        dq: [0.0; NUM_MOTORS],
        quaternion: [1.0, 0.0, 0.0, 0.0],
        gyroscope: [0.0; 3],
        tick: 1,
    }
}

/// The current proprioception [69] the policy sees for `obs` on a fresh runtime.
fn proprio(b: &Bundle, obs: &RobotObservation) -> Vec<f32> {
    let mut p = G1Policy::new(
        PolicyRuntime::new(b),
        &b.sidecar,
        FixedCommand([0.4, 0.0, 0.0]),
    );
    p.act(obs).expect("act");
    p.runtime().input_row()[690..].to_vec()
}

fn changed_columns(a: &[f32], b: &[f32]) -> Vec<usize> {
    (0..a.len()).filter(|&k| a[k] != b[k]).collect()
}

#[test]
fn each_motor_reaches_its_policy_column() {
    let b = bundle();
    let base = standing(&b);
    let p0 = proprio(&b, &base);
    for (i, j) in JOINTS.iter().enumerate() {
        let mut obs = base;
        obs.q[j.motor_index] += 0.1;
        assert_eq!(
            changed_columns(&p0, &proprio(&b, &obs)),
            [9 + i],
            "q of motor {} ({})",
            j.motor_index,
            j.name
        );
        let mut obs = base;
        obs.dq[j.motor_index] = 2.0;
        let p = proprio(&b, &obs);
        assert_eq!(
            changed_columns(&p0, &p),
            [29 + i],
            "dq of motor {}",
            j.motor_index
        );
        assert!((p[29 + i] - 0.1).abs() < 1e-7, "2 rad/s x 0.05");
    }
    for m in held_motors() {
        let mut obs = base;
        obs.q[m] = 0.3;
        obs.dq[m] = 1.0;
        assert!(
            changed_columns(&p0, &proprio(&b, &obs)).is_empty(),
            "held motor {m} ({}) must not reach the policy",
            MOTORS[m].name
        );
    }
    let mut obs = base;
    obs.gyroscope = [0.4, 0.0, 0.0];
    assert_eq!(
        changed_columns(&p0, &proprio(&b, &obs)),
        [0],
        "gyro x -> column 0"
    );
    // Rolled by 0.2 rad about x: gravity gets a y component, z shrinks.
    let mut obs = base;
    obs.quaternion = [(0.1f32).cos(), (0.1f32).sin(), 0.0, 0.0];
    assert_eq!(
        changed_columns(&p0, &proprio(&b, &obs)),
        [4, 5],
        "gravity y, z"
    );
}

#[test]
fn held_motors_get_their_pose_and_outputs_are_finite() {
    let b = bundle();
    let mut p = G1Policy::new(
        PolicyRuntime::new(&b),
        &b.sidecar,
        FixedCommand([0.4, 0.0, 0.0]),
    );
    let mut obs = standing(&b);
    for step in 0..5 {
        obs.q[0] += 0.01;
        obs.tick = step;
        let out = p.act(&obs).expect("act");
        assert!(out.iter().all(|t| t.is_finite()), "step {step}: {out:?}");
        for h in &b.sidecar.held {
            assert_eq!(out[h.motor_index], h.pose as f32, "held {}", h.name);
        }
        let targets = p.runtime().targets();
        for (i, j) in JOINTS.iter().enumerate() {
            assert_eq!(out[j.motor_index], targets[i] as f32, "{}", j.name);
        }
        assert!(
            JOINTS
                .iter()
                .zip(&b.sidecar.joints)
                .any(|(j, s)| out[j.motor_index] != s.default_q as f32),
            "the policy moves its joints"
        );
    }
    let mut bad = standing(&b);
    bad.q[3] = f32::NAN;
    bad.tick = 77;
    let e = p.act(&bad).expect_err("NaN knee");
    assert!(e.contains("tick 77") && e.contains("q[3] = NaN"), "{e}");
}

#[test]
fn robot_config_comes_from_the_sidecar() {
    let b = bundle();
    let c = g1_config_from_sidecar(&b.sidecar);
    c.validate("deploy.json").expect("valid");
    for j in &b.sidecar.joints {
        let m = j.motor_index;
        assert_eq!(
            (c.default_pose[m], c.kp[m], c.kd[m]),
            (j.default_q as f32, j.kp as f32, j.kd as f32),
            "{}",
            j.name
        );
    }
    assert_eq!((c.kp[3], c.kd[3]), (200.0, 6.0), "left knee");
    assert_eq!((c.kp[12], c.kd[12]), (200.0, 5.0), "waist yaw (held)");
    assert_eq!(
        (c.kp[20], c.default_pose[20]),
        (20.0, 0.0),
        "left wrist pitch (held)"
    );
    assert_eq!(c.joint_limits, MOTORS.map(|m| m.range));
    assert_eq!(
        c.torque_limits[7], 88.0,
        "right hip roll: the URDF's 88 N m"
    );
    assert_eq!(c.policy_hz, 50.0);
}

//! Joint ranges [rad] of the paper's 20 joints (paper order) and the ahc standing pose.
//!
//! The ranges are Unitree's URDF limits (`g1_29dof.urdf`, see `shared/design/reference-facts.md`),
//! the same numbers the compiled MuJoCo model carries. They are kept here as plain constants so
//! that motion code needs no model; a test checks the table against the joint names of
//! `ahc_sim::robot::JOINTS`.

use ahc_sim::robot::NUM_JOINTS;

/// How far [rad] a joint may leave its range before [`crate::MotionClip::validate`] rejects it.
pub const LIMIT_TOLERANCE: f64 = 0.01;

/// Joint ranges `(lower, upper)` [rad] in paper order, each named by its `JOINTS` entry.
// The URDF's printed numbers (0.5236, 1.0472, ...), kept as printed rather than as pi / 6.
#[allow(clippy::approx_constant)]
pub const JOINT_RANGES: [(&str, f64, f64); NUM_JOINTS] = [
    ("left_hip_pitch_joint", -2.5307, 2.8798),
    ("left_hip_roll_joint", -0.5236, 2.9671),
    ("left_hip_yaw_joint", -2.7576, 2.7576),
    ("left_knee_joint", -0.087267, 2.8798),
    ("left_ankle_pitch_joint", -0.87267, 0.5236),
    ("left_ankle_roll_joint", -0.2618, 0.2618),
    ("right_hip_pitch_joint", -2.5307, 2.8798),
    ("right_hip_roll_joint", -2.9671, 0.5236),
    ("right_hip_yaw_joint", -2.7576, 2.7576),
    ("right_knee_joint", -0.087267, 2.8798),
    ("right_ankle_pitch_joint", -0.87267, 0.5236),
    ("right_ankle_roll_joint", -0.2618, 0.2618),
    ("left_shoulder_pitch_joint", -3.0892, 2.6704),
    ("left_shoulder_roll_joint", -1.5882, 2.2515),
    ("left_shoulder_yaw_joint", -2.618, 2.618),
    ("left_elbow_joint", -1.0472, 2.0944),
    ("right_shoulder_pitch_joint", -3.0892, 2.6704),
    ("right_shoulder_roll_joint", -2.2515, 1.5882),
    ("right_shoulder_yaw_joint", -2.618, 2.618),
    ("right_elbow_joint", -1.0472, 2.0944),
];

/// Lower and upper limit [rad] of paper joint `i`.
pub fn range(i: usize) -> (f64, f64) {
    (JOINT_RANGES[i].1, JOINT_RANGES[i].2)
}

/// The ahc standing pose [rad] in paper order: ahc-sim's default pose (mjlab's "knees bent").
pub fn default_pose() -> [f64; NUM_JOINTS] {
    ahc_sim::SimConfig::default().default_q()
}

/// Base height [m] of the standing pose above flat ground.
pub fn standing_height() -> f64 {
    ahc_sim::SimConfig::default().standing_height
}

#[cfg(test)]
mod tests {
    use super::*;
    use ahc_sim::robot::{JOINTS, joint_index};

    #[test]
    fn table_follows_the_paper_joint_order() {
        for (i, (name, lo, hi)) in JOINT_RANGES.iter().enumerate() {
            assert_eq!(*name, JOINTS[i].name, "row {i}");
            assert!(lo < hi, "{name}");
        }
    }

    #[test]
    fn default_pose_is_the_knees_bent_pose_and_within_range() {
        let q = default_pose();
        let at = |name: &str| q[joint_index(name).unwrap()];
        assert_eq!(at("left_hip_pitch_joint"), -0.312);
        assert_eq!(at("right_knee_joint"), 0.669);
        assert_eq!(at("left_ankle_pitch_joint"), -0.363);
        assert_eq!(at("left_shoulder_roll_joint"), 0.2);
        assert_eq!(at("right_shoulder_roll_joint"), -0.2);
        assert_eq!(at("right_elbow_joint"), 0.6);
        for (i, v) in q.iter().enumerate() {
            let (lo, hi) = range(i);
            assert!((lo..=hi).contains(v), "{}", JOINTS[i].name);
        }
        assert!((standing_height() - 0.76).abs() < 1e-12);
    }
}

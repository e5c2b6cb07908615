//! The G1's 29 motors in the robot's order (Unitree's low-level index), which of them the
//! policy drives and which are held by PD, and their URDF limits.
//!
//! Order: legs 0-11 (left hip pitch, roll, yaw, knee, ankle pitch, roll; then right), waist
//! 12-14 (yaw, roll, pitch), left arm 15-21 (shoulder pitch, roll, yaw, elbow, wrist roll, pitch,
//! yaw), right arm 22-28. Ranges in rad, efforts in N m, from Unitree's `g1_29dof.urdf` (the same
//! ranges as mjlab's `g1.xml`).

/// Motor slots in `unitree_hg` LowCmd / LowState (the IDL's array length).
pub const NUM_SLOTS: usize = 35;
/// Motors of the 29-DoF G1 (the first 29 slots).
pub const NUM_MOTORS: usize = 29;

/// One motor of the G1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorInfo {
    /// Joint name in Unitree's URDF and mjlab's `g1.xml`.
    pub name: &'static str,
    /// Position range [rad].
    pub range: [f32; 2],
    /// Peak torque [N m].
    pub effort: f32,
    /// Whether the policy drives it (false: waist and wrists, held by PD).
    pub policy: bool,
}

const fn m(name: &'static str, lo: f32, hi: f32, effort: f32, policy: bool) -> MotorInfo {
    MotorInfo {
        name,
        range: [lo, hi],
        effort,
        policy,
    }
}

/// The 29 motors in the robot's order.
// The URDF's decimals (0.5236, 1.0472, ...) are kept as published, not replaced by pi / 6 etc.
#[allow(clippy::approx_constant)]
pub const MOTORS: [MotorInfo; NUM_MOTORS] = [
    m("left_hip_pitch_joint", -2.5307, 2.8798, 88.0, true),
    m("left_hip_roll_joint", -0.5236, 2.9671, 88.0, true),
    m("left_hip_yaw_joint", -2.7576, 2.7576, 88.0, true),
    m("left_knee_joint", -0.087267, 2.8798, 139.0, true),
    m("left_ankle_pitch_joint", -0.87267, 0.5236, 50.0, true),
    m("left_ankle_roll_joint", -0.2618, 0.2618, 50.0, true),
    m("right_hip_pitch_joint", -2.5307, 2.8798, 88.0, true),
    m("right_hip_roll_joint", -2.9671, 0.5236, 88.0, true),
    m("right_hip_yaw_joint", -2.7576, 2.7576, 88.0, true),
    m("right_knee_joint", -0.087267, 2.8798, 139.0, true),
    m("right_ankle_pitch_joint", -0.87267, 0.5236, 50.0, true),
    m("right_ankle_roll_joint", -0.2618, 0.2618, 50.0, true),
    m("waist_yaw_joint", -2.618, 2.618, 88.0, false),
    m("waist_roll_joint", -0.52, 0.52, 50.0, false),
    m("waist_pitch_joint", -0.52, 0.52, 50.0, false),
    m("left_shoulder_pitch_joint", -3.0892, 2.6704, 25.0, true),
    m("left_shoulder_roll_joint", -1.5882, 2.2515, 25.0, true),
    m("left_shoulder_yaw_joint", -2.618, 2.618, 25.0, true),
    m("left_elbow_joint", -1.0472, 2.0944, 25.0, true),
    m("left_wrist_roll_joint", -1.97222, 1.97222, 25.0, false),
    m("left_wrist_pitch_joint", -1.61443, 1.61443, 5.0, false),
    m("left_wrist_yaw_joint", -1.61443, 1.61443, 5.0, false),
    m("right_shoulder_pitch_joint", -3.0892, 2.6704, 25.0, true),
    m("right_shoulder_roll_joint", -2.2515, 1.5882, 25.0, true),
    m("right_shoulder_yaw_joint", -2.618, 2.618, 25.0, true),
    m("right_elbow_joint", -1.0472, 2.0944, 25.0, true),
    m("right_wrist_roll_joint", -1.97222, 1.97222, 25.0, false),
    m("right_wrist_pitch_joint", -1.61443, 1.61443, 5.0, false),
    m("right_wrist_yaw_joint", -1.61443, 1.61443, 5.0, false),
];

/// Motor indices the policy drives (20), in robot order.
pub fn policy_motors() -> Vec<usize> {
    (0..NUM_MOTORS).filter(|&i| MOTORS[i].policy).collect()
}

/// Motor indices held by PD on their hold pose (waist and wrists, 9), in robot order.
pub fn held_motors() -> Vec<usize> {
    (0..NUM_MOTORS).filter(|&i| !MOTORS[i].policy).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_driven_nine_held() {
        assert_eq!(policy_motors().len(), 20);
        assert_eq!(held_motors(), vec![12, 13, 14, 19, 20, 21, 26, 27, 28]);
    }

    #[test]
    fn ranges_are_ordered_and_mirrored() {
        for (i, motor) in MOTORS.iter().enumerate() {
            assert!(motor.range[0] < motor.range[1], "{}", motor.name);
            assert!(motor.effort > 0.0, "{}", motor.name);
            if let Some(right) = motor.name.strip_prefix("left_") {
                let j = MOTORS
                    .iter()
                    .position(|o| o.name == format!("right_{right}"))
                    .unwrap_or_else(|| panic!("no right twin of {}", motor.name));
                let mirror_roll_yaw = right.contains("roll") || right.contains("yaw");
                let other = MOTORS[j].range;
                let expect = if mirror_roll_yaw {
                    [-motor.range[1], -motor.range[0]]
                } else {
                    motor.range
                };
                assert_eq!(other, expect, "{} vs motor {j} (left {i})", motor.name);
                assert_eq!(MOTORS[j].effort, motor.effort);
            }
        }
    }
}

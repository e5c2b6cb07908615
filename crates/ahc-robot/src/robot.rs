//! The paper's 20-DoF Unitree G1: joint names in paper order, their place in the robot's 29-motor
//! order, motor limits, armature and the PD gain group of each joint.
//!
//! Paper order is the robot's motor order without the waist (motors 12-14) and the wrists
//! (motors 19-21, 26-28): left leg 0-5, right leg 6-11, left arm 12-15, right arm 16-19.
//! Everything else in ahc indexes joints through this table, never through magic numbers.
//!
//! Sources (facts, see `shared/design/reference-facts.md`): motor order and effort / velocity
//! limits from Unitree's G1 description; rotor armature from the motor specs that mjlab's G1
//! constants list (reflected inertia of the two-stage planetary gearboxes; ankles count two 5020
//! motors through their linkage). Joint ranges are read from the compiled model.

use serde::{Deserialize, Serialize};

/// Number of actuated joints of the paper's G1.
pub const NUM_JOINTS: usize = 20;
/// Number of motors on the real robot (the 29-DoF G1).
pub const NUM_MOTORS: usize = 29;

/// The PD gain group of a joint (the paper's table "PD gains").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainGroup {
    Hip,
    Knee,
    Ankle,
    Shoulder,
    Elbow,
}

/// Which side of the body a joint is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// A motor type of the G1: reflected inertia and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motor {
    /// Reflected rotor inertia at the joint [kg m^2].
    pub armature: f64,
    /// Peak torque [N m].
    pub effort: f64,
    /// Velocity limit [rad/s].
    pub velocity: f64,
}

/// Unitree 7520-14 (hip pitch, hip yaw).
pub const MOTOR_7520_14: Motor = Motor {
    armature: 0.010_177_520,
    effort: 88.0,
    velocity: 32.0,
};
/// Unitree 7520-22 (knee).
pub const MOTOR_7520_22: Motor = Motor {
    armature: 0.025_101_925,
    effort: 139.0,
    velocity: 20.0,
};
/// Hip roll: mjlab models it as a 7520-22 (armature used here), Unitree's URDF limits it to
/// 88 N m and 32 rad/s (used here: the issue asks for the URDF's joint effort limits).
pub const MOTOR_HIP_ROLL: Motor = Motor {
    armature: 0.025_101_925,
    effort: 88.0,
    velocity: 32.0,
};
/// Unitree 5020 (shoulders, elbow).
pub const MOTOR_5020: Motor = Motor {
    armature: 0.003_609_725,
    effort: 25.0,
    velocity: 37.0,
};
/// Two 5020 motors driving an ankle joint through its linkage.
pub const MOTOR_ANKLE: Motor = Motor {
    armature: 2.0 * 0.003_609_725,
    effort: 50.0,
    velocity: 37.0,
};

/// The pitch [rad] of each hip roll link's frame in its hip pitch link (mjlab's `g1.xml`:
/// quat (0.996179, 0, -0.0873386, 0), a rotation of -2 asin(0.0873386) about y); the knee
/// link turns back by the same angle in the hip yaw link. The shin (knee to ankle pitch
/// joint, 0.30 m) runs along the knee link's -z axis. [`crate::pd::shin_uprightness`] reads
/// the legs' kinematics from these.
pub const THIGH_PITCH_OFFSET: f64 = 0.174_910;

/// One actuated joint of the paper's G1.
#[derive(Clone, Copy, Debug)]
pub struct JointInfo {
    /// MuJoCo joint name in mjlab's `g1.xml`.
    pub name: &'static str,
    /// Index in the robot's 29-motor order (Unitree's low-level interface).
    pub motor_index: usize,
    pub side: Side,
    pub group: GainGroup,
    pub motor: Motor,
}

const fn j(
    name: &'static str,
    motor_index: usize,
    side: Side,
    group: GainGroup,
    motor: Motor,
) -> JointInfo {
    JointInfo {
        name,
        motor_index,
        side,
        group,
        motor,
    }
}

use GainGroup::*;
use Side::*;

/// The 20 joints in paper order.
pub const JOINTS: [JointInfo; NUM_JOINTS] = [
    j("left_hip_pitch_joint", 0, Left, Hip, MOTOR_7520_14),
    j("left_hip_roll_joint", 1, Left, Hip, MOTOR_HIP_ROLL),
    j("left_hip_yaw_joint", 2, Left, Hip, MOTOR_7520_14),
    j("left_knee_joint", 3, Left, Knee, MOTOR_7520_22),
    j("left_ankle_pitch_joint", 4, Left, Ankle, MOTOR_ANKLE),
    j("left_ankle_roll_joint", 5, Left, Ankle, MOTOR_ANKLE),
    j("right_hip_pitch_joint", 6, Right, Hip, MOTOR_7520_14),
    j("right_hip_roll_joint", 7, Right, Hip, MOTOR_HIP_ROLL),
    j("right_hip_yaw_joint", 8, Right, Hip, MOTOR_7520_14),
    j("right_knee_joint", 9, Right, Knee, MOTOR_7520_22),
    j("right_ankle_pitch_joint", 10, Right, Ankle, MOTOR_ANKLE),
    j("right_ankle_roll_joint", 11, Right, Ankle, MOTOR_ANKLE),
    j("left_shoulder_pitch_joint", 15, Left, Shoulder, MOTOR_5020),
    j("left_shoulder_roll_joint", 16, Left, Shoulder, MOTOR_5020),
    j("left_shoulder_yaw_joint", 17, Left, Shoulder, MOTOR_5020),
    j("left_elbow_joint", 18, Left, Elbow, MOTOR_5020),
    j(
        "right_shoulder_pitch_joint",
        22,
        Right,
        Shoulder,
        MOTOR_5020,
    ),
    j("right_shoulder_roll_joint", 23, Right, Shoulder, MOTOR_5020),
    j("right_shoulder_yaw_joint", 24, Right, Shoulder, MOTOR_5020),
    j("right_elbow_joint", 25, Right, Elbow, MOTOR_5020),
];

/// Joints of the 29-DoF model that the paper locks (deleted from the model, their bodies fused).
pub const LOCKED_JOINTS: [&str; 9] = [
    "waist_yaw_joint",
    "waist_roll_joint",
    "waist_pitch_joint",
    "left_wrist_roll_joint",
    "left_wrist_pitch_joint",
    "left_wrist_yaw_joint",
    "right_wrist_roll_joint",
    "right_wrist_pitch_joint",
    "right_wrist_yaw_joint",
];

/// Bodies whose joints are locked; `<exclude>` pairs naming them must go before fusing.
pub const LOCKED_BODIES: [&str; 9] = [
    "waist_yaw_link",
    "waist_roll_link",
    "torso_link",
    "left_wrist_roll_link",
    "left_wrist_pitch_link",
    "left_wrist_yaw_link",
    "right_wrist_roll_link",
    "right_wrist_pitch_link",
    "right_wrist_yaw_link",
];

/// Named bodies, geoms and sites the rest of ahc reads.
pub mod names {
    /// Floating base body (free joint), the paper's "base".
    pub const PELVIS: &str = "pelvis";
    /// Foot bodies (ankle roll links), left then right.
    pub const FEET: [&str; 2] = ["left_ankle_roll_link", "right_ankle_roll_link"];
    /// Thigh bodies (hip yaw links, which carry the thigh capsules), left then right.
    pub const THIGHS: [&str; 2] = ["left_hip_yaw_link", "right_hip_yaw_link"];
    /// Sites under the soles, left then right.
    pub const FOOT_SITES: [&str; 2] = ["left_foot", "right_foot"];
    /// Collision sphere of the head; its centre height is the "head height".
    pub const HEAD_GEOM: &str = "head_collision";
    /// IMU site on the pelvis.
    pub const IMU_SITE: &str = "imu_in_pelvis";
    /// Prefix of the 7 sole capsules of each foot.
    pub const FOOT_GEOM_PREFIXES: [&str; 2] = ["left_foot", "right_foot"];
}

/// Index in paper order of the joint called `name`.
pub fn joint_index(name: &str) -> Option<usize> {
    JOINTS.iter().position(|j| j.name == name)
}

/// Indices in paper order of the joints of one gain group.
pub fn joints_of(group: GainGroup) -> impl Iterator<Item = usize> {
    JOINTS
        .iter()
        .enumerate()
        .filter(move |(_, j)| j.group == group)
        .map(|(i, _)| i)
}

/// Effort limits [N m] in paper order.
pub fn effort_limits() -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| JOINTS[i].motor.effort)
}

/// Motor no-load speeds [rad/s] in paper order.
pub fn velocity_limits() -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| JOINTS[i].motor.velocity)
}

/// Maps a vector in paper order into the robot's 29-motor order; locked motors get `fill`.
pub fn to_motor_order<T: Copy>(paper: &[T; NUM_JOINTS], fill: T) -> [T; NUM_MOTORS] {
    let mut motors = [fill; NUM_MOTORS];
    for (i, j) in JOINTS.iter().enumerate() {
        motors[j.motor_index] = paper[i];
    }
    motors
}

/// Takes the 20 paper joints out of a vector in the robot's 29-motor order.
pub fn from_motor_order<T: Copy>(motors: &[T; NUM_MOTORS]) -> [T; NUM_JOINTS] {
    std::array::from_fn(|i| motors[JOINTS[i].motor_index])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_order_is_motor_order_without_waist_and_wrists() {
        let motors: Vec<usize> = JOINTS.iter().map(|j| j.motor_index).collect();
        let expected: Vec<usize> = (0..12).chain(15..19).chain(22..26).collect();
        assert_eq!(motors, expected);
    }

    #[test]
    fn motor_order_round_trip() {
        let paper: [usize; NUM_JOINTS] = std::array::from_fn(|i| i + 1);
        let motors = to_motor_order(&paper, 0);
        assert_eq!(motors[12], 0, "waist yaw is locked");
        assert_eq!(motors[15], 13, "left shoulder pitch is paper joint 12");
        assert_eq!(from_motor_order(&motors), paper);
    }

    #[test]
    fn groups_cover_the_paper_table() {
        assert_eq!(joints_of(Hip).count(), 6);
        assert_eq!(joints_of(Knee).count(), 2);
        assert_eq!(joints_of(Ankle).count(), 4);
        assert_eq!(joints_of(Shoulder).count(), 6);
        assert_eq!(joints_of(Elbow).count(), 2);
    }
}

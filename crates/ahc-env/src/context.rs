//! What a reward term sees of one env after a policy step: the simulator's state plus what the
//! environment tracks (actions, command, feet air time, heights above the terrain).
//!
//! Units SI, angles in radians, joint vectors in paper order (see `ahc_sim::robot::JOINTS`).
//! Frames: `s.base_lin_vel`, `s.base_ang_vel`, `s.gravity` are in the base frame; positions,
//! foot velocities and contact forces in the world frame.

use ahc_sim::{NUM_JOINTS, RobotState};

/// Fixed facts about the robot that terms need (built once per env set-up).
#[derive(Clone, Debug)]
pub struct RobotInfo {
    /// Default joint angles [rad].
    pub default_q: [f64; NUM_JOINTS],
    /// Soft joint position limits [rad] (the model's range shrunk about its middle by
    /// `soft_limit_factor`, legged_gym's convention).
    pub soft_q_limits: [[f64; 2]; NUM_JOINTS],
    /// Joint velocity limits [rad/s], times the soft limit factor.
    pub soft_qd_limits: [f64; NUM_JOINTS],
    /// Torque limits [N m], times the soft limit factor.
    pub soft_tau_limits: [f64; NUM_JOINTS],
    /// Paper-order indices of the hip joints (pitch, roll, yaw of both legs).
    pub hips: Vec<usize>,
    /// Hip roll and yaw only (what HoST's style term bands).
    pub hip_roll_yaw: Vec<usize>,
    /// Knee joints, left then right.
    pub knees: [usize; 2],
    /// Shoulder roll joints, left then right.
    pub shoulder_rolls: [usize; 2],
    /// All arm joints (shoulders and elbows).
    pub arms: Vec<usize>,
    /// Robot mass [kg].
    pub mass: f64,
}

/// Foot contact bookkeeping, updated by the environment before the terms run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FeetState {
    /// Foot touches the ground this step (vertical force above the threshold).
    pub contact: [bool; 2],
    /// Foot touched down this step after being in the air.
    pub first_contact: [bool; 2],
    /// Time in the air [s] up to this step; on a first contact, the length of the swing.
    pub air_time: [f64; 2],
}

/// One env's view for reward terms, after the step `t`.
pub struct StepContext<'a> {
    /// Simulator state after the step.
    pub s: &'a RobotState,
    pub robot: &'a RobotInfo,
    /// Action a_t (policy units; the PD target is `q_default + alpha * a`).
    pub action: &'a [f64; NUM_JOINTS],
    /// Action a_{t-1}.
    pub last_action: &'a [f64; NUM_JOINTS],
    /// Action a_{t-2}.
    pub last_last_action: &'a [f64; NUM_JOINTS],
    /// Velocity command: vx, vy [m/s] in the base's heading frame, wz [rad/s].
    pub command: [f64; 3],
    pub feet: &'a FeetState,
    /// Base height above the terrain under it [m].
    pub base_height: f64,
    /// Head height above the terrain under the base [m].
    pub head_height: f64,
    /// Foot (sole site) heights above the terrain under each foot [m].
    pub feet_height: [f64; 2],
    /// Number of penalized bodies (task config, e.g. thighs, shins, pelvis) touching anything.
    pub collisions: u32,
    /// Recover: the base fell below `recover.fall_base_height` this step after the head had
    /// reached `recover.terms.head_height_min` (the recovery evaluation's failure); false for
    /// walk.
    pub fell_after_standing: bool,
    /// Policy step [s].
    pub dt: f64,
}

impl RobotInfo {
    /// Builds the table from the paper-order joint ranges [rad] and default pose [rad];
    /// `soft_limit_factor` in (0, 1] shrinks position, velocity and torque limits (legged_gym's
    /// `soft_dof_pos_limit`, 0.9 is usual).
    pub fn new(
        default_q: [f64; NUM_JOINTS],
        range: [[f64; 2]; NUM_JOINTS],
        soft_limit_factor: f64,
        mass: f64,
    ) -> Self {
        use ahc_sim::robot::{GainGroup, JOINTS};
        let k = soft_limit_factor;
        let soft_q_limits = std::array::from_fn(|i| {
            let [lo, hi] = range[i];
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo) * k);
            [mid - half, mid + half]
        });
        let name_has = |i: usize, s: &str| JOINTS[i].name.contains(s);
        let of = |g: GainGroup| {
            (0..NUM_JOINTS)
                .filter(|&i| JOINTS[i].group == g)
                .collect::<Vec<_>>()
        };
        let knees = of(GainGroup::Knee);
        let shoulder_rolls: Vec<usize> = (0..NUM_JOINTS)
            .filter(|&i| name_has(i, "shoulder_roll"))
            .collect();
        Self {
            default_q,
            soft_q_limits,
            soft_qd_limits: std::array::from_fn(|i| JOINTS[i].motor.velocity * k),
            soft_tau_limits: std::array::from_fn(|i| JOINTS[i].motor.effort * k),
            hips: of(GainGroup::Hip),
            hip_roll_yaw: (0..NUM_JOINTS)
                .filter(|&i| name_has(i, "hip_roll") || name_has(i, "hip_yaw"))
                .collect(),
            knees: [knees[0], knees[1]],
            shoulder_rolls: [shoulder_rolls[0], shoulder_rolls[1]],
            arms: (0..NUM_JOINTS)
                .filter(|&i| matches!(JOINTS[i].group, GainGroup::Shoulder | GainGroup::Elbow))
                .collect(),
            mass,
        }
    }
}

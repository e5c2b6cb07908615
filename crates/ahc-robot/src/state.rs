//! What the simulator reports about one robot after each policy step. Filled in place (no
//! allocation in the step loop); units SI, angles in radians.
//!
//! Timing: joint, base, head and foot kinematics are those at the end of the policy step.
//! Contact forces are those the solver computed in the last physics substep (one physics step,
//! `dt`, earlier), as in any simulator that reports the solver's last forces.

use crate::robot::NUM_JOINTS;

/// State of one robot, read out after each policy step.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotState {
    /// Simulated time since the last reset [s].
    pub time: f64,
    /// Base (pelvis) position, world frame [m].
    pub base_pos: [f64; 3],
    /// Base orientation, world frame, (w, x, y, z).
    pub base_quat: [f64; 4],
    /// Base linear velocity, base frame [m/s].
    pub base_lin_vel: [f64; 3],
    /// Base linear velocity, world frame [m/s].
    pub base_lin_vel_world: [f64; 3],
    /// Base angular velocity, base frame [rad/s] (what the IMU gyro measures).
    pub base_ang_vel: [f64; 3],
    /// Unit gravity direction in the base frame: (0, 0, -1) when upright.
    pub gravity: [f64; 3],
    /// Joint positions [rad], paper order.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities [rad/s], paper order.
    pub qd: [f64; NUM_JOINTS],
    /// Joint accelerations of the last substep [rad/s^2], paper order.
    pub qdd: [f64; NUM_JOINTS],
    /// Torques applied in the last substep [N m], paper order.
    pub tau: [f64; NUM_JOINTS],
    /// PD targets in force in the last substep [rad], paper order (the commanded ones, or older
    /// ones under an action delay).
    pub q_target: [f64; NUM_JOINTS],
    /// Unit gravity direction in each thigh's frame, left then right: z = -1 when the thigh
    /// hangs straight (the paper's thigh-orientation row).
    pub thigh_gravity: [[f64; 3]; 2],
    /// World z of the head sphere's centre [m].
    pub head_height: f64,
    /// Sole site positions, world frame [m], left then right.
    pub feet_pos: [[f64; 3]; 2],
    /// Sole site linear velocities, world frame [m/s], left then right.
    pub feet_vel: [[f64; 3]; 2],
    /// Contact force on each foot, world frame [N], left then right.
    pub feet_force: [[f64; 3]; 2],
    /// Contact force on each body, world frame [N], by body id (index 0, the world, stays 0).
    pub body_force: Vec<[f64; 3]>,
    /// Number of contacts touching each body, by body id (with the ground or another body).
    pub body_contacts: Vec<u16>,
    /// Of `body_contacts`, those with the ground (the world body), by body id.
    pub body_ground_contacts: Vec<u16>,
    /// Number of contacts in the scene.
    pub ncon: usize,
}

impl RobotState {
    pub fn new(nbody: usize) -> Self {
        Self {
            base_quat: [1.0, 0.0, 0.0, 0.0],
            gravity: [0.0, 0.0, -1.0],
            body_force: vec![[0.0; 3]; nbody],
            body_contacts: vec![0; nbody],
            body_ground_contacts: vec![0; nbody],
            ..Self::default()
        }
    }

    /// Whether a foot touches anything (a contact with a normal force above `threshold` [N]).
    pub fn foot_in_contact(&self, foot: usize, threshold: f64) -> bool {
        self.feet_force[foot][2].abs() > threshold
    }
}

/// Where a robot is put on reset.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResetState {
    /// Base position, world frame [m].
    pub base_pos: [f64; 3],
    /// Base orientation (w, x, y, z); normalized on use.
    pub base_quat: [f64; 4],
    /// Base velocity: linear (world frame) [m/s], then angular (base frame) [rad/s].
    pub base_vel: [f64; 6],
    /// Joint positions [rad], paper order.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities [rad/s], paper order.
    pub qd: [f64; NUM_JOINTS],
}

impl ResetState {
    /// Standing upright in `pose` with the base `height` above `origin`.
    pub fn standing(origin: [f64; 3], height: f64, pose: [f64; NUM_JOINTS]) -> Self {
        Self {
            base_pos: [origin[0], origin[1], origin[2] + height],
            base_quat: [1.0, 0.0, 0.0, 0.0],
            base_vel: [0.0; 6],
            q: pose,
            qd: [0.0; NUM_JOINTS],
        }
    }

    /// The robot where and as it moves now: a reset to it continues from this state (base
    /// velocity as [`Self::base_vel`] has it: linear in the world frame, angular in the base's).
    pub fn from_state(st: &RobotState) -> Self {
        let (v, w) = (st.base_lin_vel_world, st.base_ang_vel);
        Self {
            base_pos: st.base_pos,
            base_quat: st.base_quat,
            base_vel: [v[0], v[1], v[2], w[0], w[1], w[2]],
            q: st.q,
            qd: st.qd,
        }
    }
}

//! A constructed env state for term tests: the G1 standing in its default pose at rest, with
//! every field set to a known value; tests change the fields they exercise.

use ahc_sim::{NUM_JOINTS, RobotState};

use crate::context::{FeetState, RobotInfo, StepContext};

/// The G1 joint ranges [rad] (Unitree's URDF), paper order, as printed (not multiples of pi).
#[allow(clippy::approx_constant)]
pub const RANGES: [[f64; 2]; NUM_JOINTS] = [
    [-2.5307, 2.8798],
    [-0.5236, 2.9671],
    [-2.7576, 2.7576],
    [-0.087267, 2.8798],
    [-0.87267, 0.5236],
    [-0.2618, 0.2618],
    [-2.5307, 2.8798],
    [-2.9671, 0.5236],
    [-2.7576, 2.7576],
    [-0.087267, 2.8798],
    [-0.87267, 0.5236],
    [-0.2618, 0.2618],
    [-3.0892, 2.6704],
    [-1.5882, 2.2515],
    [-2.618, 2.618],
    [-1.0472, 2.0944],
    [-3.0892, 2.6704],
    [-2.2515, 1.5882],
    [-2.618, 2.618],
    [-1.0472, 2.0944],
];

/// Everything a [`StepContext`] borrows, owned, so a test can edit it.
pub struct Fixture {
    pub s: RobotState,
    pub robot: RobotInfo,
    pub action: [f64; NUM_JOINTS],
    pub last_action: [f64; NUM_JOINTS],
    pub last_last_action: [f64; NUM_JOINTS],
    pub command: [f64; 3],
    pub feet: FeetState,
    pub base_height: f64,
    pub head_height: f64,
    pub feet_height: [f64; 2],
    pub collisions: u32,
    pub fell_after_standing: bool,
    pub dt: f64,
}

impl Fixture {
    /// Standing still, upright, in the default pose (all q = 0 except the defaults below), feet
    /// flat on the ground each carrying half of the 33.34 kg robot, zero actions and command.
    pub fn standing() -> Self {
        let mut default_q = [0.0; NUM_JOINTS];
        for (i, v) in [
            (0, -0.312),
            (6, -0.312),
            (3, 0.669),
            (9, 0.669),
            (4, -0.363),
            (10, -0.363),
            (12, 0.2),
            (16, 0.2),
            (13, 0.2),
            (17, -0.2),
            (15, 0.6),
            (19, 0.6),
        ] {
            default_q[i] = v;
        }
        let robot = RobotInfo::new(default_q, RANGES, 0.9, 33.34);
        let mut s = RobotState::new(22);
        s.base_pos = [0.0, 0.0, 0.76];
        s.q = default_q;
        s.q_target = default_q;
        s.head_height = 1.2;
        s.feet_pos = [[0.0, 0.12, 0.0], [0.0, -0.12, 0.0]];
        s.feet_force = [[0.0, 0.0, 163.5], [0.0, 0.0, 163.5]];
        s.thigh_gravity = [[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]];
        Self {
            s,
            robot,
            action: [0.0; NUM_JOINTS],
            last_action: [0.0; NUM_JOINTS],
            last_last_action: [0.0; NUM_JOINTS],
            command: [0.0; 3],
            feet: FeetState {
                contact: [true, true],
                first_contact: [false, false],
                air_time: [0.0, 0.0],
            },
            base_height: 0.76,
            head_height: 1.2,
            feet_height: [0.0, 0.0],
            collisions: 0,
            fell_after_standing: false,
            dt: 0.02,
        }
    }

    pub fn ctx(&self) -> StepContext<'_> {
        StepContext {
            s: &self.s,
            robot: &self.robot,
            action: &self.action,
            last_action: &self.last_action,
            last_last_action: &self.last_last_action,
            command: self.command,
            feet: &self.feet,
            base_height: self.base_height,
            head_height: self.head_height,
            feet_height: self.feet_height,
            collisions: self.collisions,
            fell_after_standing: self.fell_after_standing,
            dt: self.dt,
        }
    }
}

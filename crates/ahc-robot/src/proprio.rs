//! The policy's proprioceptive observation, defined once for training and the robot.
//!
//! # Proprioception (paper: 69 values), `[f32; 69]`
//! | slice | what | unit before scaling | scale (default) |
//! |---|---|---|---|
//! | 0..3 | base angular velocity, base frame | rad/s | 0.25 |
//! | 3..6 | unit gravity, base frame | - | 1 |
//! | 6..9 | command vx, vy, wz | m/s, m/s, rad/s | 2, 2, 0.25 |
//! | 9..29 | q - q_default, paper order | rad | 1 |
//! | 29..49 | qd, paper order | rad/s | 0.05 |
//! | 49..69 | last action a_{t-1} | policy units | 1 |
//!
//! The privileged observation (teachers and critics only) is the env's (`ahc_env::obs`).

use crate::robot::NUM_JOINTS;
use crate::state::RobotState;
use serde::{Deserialize, Serialize};

/// Length of the proprioceptive observation.
pub const PROPRIO_DIM: usize = 9 + 3 * NUM_JOINTS;

/// The named slices of the proprioception (for `ahc env` and for deployment checks).
pub const PROPRIO_LAYOUT: [(&str, usize); 6] = [
    ("base_ang_vel", 3),
    ("gravity", 3),
    ("command", 3),
    ("joint_pos", 20),
    ("joint_vel", 20),
    ("last_action", 20),
];
/// Where the slice `name` of `layout` starts: the sum of the lengths before it. Evaluated at
/// compile time for the writers' offsets, so the layout table is the one source of them (a
/// name missing from the table fails the build).
pub const fn slice_start(layout: &[(&str, usize)], name: &str) -> usize {
    const fn same(a: &str, b: &str) -> bool {
        let (a, b) = (a.as_bytes(), b.as_bytes());
        if a.len() != b.len() {
            return false;
        }
        let mut i = 0;
        while i < a.len() {
            if a[i] != b[i] {
                return false;
            }
            i += 1;
        }
        true
    }
    let (mut at, mut i) = (0, 0);
    while i < layout.len() {
        if same(layout[i].0, name) {
            return at;
        }
        at += layout[i].1;
        i += 1;
    }
    panic!("no slice of that name in the layout")
}

/// The proprioception's slices by their start ([`PROPRIO_LAYOUT`]).
const ANG_VEL: usize = slice_start(&PROPRIO_LAYOUT, "base_ang_vel");
const GRAVITY: usize = slice_start(&PROPRIO_LAYOUT, "gravity");
const COMMAND: usize = slice_start(&PROPRIO_LAYOUT, "command");
const JOINT_POS: usize = slice_start(&PROPRIO_LAYOUT, "joint_pos");
const JOINT_VEL: usize = slice_start(&PROPRIO_LAYOUT, "joint_vel");
const LAST_ACTION: usize = slice_start(&PROPRIO_LAYOUT, "last_action");

/// Indices of the last action (`PROPRIO_LAYOUT`'s `last_action`) in a row that starts with
/// `blocks` proprioceptive observations (a teacher's actor row: the history and the current
/// observation, `history_len + 1`; a critic row: 1), whatever follows them.
pub fn last_action_slots(blocks: usize) -> impl Iterator<Item = usize> {
    (0..blocks)
        .flat_map(|b| b * PROPRIO_DIM + LAST_ACTION..b * PROPRIO_DIM + LAST_ACTION + NUM_JOINTS)
}

/// Observation scales (legged_gym's defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ObsScales {
    /// Base angular velocity [per rad/s].
    pub ang_vel: f64,
    /// Command linear velocity [per m/s].
    pub command_lin: f64,
    /// Command yaw rate [per rad/s].
    pub command_yaw: f64,
    /// Joint position offset [per rad].
    pub joint_pos: f64,
    /// Joint velocity [per rad/s].
    pub joint_vel: f64,
    /// Base linear velocity in the privileged part [per m/s].
    pub lin_vel: f64,
}

impl Default for ObsScales {
    fn default() -> Self {
        Self {
            ang_vel: 0.25,
            command_lin: 2.0,
            command_yaw: 0.25,
            joint_pos: 1.0,
            joint_vel: 0.05,
            lin_vel: 2.0,
        }
    }
}

/// Uniform noise half-widths added to the proprioception, in the unscaled units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ObsNoise {
    /// Off switch for all of it.
    pub enabled: bool,
    /// Base angular velocity [rad/s].
    pub ang_vel: f64,
    /// Gravity direction [-].
    pub gravity: f64,
    /// Joint position [rad].
    pub joint_pos: f64,
    /// Joint velocity [rad/s].
    pub joint_vel: f64,
}

impl Default for ObsNoise {
    fn default() -> Self {
        Self {
            enabled: true,
            ang_vel: 0.2,
            gravity: 0.05,
            joint_pos: 0.01,
            joint_vel: 1.5,
        }
    }
}

// Every argument is a distinct input that deployment also has; a bundle struct would only
// rename them.
#[allow(clippy::too_many_arguments)]
/// Writes the 69-dim proprioception. `noise` holds one uniform sample in [-1, 1] per entry
/// (zeros for none); it is multiplied by the noise widths here.
pub fn write_proprio(
    s: &RobotState,
    command: &[f64; 3],
    last_action: &[f64; NUM_JOINTS],
    default_q: &[f64; NUM_JOINTS],
    scales: &ObsScales,
    noise: &ObsNoise,
    unit_noise: &[f64; PROPRIO_DIM],
    out: &mut [f32],
) {
    debug_assert_eq!(out.len(), PROPRIO_DIM);
    let n = |i: usize, width: f64| {
        if noise.enabled {
            unit_noise[i] * width
        } else {
            0.0
        }
    };
    for k in 0..3 {
        let (a, g) = (ANG_VEL + k, GRAVITY + k);
        out[a] = ((s.base_ang_vel[k] + n(a, noise.ang_vel)) * scales.ang_vel) as f32;
        out[g] = (s.gravity[k] + n(g, noise.gravity)) as f32;
    }
    out[COMMAND] = (command[0] * scales.command_lin) as f32;
    out[COMMAND + 1] = (command[1] * scales.command_lin) as f32;
    out[COMMAND + 2] = (command[2] * scales.command_yaw) as f32;
    for i in 0..NUM_JOINTS {
        let (p, v) = (JOINT_POS + i, JOINT_VEL + i);
        out[p] = ((s.q[i] - default_q[i] + n(p, noise.joint_pos)) * scales.joint_pos) as f32;
        out[v] = ((s.qd[i] + n(v, noise.joint_vel)) * scales.joint_vel) as f32;
        out[LAST_ACTION + i] = last_action[i] as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_start_where_the_table_says() {
        assert_eq!([ANG_VEL, GRAVITY, COMMAND], [0, 3, 6]);
        assert_eq!([JOINT_POS, JOINT_VEL, LAST_ACTION], [9, 29, 49]);
        assert_eq!(slice_start(&[("a", 2), ("bb", 5), ("b", 1)], "b"), 7);
    }

    #[test]
    fn the_layout_adds_up_to_the_papers_69() {
        assert_eq!(PROPRIO_DIM, 69, "the paper's 69");
        assert_eq!(
            PROPRIO_LAYOUT.iter().map(|(_, n)| n).sum::<usize>(),
            PROPRIO_DIM
        );
    }

    #[test]
    fn proprio_worked_example() {
        let mut s = RobotState::new(2);
        s.base_ang_vel = [0.4, 0.0, -1.0];
        s.q[3] = 0.7;
        s.qd[3] = 2.0;
        let default_q = {
            let mut d = [0.0; NUM_JOINTS];
            d[3] = 0.669;
            d
        };
        let mut last = [0.0; NUM_JOINTS];
        last[19] = -0.5;
        let mut out = [0.0f32; PROPRIO_DIM];
        let off = ObsNoise {
            enabled: false,
            ..ObsNoise::default()
        };
        write_proprio(
            &s,
            &[0.5, 0.0, 1.0],
            &last,
            &default_q,
            &ObsScales::default(),
            &off,
            &[0.0; PROPRIO_DIM],
            &mut out,
        );
        assert_eq!(out[0], 0.1); // 0.4 rad/s * 0.25
        assert_eq!(out[2], -0.25); // -1 rad/s * 0.25
        assert_eq!(out[5], -1.0); // upright gravity z
        assert_eq!(out[6], 1.0); // 0.5 m/s * 2
        assert_eq!(out[8], 0.25); // 1 rad/s * 0.25
        assert!((out[9 + 3] - 0.031).abs() < 1e-6); // 0.7 - 0.669
        assert!((out[29 + 3] - 0.1).abs() < 1e-6); // 2 rad/s * 0.05
        assert_eq!(out[68], -0.5);
        // Noise: a unit sample of 1 on the knee position adds the 0.01 rad width.
        let mut unit = [0.0; PROPRIO_DIM];
        unit[12] = 1.0;
        write_proprio(
            &s,
            &[0.5, 0.0, 1.0],
            &last,
            &default_q,
            &ObsScales::default(),
            &ObsNoise::default(),
            &unit,
            &mut out,
        );
        assert!((out[12] - 0.041).abs() < 1e-6);
    }
}

//! Divergence detection: every physics substep checks MuJoCo's warning counters (bad qpos, qvel,
//! qacc, ctrl: MuJoCo silently resets the data when it sees them) and every policy step checks
//! for non-finite state and implausible speeds. A diverged environment is reported and reset; the
//! process goes on.

use mujoco_rs::prelude::*;

use crate::config::DivergenceLimits;
use crate::state::RobotState;

/// Why an environment was declared diverged.
#[derive(Clone, Debug, PartialEq)]
pub enum DivergenceReason {
    /// The action had a NaN or infinite entry (index in paper order).
    NonFiniteAction { joint: usize },
    /// MuJoCo raised one of its instability warnings.
    MujocoWarning { warning: &'static str },
    /// The state read-out holds a NaN or infinity.
    NonFiniteState,
    /// A joint moved faster than the limit [rad/s].
    JointSpeed { joint: usize, speed: f64 },
    /// The base moved faster than the limit [m/s].
    BaseSpeed { speed: f64 },
    /// The base flew away from the world origin [m].
    BaseDistance { distance: f64 },
}

impl std::fmt::Display for DivergenceReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFiniteAction { joint } => write!(f, "non-finite action at joint {joint}"),
            Self::MujocoWarning { warning } => write!(f, "MuJoCo warning {warning}"),
            Self::NonFiniteState => write!(f, "non-finite state"),
            Self::JointSpeed { joint, speed } => write!(f, "joint {joint} speed {speed:.1} rad/s"),
            Self::BaseSpeed { speed } => write!(f, "base speed {speed:.1} m/s"),
            Self::BaseDistance { distance } => write!(f, "base {distance:.1} m from the origin"),
        }
    }
}

/// One divergence: which env, when, why. The env was reset right after.
#[derive(Clone, Debug, PartialEq)]
pub struct DivergenceEvent {
    pub env: usize,
    /// Policy steps taken by the batch when it happened.
    pub step: u64,
    /// Simulated time of the env since its last reset [s].
    pub time: f64,
    pub reason: DivergenceReason,
}

/// The MuJoCo warnings that mean the integration broke down.
const UNSTABLE: [(MjtWarning, &str); 4] = [
    (MjtWarning::mjWARN_BADQPOS, "bad qpos"),
    (MjtWarning::mjWARN_BADQVEL, "bad qvel"),
    (MjtWarning::mjWARN_BADQACC, "bad qacc"),
    (MjtWarning::mjWARN_BADCTRL, "bad ctrl"),
];

/// Counts of MuJoCo's instability warnings seen so far by one `MjData`.
#[derive(Clone, Copy, Debug, Default)]
pub struct WarningCounts([i32; 4]);

impl WarningCounts {
    pub fn read<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(data: &MjData<M>) -> Self {
        let w = data.warning();
        Self(std::array::from_fn(|k| w[UNSTABLE[k].0 as usize].number))
    }

    /// The first warning whose count grew since `before`.
    pub fn new_since(&self, before: &Self) -> Option<&'static str> {
        (0..UNSTABLE.len())
            .find(|&k| self.0[k] > before.0[k])
            .map(|k| UNSTABLE[k].1)
    }
}

/// Checks a read-out state against the limits.
pub fn check_state(state: &RobotState, limits: &DivergenceLimits) -> Option<DivergenceReason> {
    let finite = state
        .base_pos
        .iter()
        .chain(&state.base_quat)
        .chain(&state.base_lin_vel_world)
        .all(|v| v.is_finite())
        && state.q.iter().chain(&state.qd).all(|v| v.is_finite());
    if !finite {
        return Some(DivergenceReason::NonFiniteState);
    }
    if let Some((joint, speed)) = state
        .qd
        .iter()
        .map(|v| v.abs())
        .enumerate()
        .find(|(_, s)| *s > limits.max_joint_speed)
    {
        return Some(DivergenceReason::JointSpeed { joint, speed });
    }
    let v = state.base_lin_vel_world;
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if speed > limits.max_base_speed {
        return Some(DivergenceReason::BaseSpeed { speed });
    }
    let p = state.base_pos;
    let distance = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    if distance > limits.max_base_distance {
        return Some(DivergenceReason::BaseDistance { distance });
    }
    None
}

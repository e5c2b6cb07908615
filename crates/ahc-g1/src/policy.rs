//! What the runtime hands a policy and what it expects back.
//!
//! The policy runs at `policy_hz` (50 Hz) in Run. It sees the latest valid LowState as a
//! [`RobotObservation`] and returns joint position targets [rad] for all 29 motors in robot
//! order; the caller fills the held motors (waist, wrists) with their hold pose. An `Err`, a
//! non-finite target or one beyond the joint limits by more than `target_margin` switches the
//! robot to Damping.

use crate::motors::NUM_MOTORS;

/// The robot's state as a policy sees it, from one LowState.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotObservation {
    /// Joint positions [rad], robot order.
    pub q: [f32; NUM_MOTORS],
    /// Joint velocities [rad/s], robot order.
    pub dq: [f32; NUM_MOTORS],
    /// Pelvis IMU orientation (w, x, y, z).
    pub quaternion: [f32; 4],
    /// Pelvis IMU angular velocity [rad/s], IMU frame.
    pub gyroscope: [f32; 3],
    /// The robot's tick of this state [ms].
    pub tick: u32,
}

/// A controller that maps observations to joint position targets.
pub trait Policy {
    /// Targets [rad] for the 29 motors, or why none can be given.
    fn act(&mut self, obs: &RobotObservation) -> Result<[f32; NUM_MOTORS], String>;
}

impl<F> Policy for F
where
    F: FnMut(&RobotObservation) -> Result<[f32; NUM_MOTORS], String>,
{
    fn act(&mut self, obs: &RobotObservation) -> Result<[f32; NUM_MOTORS], String> {
        self(obs)
    }
}

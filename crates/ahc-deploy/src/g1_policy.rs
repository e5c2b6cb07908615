//! The bundle on the real G1: an `ahc_g1::Policy` over [`PolicyRuntime`].
//!
//! ```text
//! RobotObservation (29 motors, robot order; IMU quaternion w, x, y, z; gyroscope [rad/s])
//!   -> RawState: q, qd of the 20 policy joints (JOINTS[i].motor_index), quaternion, gyro
//!   -> PolicyRuntime::step(raw, command) -> targets [20] [rad]
//!   -> 29 motor targets [rad]: the 20 at JOINTS[i].motor_index, the 9 held at their pose
//! ```
//!
//! The pelvis IMU's frame is the pelvis frame (mjlab's `imu_in_pelvis` site has no rotation),
//! which is the frame of the simulator's base angular velocity. The velocity command comes from
//! a [`CommandSource`]; [`FixedCommand`] holds one from the config.

use ahc_g1::motors::{MOTORS, NUM_MOTORS};
use ahc_g1::{G1Config, Policy, RobotObservation};
use ahc_robot::JOINTS;

use crate::runtime::{PolicyRuntime, RawState};
use crate::sidecar::Sidecar;

/// Where the velocity command (vx, vy [m/s], wz [rad/s]) comes from at each policy step.
pub trait CommandSource {
    /// The command for this step.
    fn command(&mut self, obs: &RobotObservation) -> [f64; 3];
}

/// One command for the whole run (zero: stand, or recover when fallen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedCommand(pub [f64; 3]);

impl CommandSource for FixedCommand {
    fn command(&mut self, _obs: &RobotObservation) -> [f64; 3] {
        self.0
    }
}

/// The 20 policy joints of a robot observation, in paper order.
pub fn raw_state_from_observation(obs: &RobotObservation) -> RawState {
    RawState {
        base_quat: obs.quaternion.map(f64::from),
        base_ang_vel: obs.gyroscope.map(f64::from),
        q: std::array::from_fn(|i| f64::from(obs.q[JOINTS[i].motor_index])),
        qd: std::array::from_fn(|i| f64::from(obs.dq[JOINTS[i].motor_index])),
    }
}

/// The bundle's policy driving the G1.
pub struct G1Policy<C: CommandSource> {
    runtime: PolicyRuntime,
    commands: C,
    /// Targets of the held motors (their hold pose); the policy's slots are overwritten.
    hold: [f32; NUM_MOTORS],
}

impl<C: CommandSource> G1Policy<C> {
    /// `runtime` from the bundle whose `sidecar` gives the hold pose of the 9 held motors.
    pub fn new(runtime: PolicyRuntime, sidecar: &Sidecar, commands: C) -> Self {
        let mut hold = [0.0; NUM_MOTORS];
        for h in &sidecar.held {
            if let Some(t) = hold.get_mut(h.motor_index) {
                *t = h.pose as f32;
            }
        }
        for (j, joint) in JOINTS.iter().zip(&sidecar.joints) {
            hold[j.motor_index] = joint.default_q as f32;
        }
        Self {
            runtime,
            commands,
            hold,
        }
    }

    /// The runtime (its last input row, action and targets).
    pub fn runtime(&self) -> &PolicyRuntime {
        &self.runtime
    }
}

impl<C: CommandSource> Policy for G1Policy<C> {
    fn act(&mut self, obs: &RobotObservation) -> Result<[f32; NUM_MOTORS], String> {
        let raw = raw_state_from_observation(obs);
        let command = self.commands.command(obs);
        let targets = self
            .runtime
            .step(&raw, command)
            .map_err(|e| format!("tick {}: {e}", obs.tick))?;
        let mut out = self.hold;
        for (j, &t) in JOINTS.iter().zip(targets.iter()) {
            out[j.motor_index] = t as f32;
        }
        Ok(out)
    }
}

/// The robot config of a bundle: gains and default pose of the 20 policy joints from the
/// sidecar (what the policy was trained with), the held motors' pose and gains from its
/// `held` list, joint and torque limits from the URDF table (`ahc_g1::motors::MOTORS`), the
/// policy rate from the sidecar; everything else `G1Config::default()`. Validate before use.
pub fn g1_config_from_sidecar(sidecar: &Sidecar) -> G1Config {
    let mut c = G1Config::default();
    for (j, joint) in JOINTS.iter().zip(&sidecar.joints) {
        let m = j.motor_index;
        c.default_pose[m] = joint.default_q as f32;
        c.kp[m] = joint.kp as f32;
        c.kd[m] = joint.kd as f32;
    }
    for h in &sidecar.held {
        if h.motor_index < NUM_MOTORS {
            c.default_pose[h.motor_index] = h.pose as f32;
            c.kp[h.motor_index] = h.kp as f32;
            c.kd[h.motor_index] = h.kd as f32;
        }
    }
    c.joint_limits = MOTORS.map(|m| m.range);
    c.torque_limits = MOTORS.map(|m| m.effort);
    c.policy_hz = sidecar.policy_hz as f32;
    c
}

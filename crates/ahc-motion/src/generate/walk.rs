//! A periodic kinematic walk around the ahc standing pose (knees bent, see
//! [`crate::limits::default_pose`]).
//!
//! Gait phase `phi = 2 pi f t` with stride frequency `f` [Hz] (one stride = a left and a right
//! step) rising with speed. Left leg (the right one half a stride later):
//! - hip pitch `q0 - A_hip sin(phi)` (negative = thigh forward): the leg swings forward while
//!   `cos(phi) > 0`;
//! - knee `q0 + A_knee max(0, cos phi)^2`: bent in swing, at its default in stance;
//! - ankle pitch `q0 - dhip - k dknee`: sole parallel to the pelvis in stance (`k = 1` would be
//!   flat; `k = 0.4` in swing lifts the toes without leaving the range);
//! - a small hip roll with the ankle roll undoing it.
//!
//! The arms swing opposite to the legs (left shoulder pitch with the right hip), the elbow
//! bending a little as its arm comes forward. The root moves forward at the speed, sways
//! sideways over the stance foot, bobs twice per stride and yaws with the hips.

use std::f64::consts::TAU;

use ahc_sim::robot::joint_index;

use super::{Frame, sample_clip};
use crate::clip::MotionClip;
use crate::limits::{default_pose, standing_height};
use crate::quat;

/// Fastest walk [m/s] the generator accepts.
pub const MAX_WALK_SPEED: f64 = 1.5;
/// Hip-to-ankle distance [m] used to turn stride length into hip swing.
const LEG_LENGTH: f64 = 0.6;
/// Share of a stride a foot spends on the ground.
const STANCE_SHARE: f64 = 0.6;

/// Parameters of one walk; [`GaitParams::for_speed`] derives them from the speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitParams {
    /// Forward speed [m/s].
    pub speed: f64,
    /// Stride frequency [Hz] (a left and a right step per stride).
    pub stride_hz: f64,
    /// Hip pitch amplitude [rad].
    pub hip_pitch: f64,
    /// Extra knee bend at mid-swing [rad].
    pub knee: f64,
    /// Share of the swing knee bend the ankle pitch takes back (1 = sole kept parallel).
    pub ankle_follow: f64,
    /// Hip roll amplitude [rad] (the ankle roll undoes it).
    pub hip_roll: f64,
    /// Shoulder pitch amplitude [rad].
    pub arm: f64,
    /// Elbow bend per rad of forward arm swing.
    pub elbow_follow: f64,
    /// Sideways sway of the root [m].
    pub sway: f64,
    /// Vertical bob of the root [m].
    pub bob: f64,
    /// Root yaw amplitude [rad].
    pub yaw: f64,
}

impl GaitParams {
    /// A walk at `speed` [m/s]: stride frequency `0.8 + 0.5 v` Hz, hip swing from the stride
    /// length `v / f` (the foot covers `STANCE_SHARE` of it under a 0.6 m leg), knee, arm swing
    /// and yaw growing with speed.
    ///
    /// # Panics
    /// When `speed` is outside `[0, MAX_WALK_SPEED]`.
    pub fn for_speed(speed: f64) -> Self {
        assert!(
            (0.0..=MAX_WALK_SPEED).contains(&speed),
            "walk speed {speed} m/s outside [0, {MAX_WALK_SPEED}]"
        );
        let stride_hz = 0.8 + 0.5 * speed;
        let stride = speed / stride_hz;
        Self {
            speed,
            stride_hz,
            hip_pitch: (0.5 * STANCE_SHARE * stride / LEG_LENGTH).atan(),
            knee: 0.25 + 0.45 * speed.min(1.0),
            ankle_follow: 0.4,
            hip_roll: 0.04,
            arm: 0.1 + 0.25 * speed.min(1.0),
            elbow_follow: 0.4,
            sway: 0.02,
            bob: 0.008,
            yaw: 0.08 * speed.min(1.0),
        }
    }

    /// Stride period [s].
    pub fn period(&self) -> f64 {
        1.0 / self.stride_hz
    }

    /// The pose at time `t` [s].
    pub fn frame_at(&self, t: f64) -> Frame {
        let q0 = default_pose();
        let mut q = q0;
        let phi = TAU * self.stride_hz * t;
        let legs = [("left", phi), ("right", phi + std::f64::consts::PI)];
        for (side, p) in legs {
            let idx = |joint: &str| joint_index(&format!("{side}_{joint}_joint")).unwrap();
            let (hp, kn, ap) = (idx("hip_pitch"), idx("knee"), idx("ankle_pitch"));
            let d_hip = -self.hip_pitch * p.sin();
            let d_knee = self.knee * p.cos().max(0.0).powi(2);
            q[hp] = q0[hp] + d_hip;
            q[kn] = q0[kn] + d_knee;
            q[ap] = q0[ap] - d_hip - self.ankle_follow * d_knee;
            // Abduction is +roll on the left leg, -roll on the right: the same roll sign on both
            // tilts the legs together under a swaying pelvis.
            let roll = self.hip_roll * phi.cos();
            q[idx("hip_roll")] = q0[idx("hip_roll")] + roll;
            q[idx("ankle_roll")] = q0[idx("ankle_roll")] - roll;
        }
        // Arms: each swings with the opposite leg (negative shoulder pitch = forward).
        let arms = [("left", 1.0), ("right", -1.0)];
        for (side, sign) in arms {
            let sp = joint_index(&format!("{side}_shoulder_pitch_joint")).unwrap();
            let el = joint_index(&format!("{side}_elbow_joint")).unwrap();
            let d = sign * self.arm * phi.sin();
            q[sp] = q0[sp] + d;
            q[el] = q0[el] - self.elbow_follow * d;
        }
        let root_pos = [
            self.speed * t,
            -self.sway * phi.cos(),
            standing_height() - self.bob + self.bob * (2.0 * phi).cos(),
        ];
        let root_quat_xyzw = quat::from_axis_angle([0.0, 0.0, 1.0], -self.yaw * phi.sin());
        Frame {
            root_pos,
            root_quat_xyzw,
            joints: q,
        }
    }
}

/// A walk at `speed_mps` [m/s], `duration_s` [s] long, sampled at `fps` [Hz], named
/// `walk_<speed>mps` (one decimal).
///
/// # Panics
/// When the speed is outside `[0, MAX_WALK_SPEED]` or the duration or fps is not positive.
pub fn walk_gait(speed_mps: f64, duration_s: f64, fps: f64) -> MotionClip {
    let gait = GaitParams::for_speed(speed_mps);
    sample_clip(format!("walk_{speed_mps:.1}mps"), fps, duration_s, |t| {
        gait.frame_at(t)
    })
}

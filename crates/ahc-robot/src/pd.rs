//! The PD law and the action decoding, shared by training, evaluation and deployment.
//!
//! `q_target = q_default + alpha * a` (paper eq. 2) and `tau = Kp (q_target - q) - Kd qd`
//! (paper eq. 3, with `q` where the paper prints `q_default`), clamped at the motor's effort
//! limit and, when velocity limits are set, inside the DC motor's torque-speed envelope: a
//! motor turning at `qd` drives with at most `effort (1 - |qd| / v_max)` in its direction of
//! motion and brakes with up to `effort` against it (Isaac Lab's `DCMotor` with the
//! saturation torque equal to the peak). Without the envelope an ideal motor gives peak torque
//! at any speed, unbounded power, and a recovery policy learns to launch itself metres high.
//! The simulator evaluates it every physics substep.

use crate::math::band_ramp;
use crate::robot::NUM_JOINTS;

/// Per-joint PD parameters of one environment (randomization scales them per episode).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PdController {
    /// Stiffness [N m/rad], paper order.
    pub kp: [f64; NUM_JOINTS],
    /// Damping [N m s/rad], paper order.
    pub kd: [f64; NUM_JOINTS],
    /// Torque limit [N m], paper order.
    pub effort: [f64; NUM_JOINTS],
    /// Multiplier on the torque before clamping (motor strength randomization; 1 = nominal).
    pub strength: [f64; NUM_JOINTS],
    /// Torque added before clamping [N m] (actuation offset randomization; 0 = nominal).
    pub offset: [f64; NUM_JOINTS],
    /// No-load speed of the torque-speed envelope [rad/s] (infinite: no envelope).
    pub velocity: [f64; NUM_JOINTS],
}

impl PdController {
    pub fn new(kp: [f64; NUM_JOINTS], kd: [f64; NUM_JOINTS], effort: [f64; NUM_JOINTS]) -> Self {
        Self {
            kp,
            kd,
            effort,
            strength: [1.0; NUM_JOINTS],
            offset: [0.0; NUM_JOINTS],
            velocity: [f64::INFINITY; NUM_JOINTS],
        }
    }

    /// The same controller inside the torque-speed envelope of motors with these no-load
    /// speeds [rad/s].
    pub fn with_velocity_limits(mut self, velocity: [f64; NUM_JOINTS]) -> Self {
        self.velocity = velocity;
        self
    }

    /// Torque [N m] of joint `i` at position `q` [rad] and speed `qd` [rad/s] toward `target`.
    #[inline]
    pub fn torque(&self, i: usize, target: f64, q: f64, qd: f64) -> f64 {
        let tau = self.strength[i] * (self.kp[i] * (target - q) - self.kd[i] * qd) + self.offset[i];
        let (e, s) = (self.effort[i], qd / self.velocity[i]);
        tau.clamp(
            (e * (-1.0 - s)).clamp(-e, 0.0),
            (e * (1.0 - s)).clamp(0.0, e),
        )
    }
}

/// Decodes a policy action into joint targets: `q_target = base + alpha * a`, `base` the
/// default pose (`ActionMode::Default`) or the current joint positions (`Current`).
#[inline]
pub fn decode_action(
    base: &[f64; NUM_JOINTS],
    alpha: f64,
    action: &[f32],
    target: &mut [f64; NUM_JOINTS],
) {
    for i in 0..NUM_JOINTS {
        target[i] = base[i] + alpha * f64::from(action[i]);
    }
}

/// The action scale of a posture (`SimConfig::upright_action_scale`): `alpha` while the robot
/// is down, `upright` in the standing posture, linear between. The standing posture is the
/// product of two weights, each in [0, 1]: the pelvis's uprightness `u` (cosine of the tilt,
/// `-gravity.z` in the base frame, what the IMU measures) from 0 at `tilt_band[0]` to 1 at
/// `tilt_band[1]`, and the legs' closeness to the default pose, 1 at an RMS deviation
/// ([`leg_deviation`]) of `leg_band[0]` or less, 0 at `leg_band[1]` or more. The legs keep a
/// robot that sits or kneels upright on the ground at the large scale it needs to rise.
/// With `shin_band`, a third weight: the shins' uprightness ([`shin_uprightness`]) from 0 at
/// `shin_band[0]` to 1 at `shin_band[1]`. A robot on its feet has its shins near vertical
/// even in a deep squat; sitting or kneeling puts them near horizontal, whatever the pelvis
/// and the leg deviation say.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostureScale {
    /// Scale while down [rad per unit action].
    pub alpha: f64,
    /// Scale in the standing posture; `None`: `alpha` in every posture.
    pub upright: Option<f64>,
    /// Uprightness band [cos of the tilt].
    pub tilt_band: [f64; 2],
    /// Leg deviation band [rad, RMS over the 12 leg joints].
    pub leg_band: [f64; 2],
    /// Shin uprightness band [cos of the shins' tilt, mean of the two]; `None`: no shin weight.
    pub shin_band: Option<[f64; 2]>,
}

impl PostureScale {
    /// The scale [rad per unit action] at joint positions `q` (paper order), with `default_q`
    /// the default pose and `gravity` the base-frame gravity direction (`(0, 0, -1)` upright).
    #[inline]
    pub fn at(
        &self,
        q: &[f64; NUM_JOINTS],
        default_q: &[f64; NUM_JOINTS],
        gravity: &[f64; 3],
    ) -> f64 {
        let Some(up) = self.upright else {
            return self.alpha;
        };
        let mut w = band_ramp(-gravity[2], self.tilt_band)
            * (1.0 - band_ramp(leg_deviation(q, default_q), self.leg_band));
        if let Some(band) = self.shin_band {
            w *= band_ramp(shin_uprightness(q, gravity), band);
        }
        self.alpha + (up - self.alpha) * w
    }

    /// `self.at(x) / other.at(x)` where that is one number for every state: both scales
    /// fixed, or the same schedule (the same bands) with the upright scales in the ratio of
    /// the lying ones. `None` where the ratio moves with the posture.
    pub fn ratio_everywhere(&self, other: &PostureScale) -> Option<f64> {
        let r = self.alpha / other.alpha;
        let same = match (self.upright, other.upright) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                self.tilt_band == other.tilt_band
                    && self.leg_band == other.leg_band
                    && self.shin_band == other.shin_band
                    && ((a / b) - r).abs() < 1e-12
            }
            _ => false,
        };
        same.then_some(r)
    }
}

/// RMS deviation [rad] of the leg joints (hip, knee, ankle: 12 of the 20) of `q` from
/// `default_q`, both in paper order.
pub fn leg_deviation(q: &[f64; NUM_JOINTS], default_q: &[f64; NUM_JOINTS]) -> f64 {
    use crate::robot::{GainGroup, JOINTS};
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, j) in JOINTS.iter().enumerate() {
        if matches!(j.group, GainGroup::Hip | GainGroup::Knee | GainGroup::Ankle) {
            sum += (q[i] - default_q[i]).powi(2);
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

/// Uprightness of the shins: the cosine of each shin's tilt from the vertical (knee above
/// ankle: 1; horizontal: 0), the mean of the left and right, from joint positions `q` (paper
/// order) and the base-frame gravity direction `gravity`, what the robot's encoders and IMU
/// give. The chain is the model's: hip pitch, the roll link's pitch offset
/// ([`crate::robot::THIGH_PITCH_OFFSET`]), hip roll, hip yaw, the knee link's offset back,
/// knee; the shin along the knee link's -z. The G1 in the default pose: 0.94 (shins tilted
/// 0.36 rad); in the deepest crouch of the standing starts: about 0.6; sitting with the legs
/// out or kneeling: near 0 or below.
pub fn shin_uprightness(q: &[f64; NUM_JOINTS], gravity: &[f64; 3]) -> f64 {
    use crate::robot::THIGH_PITCH_OFFSET as OFF;
    let rot_y = |a: f64, v: [f64; 3]| {
        let (s, c) = a.sin_cos();
        [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]]
    };
    let rot_x = |a: f64, v: [f64; 3]| {
        let (s, c) = a.sin_cos();
        [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
    };
    let rot_z = |a: f64, v: [f64; 3]| {
        let (s, c) = a.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
    };
    let mut sum = 0.0;
    // Hip pitch, roll, yaw and knee of each leg, paper order (left 0-3, right 6-9).
    for first in [0, 6] {
        let [pitch, roll, yaw, knee] = [q[first], q[first + 1], q[first + 2], q[first + 3]];
        let shin = rot_y(
            pitch - OFF,
            rot_x(roll, rot_z(yaw, rot_y(OFF + knee, [0.0, 0.0, -1.0]))),
        );
        sum += shin[0] * gravity[0] + shin[1] * gravity[1] + shin[2] * gravity[2];
    }
    0.5 * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pd_torque_worked_example() {
        let mut pd = PdController::new([150.0; NUM_JOINTS], [4.0; NUM_JOINTS], [88.0; NUM_JOINTS]);
        // 150 * (0.2 - 0.1) - 4 * 0.5 = 15 - 2 = 13 N m
        assert!((pd.torque(0, 0.2, 0.1, 0.5) - 13.0).abs() < 1e-12);
        // 150 * (1.0 - 0.0) = 150 > 88: clamped at the effort limit
        assert_eq!(pd.torque(0, 1.0, 0.0, 0.0), 88.0);
        assert_eq!(pd.torque(0, -1.0, 0.0, 0.0), -88.0);
        // strength 0.8 and offset 0.05: 0.8 * 13 + 0.05 = 10.45 N m
        pd.strength[0] = 0.8;
        pd.offset[0] = 0.05;
        assert!((pd.torque(0, 0.2, 0.1, 0.5) - 10.45).abs() < 1e-12);
    }

    #[test]
    fn torque_speed_envelope() {
        let pd = PdController::new([150.0; NUM_JOINTS], [0.0; NUM_JOINTS], [88.0; NUM_JOINTS])
            .with_velocity_limits([32.0; NUM_JOINTS]);
        // At rest: the plain clamp.
        assert_eq!(pd.torque(0, 1.0, 0.0, 0.0), 88.0);
        // Turning forward at 16 rad/s (half the no-load speed): drives with at most 44 N m ...
        assert!((pd.torque(0, 1.0, 0.0, 16.0) - 44.0).abs() < 1e-12);
        // ... brakes with the full 88 N m.
        assert_eq!(pd.torque(0, -1.0, 0.0, 16.0), -88.0);
        // At and past the no-load speed: no driving torque; backwards the same by symmetry.
        assert_eq!(pd.torque(0, 1.0, 0.0, 40.0), 0.0);
        assert!((pd.torque(0, -1.0, 0.0, -24.0) + 22.0).abs() < 1e-12);
        // Small torques inside the envelope are untouched: 150 * 0.1 = 15 N m at 16 rad/s.
        assert!((pd.torque(0, 0.1, 0.0, 16.0) - 15.0).abs() < 1e-12);
    }

    #[test]
    fn action_decoding() {
        let default_q = [0.1; NUM_JOINTS];
        let mut target = [0.0; NUM_JOINTS];
        let action = [2.0f32; NUM_JOINTS];
        decode_action(&default_q, 0.25, &action, &mut target);
        // 0.1 + 0.25 * 2 = 0.6 rad
        assert!(target.iter().all(|t| (t - 0.6).abs() < 1e-12));
    }

    /// One factor between two action conventions exists only where it holds at every state;
    /// checked against `at` on lying and standing states.
    #[test]
    fn a_ratio_everywhere_holds_at_every_state_or_is_none() {
        let fixed = |alpha| PostureScale {
            alpha,
            upright: None,
            tilt_band: [0.5, 0.9],
            leg_band: [0.6, 1.3],
            shin_band: Some([0.35, 0.6]),
        };
        let scheduled = |alpha, up| PostureScale {
            upright: Some(up),
            ..fixed(alpha)
        };
        let dq = [0.0; NUM_JOINTS];
        let states = [[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [0.6, 0.0, -0.8]];
        let holds = |a: &PostureScale, b: &PostureScale, r: f64| {
            states
                .iter()
                .all(|g| (a.at(&dq, &dq, g) / b.at(&dq, &dq, g) - r).abs() < 1e-12)
        };
        let (a, b) = (fixed(1.0), fixed(0.25));
        assert_eq!(a.ratio_everywhere(&b), Some(4.0));
        assert!(holds(&a, &b, 4.0));
        let (a, b) = (scheduled(1.0, 0.1), scheduled(0.5, 0.05));
        assert_eq!(a.ratio_everywhere(&b), Some(2.0));
        assert!(holds(&a, &b, 2.0));
        // The recovery recipe against a student at 1.0 lying and 0.25 standing: 1 lying,
        // 0.3 standing, no one factor.
        let (a, b) = (scheduled(1.0, 0.075), scheduled(1.0, 0.25));
        assert_eq!(a.ratio_everywhere(&b), None);
        assert!(!holds(&a, &b, 1.0));
        // A schedule against a fixed scale, or the same scales over other bands: none.
        assert_eq!(scheduled(1.0, 0.25).ratio_everywhere(&fixed(1.0)), None);
        let other_band = PostureScale {
            tilt_band: [0.4, 0.9],
            ..scheduled(1.0, 0.25)
        };
        assert_eq!(scheduled(1.0, 0.25).ratio_everywhere(&other_band), None);
    }
}

//! The PD law and the action decoding, shared by training, evaluation and deployment.
//!
//! `q_target = q_default + alpha * a` (paper eq. 2) and `tau = Kp (q_target - q) - Kd qd`
//! (paper eq. 3, with `q` where the paper prints `q_default`), clamped at the motor's effort limit.
//! The simulator evaluates it every physics substep.

use crate::robot::NUM_JOINTS;

/// Per-joint PD parameters of one environment (randomization scales them per episode).
#[derive(Clone, Debug, PartialEq)]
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
}

impl PdController {
    pub fn new(kp: [f64; NUM_JOINTS], kd: [f64; NUM_JOINTS], effort: [f64; NUM_JOINTS]) -> Self {
        Self {
            kp,
            kd,
            effort,
            strength: [1.0; NUM_JOINTS],
            offset: [0.0; NUM_JOINTS],
        }
    }

    /// Torque [N m] of joint `i` at position `q` [rad] and speed `qd` [rad/s] toward `target`.
    #[inline]
    pub fn torque(&self, i: usize, target: f64, q: f64, qd: f64) -> f64 {
        let tau = self.strength[i] * (self.kp[i] * (target - q) - self.kd[i] * qd) + self.offset[i];
        tau.clamp(-self.effort[i], self.effort[i])
    }
}

/// Decodes a policy action into joint targets: `q_target = q_default + alpha * a`.
#[inline]
pub fn decode_action(
    default_q: &[f64; NUM_JOINTS],
    alpha: f64,
    action: &[f32],
    target: &mut [f64; NUM_JOINTS],
) {
    for i in 0..NUM_JOINTS {
        target[i] = default_q[i] + alpha * f64::from(action[i]);
    }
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
    fn action_decoding() {
        let default_q = [0.1; NUM_JOINTS];
        let mut target = [0.0; NUM_JOINTS];
        let action = [2.0f32; NUM_JOINTS];
        decode_action(&default_q, 0.25, &action, &mut target);
        // 0.1 + 0.25 * 2 = 0.6 rad
        assert!(target.iter().all(|t| (t - 0.6).abs() < 1e-12));
    }
}

//! Recovery regularization group: smoothness, effort and limit penalties (all non-negative
//! values, negative scales).

use ahc_sim::NUM_JOINTS;

use crate::context::StepContext;
use crate::term::Term;

fn sum_sq(f: impl Fn(usize) -> f64) -> f64 {
    (0..NUM_JOINTS).map(|i| f(i).powi(2)).sum()
}

/// `sum_j qdd_j^2`, the joint accelerations of the last physics substep [rad^2/s^4].
#[derive(Clone, Copy, Debug)]
pub struct RegJointAcc;

impl Term for RegJointAcc {
    fn name(&self) -> &'static str {
        "reg_joint_acc"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.s.qdd[i])
    }
}

/// `sum_j qd_j^2` [rad^2/s^2].
#[derive(Clone, Copy, Debug)]
pub struct RegJointVel;

impl Term for RegJointVel {
    fn name(&self) -> &'static str {
        "reg_joint_vel"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.s.qd[i])
    }
}

/// `|a_t - a_{t-1}|^2`.
#[derive(Clone, Copy, Debug)]
pub struct RegActionRate;

impl Term for RegActionRate {
    fn name(&self) -> &'static str {
        "reg_action_rate"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.action[i] - ctx.last_action[i])
    }
}

/// `|a_t - 2 a_{t-1} + a_{t-2}|^2`.
#[derive(Clone, Copy, Debug)]
pub struct RegActionSmoothness;

impl Term for RegActionSmoothness {
    fn name(&self) -> &'static str {
        "reg_action_smoothness"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.action[i] - 2.0 * ctx.last_action[i] + ctx.last_last_action[i])
    }
}

/// `sum_j tau_j^2` [N^2 m^2].
#[derive(Clone, Copy, Debug)]
pub struct RegTorques;

impl Term for RegTorques {
    fn name(&self) -> &'static str {
        "reg_torques"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.s.tau[i])
    }
}

/// `sum_j |tau_j| |qd_j|` [W].
#[derive(Clone, Copy, Debug)]
pub struct RegJointPower;

impl Term for RegJointPower {
    fn name(&self) -> &'static str {
        "reg_joint_power"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        (0..NUM_JOINTS)
            .map(|i| (ctx.s.tau[i] * ctx.s.qd[i]).abs())
            .sum()
    }
}

/// `sum_j (q_target_j - q_j)^2` [rad^2], the PD tracking error (HoST's joint tracking term; the
/// paper's row repeats the joint-power formula).
#[derive(Clone, Copy, Debug)]
pub struct RegJointTracking;

impl Term for RegJointTracking {
    fn name(&self) -> &'static str {
        "reg_joint_tracking"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(|i| ctx.s.q_target[i] - ctx.s.q[i])
    }
}

/// `sum_j max(lo_j - q_j, 0) + max(q_j - hi_j, 0)` [rad], `[lo, hi]` the soft position limits.
#[derive(Clone, Copy, Debug)]
pub struct RegJointPosLimits;

impl Term for RegJointPosLimits {
    fn name(&self) -> &'static str {
        "reg_joint_pos_limits"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let lim = &ctx.robot.soft_q_limits;
        (0..NUM_JOINTS)
            .map(|i| {
                let q = ctx.s.q[i];
                (lim[i][0] - q).max(0.0) + (q - lim[i][1]).max(0.0)
            })
            .sum()
    }
}

/// `sum_j ReLU(|qd_j| - qd_max_j)` [rad/s], `qd_max` the soft velocity limits (no clip).
#[derive(Clone, Copy, Debug)]
pub struct RegJointVelLimits;

impl Term for RegJointVelLimits {
    fn name(&self) -> &'static str {
        "reg_joint_vel_limits"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let lim = &ctx.robot.soft_qd_limits;
        (0..NUM_JOINTS)
            .map(|i| (ctx.s.qd[i].abs() - lim[i]).max(0.0))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terms::test_support::Fixture;

    const EPS: f64 = 1e-9;

    #[test]
    fn standing_still_costs_nothing() {
        let f = Fixture::standing();
        let c = f.ctx();
        for t in [
            &RegJointAcc as &dyn Term,
            &RegJointVel,
            &RegActionRate,
            &RegActionSmoothness,
            &RegTorques,
            &RegJointPower,
            &RegJointTracking,
            &RegJointPosLimits,
            &RegJointVelLimits,
        ] {
            assert_eq!(t.value(&c), 0.0, "{}", t.name());
        }
    }

    #[test]
    fn joint_acc_and_vel() {
        let mut f = Fixture::standing();
        // 100^2 + (-200)^2 = 50000.
        f.s.qdd[0] = 100.0;
        f.s.qdd[19] = -200.0;
        // 1^2 + 2^2 + 3^2 = 14.
        f.s.qd[0] = 1.0;
        f.s.qd[5] = -2.0;
        f.s.qd[12] = 3.0;
        assert!((RegJointAcc.value(&f.ctx()) - 50_000.0).abs() < EPS);
        assert!((RegJointVel.value(&f.ctx()) - 14.0).abs() < EPS);
    }

    #[test]
    fn action_rate_and_smoothness() {
        let mut f = Fixture::standing();
        // Joint 0: a = 1, a1 = 0.5, a2 = 0.5; joint 3: a = -1, a1 = 0, a2 = 1.
        f.action[0] = 1.0;
        f.last_action[0] = 0.5;
        f.last_last_action[0] = 0.5;
        f.action[3] = -1.0;
        f.last_last_action[3] = 1.0;
        // Rate: 0.5^2 + (-1)^2 = 1.25.
        assert!((RegActionRate.value(&f.ctx()) - 1.25).abs() < EPS);
        // Smoothness: (1 - 1 + 0.5)^2 + (-1 - 0 + 1)^2 = 0.25.
        assert!((RegActionSmoothness.value(&f.ctx()) - 0.25).abs() < EPS);
    }

    #[test]
    fn torques_and_power() {
        let mut f = Fixture::standing();
        // tau = (10, 20) on joints 0, 1; qd = (-2, 0.5).
        f.s.tau[0] = 10.0;
        f.s.tau[1] = 20.0;
        f.s.qd[0] = -2.0;
        f.s.qd[1] = 0.5;
        // 100 + 400 = 500.
        assert!((RegTorques.value(&f.ctx()) - 500.0).abs() < EPS);
        // Per joint: |10 * -2| + |20 * 0.5| = 20 + 10 = 30 (the signed sum would be -10).
        assert!((RegJointPower.value(&f.ctx()) - 30.0).abs() < EPS);
    }

    #[test]
    fn joint_tracking_is_target_minus_position() {
        let mut f = Fixture::standing();
        // Knee target 0.669 + 0.3, knee at 0.669 - 0.1: error 0.4 -> 0.16; tau/qd play no part.
        f.s.q_target[3] += 0.3;
        f.s.q[3] -= 0.1;
        f.s.tau[3] = 50.0;
        f.s.qd[3] = 3.0;
        assert!((RegJointTracking.value(&f.ctx()) - 0.16).abs() < EPS);
    }

    #[test]
    fn position_limits_use_the_soft_range() {
        let mut f = Fixture::standing();
        // Knee range [-0.087267, 2.8798]: mid 1.3962665, half 1.4835335 * 0.9 = 1.33518015,
        // soft [0.06108635, 2.73144665]. q = 0 -> 0.06108635 below; ankle roll (+-0.2618, soft
        // +-0.23562) at 0.3 -> 0.06438 above. Sum 0.12546635.
        f.s.q[3] = 0.0;
        f.s.q[5] = 0.3;
        assert!((RegJointPosLimits.value(&f.ctx()) - 0.125_466_35).abs() < 1e-8);
    }

    #[test]
    fn velocity_limits_use_the_soft_limit() {
        let mut f = Fixture::standing();
        // Knee: 20 rad/s * 0.9 = 18; |-20| - 18 = 2. Elbow: 37 * 0.9 = 33.3, 30 below -> 0.
        f.s.qd[3] = -20.0;
        f.s.qd[15] = 30.0;
        assert!((RegJointVelLimits.value(&f.ctx()) - 2.0).abs() < EPS);
    }
}

//! Smoothness and effort: [`JointAcc`], [`JointVel`], [`ActionRate`], [`ActionSmoothness`],
//! [`Torques`], [`JointPower`]. Sums run over the 20 actuated joints (paper order).

use crate::context::StepContext;
use crate::term::Term;

/// Sum of squares of a joint vector.
fn sum_sq(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().map(|v| v * v).sum()
}

/// `sum_i qdd_i^2`, the joint accelerations of the last physics substep [(rad/s^2)^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointAcc;

impl Term for JointAcc {
    fn name(&self) -> &'static str {
        "joint_acc"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(ctx.s.qdd)
    }
}

/// `sum_i qd_i^2` [(rad/s)^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointVel;

impl Term for JointVel {
    fn name(&self) -> &'static str {
        "joint_vel"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(ctx.s.qd)
    }
}

/// `||a_t - a_{t-1}||^2` (policy action units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionRate;

impl Term for ActionRate {
    fn name(&self) -> &'static str {
        "action_rate"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(ctx.action.iter().zip(ctx.last_action).map(|(a, b)| a - b))
    }
}

/// `||a_t - 2 a_{t-1} + a_{t-2}||^2` (policy action units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionSmoothness;

impl Term for ActionSmoothness {
    fn name(&self) -> &'static str {
        "action_smoothness"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let second_diff = (0..ctx.action.len())
            .map(|i| ctx.action[i] - 2.0 * ctx.last_action[i] + ctx.last_last_action[i]);
        sum_sq(second_diff)
    }
}

/// `sum_i tau_i^2`, the torques of the last physics substep [(N m)^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torques;

impl Term for Torques {
    fn name(&self) -> &'static str {
        "torques"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sum_sq(ctx.s.tau)
    }
}

/// `sum_i |tau_i| |qd_i|`, mechanical power with no credit for negative work [W].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPower;

impl Term for JointPower {
    fn name(&self) -> &'static str {
        "joint_power"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        ctx.s
            .tau
            .iter()
            .zip(&ctx.s.qd)
            .map(|(t, v)| t.abs() * v.abs())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::super::assert_close;
    use super::*;
    use crate::terms::test_support::Fixture;

    #[test]
    fn joint_acc() {
        let mut f = Fixture::standing();
        assert_close(JointAcc.value(&f.ctx()), 0.0);
        // qdd[0] = 100, qdd[5] = -200: 1e4 + 4e4 = 5e4.
        f.s.qdd[0] = 100.0;
        f.s.qdd[5] = -200.0;
        assert_close(JointAcc.value(&f.ctx()), 5e4);
    }

    #[test]
    fn joint_vel() {
        let mut f = Fixture::standing();
        assert_close(JointVel.value(&f.ctx()), 0.0);
        // qd[3] = 2, qd[12] = -1, qd[19] = 0.5: 4 + 1 + 0.25 = 5.25.
        f.s.qd[3] = 2.0;
        f.s.qd[12] = -1.0;
        f.s.qd[19] = 0.5;
        assert_close(JointVel.value(&f.ctx()), 5.25);
    }

    #[test]
    fn action_rate() {
        let mut f = Fixture::standing();
        // Holding any constant action costs nothing.
        f.action = [0.4; 20];
        f.last_action = [0.4; 20];
        assert_close(ActionRate.value(&f.ctx()), 0.0);
        // a0 0.5 vs 0.2, a3 -0.1 vs 0.3 (others equal): 0.3^2 + 0.4^2 = 0.09 + 0.16 = 0.25.
        f.action[0] = 0.5;
        f.last_action[0] = 0.2;
        f.action[3] = -0.1;
        f.last_action[3] = 0.3;
        assert_close(ActionRate.value(&f.ctx()), 0.25);
    }

    #[test]
    fn action_smoothness() {
        let mut f = Fixture::standing();
        // A constant-rate ramp (0.1, 0.2, 0.3 on every joint) has zero second difference,
        // while action_rate sees 20 * 0.1^2 = 0.2.
        f.last_last_action = [0.1; 20];
        f.last_action = [0.2; 20];
        f.action = [0.3; 20];
        assert_close(ActionSmoothness.value(&f.ctx()), 0.0);
        assert_close(ActionRate.value(&f.ctx()), 0.2);
        // Joint 7: a_t 1.0, a_{t-1} 0.2 (others as above): 1.0 - 0.4 + 0.1 = 0.7, 0.7^2 = 0.49.
        f.action[7] = 1.0;
        assert_close(ActionSmoothness.value(&f.ctx()), 0.49);
        // Joint 2 reverses: 0.3 - 2 * 0.2 + 0.5 = 0.4 adds 0.16: 0.65.
        f.last_last_action[2] = 0.5;
        assert_close(ActionSmoothness.value(&f.ctx()), 0.65);
    }

    #[test]
    fn torques() {
        let mut f = Fixture::standing();
        assert_close(Torques.value(&f.ctx()), 0.0);
        // tau[0] = 10, tau[3] = -20: 100 + 400 = 500.
        f.s.tau[0] = 10.0;
        f.s.tau[3] = -20.0;
        assert_close(Torques.value(&f.ctx()), 500.0);
    }

    #[test]
    fn joint_power() {
        let mut f = Fixture::standing();
        // Holding a torque without moving: 0 power.
        f.s.tau[0] = 10.0;
        f.s.tau[3] = -20.0;
        assert_close(JointPower.value(&f.ctx()), 0.0);
        // qd[0] = -2 (negative work), qd[3] = 0.5: |10|*|-2| + |-20|*|0.5| = 20 + 10 = 30.
        f.s.qd[0] = -2.0;
        f.s.qd[3] = 0.5;
        assert_close(JointPower.value(&f.ctx()), 30.0);
        // Moving without torque costs nothing: qd[5] = 3 with tau[5] = 0.
        f.s.qd[5] = 3.0;
        assert_close(JointPower.value(&f.ctx()), 30.0);
    }
}

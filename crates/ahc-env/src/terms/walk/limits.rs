//! Posture and limits: [`ArmDeviation`], [`HipDeviation`], [`JointPosLimits`],
//! [`JointVelLimits`], [`TorqueLimits`]. Defaults and soft limits come from
//! [`crate::context::RobotInfo`] (legged_gym's soft limits: the model's limits times the soft
//! limit factor).

use crate::context::StepContext;
use crate::term::Term;

/// `sum_{i in joints} |q_i - q_default,i|` [rad].
fn deviation(ctx: &StepContext<'_>, joints: &[usize]) -> f64 {
    joints
        .iter()
        .map(|&i| (ctx.s.q[i] - ctx.robot.default_q[i]).abs())
        .sum()
}

/// `sum_i max(|x_i| - limit_i, 0)`.
fn excess<const N: usize>(x: &[f64; N], limit: &[f64; N]) -> f64 {
    x.iter()
        .zip(limit)
        .map(|(v, l)| (v.abs() - l).max(0.0))
        .sum()
}

/// `sum_arms |q_i - q_default,i|` over shoulder pitch, roll, yaw and elbow of both arms [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmDeviation;

impl Term for ArmDeviation {
    fn name(&self) -> &'static str {
        "arm_deviation"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        deviation(ctx, &ctx.robot.arms)
    }
}

/// `sum_hips |q_i - q_default,i|` over hip roll and yaw of both legs (plus hip pitch if
/// `with_pitch`) [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipDeviation {
    /// Also count hip pitch, the joint that swings the leg forward.
    pub with_pitch: bool,
}

impl Term for HipDeviation {
    fn name(&self) -> &'static str {
        "hip_deviation"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let joints = if self.with_pitch {
            &ctx.robot.hips
        } else {
            &ctx.robot.hip_roll_yaw
        };
        deviation(ctx, joints)
    }
}

/// `sum_i max(lo_i - q_i, 0) + max(q_i - hi_i, 0)`, `[lo, hi]` the soft position limits [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPosLimits;

impl Term for JointPosLimits {
    fn name(&self) -> &'static str {
        "joint_pos_limits"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        ctx.s
            .q
            .iter()
            .zip(&ctx.robot.soft_q_limits)
            .map(|(q, [lo, hi])| (lo - q).max(0.0) + (q - hi).max(0.0))
            .sum()
    }
}

/// `sum_i ReLU(|qd_i| - qd_soft,i)`, soft velocity limits [rad/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointVelLimits;

impl Term for JointVelLimits {
    fn name(&self) -> &'static str {
        "joint_vel_limits"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        excess(&ctx.s.qd, &ctx.robot.soft_qd_limits)
    }
}

/// `sum_i ReLU(|tau_i| - tau_soft,i)`, soft torque limits [N m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueLimits;

impl Term for TorqueLimits {
    fn name(&self) -> &'static str {
        "torque_limits"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        excess(&ctx.s.tau, &ctx.robot.soft_tau_limits)
    }
}

#[cfg(test)]
mod tests {
    use super::super::assert_close;
    use super::*;
    use crate::terms::test_support::Fixture;

    #[test]
    fn arm_deviation() {
        let mut f = Fixture::standing();
        assert_close(ArmDeviation.value(&f.ctx()), 0.0);
        // Left shoulder pitch (12) +0.1, right shoulder roll (17) -0.3: 0.1 + 0.3 = 0.4;
        // the left knee (3) +1.0 is not an arm joint.
        f.s.q[12] += 0.1;
        f.s.q[17] -= 0.3;
        f.s.q[3] += 1.0;
        assert_close(ArmDeviation.value(&f.ctx()), 0.4);
        // Right elbow (19) +0.2: 0.6.
        f.s.q[19] += 0.2;
        assert_close(ArmDeviation.value(&f.ctx()), 0.6);
    }

    #[test]
    fn hip_deviation() {
        let mut f = Fixture::standing();
        let roll_yaw = HipDeviation { with_pitch: false };
        let all = HipDeviation { with_pitch: true };
        assert_close(roll_yaw.value(&f.ctx()), 0.0);
        assert_close(all.value(&f.ctx()), 0.0);
        // L hip roll (1) +0.2, R hip yaw (8) -0.1, L hip pitch (0) +0.5, L knee (3) +1.0:
        // roll/yaw 0.2 + 0.1 = 0.3; with pitch 0.3 + 0.5 = 0.8; the knee never counts.
        f.s.q[1] += 0.2;
        f.s.q[8] -= 0.1;
        f.s.q[0] += 0.5;
        f.s.q[3] += 1.0;
        assert_close(roll_yaw.value(&f.ctx()), 0.3);
        assert_close(all.value(&f.ctx()), 0.8);
    }

    #[test]
    fn joint_pos_limits() {
        let mut f = Fixture::standing();
        assert_close(JointPosLimits.value(&f.ctx()), 0.0);
        // Ankle roll range +-0.2618, factor 0.9: soft +-0.23562. L ankle roll (5) 0.3:
        // 0.3 - 0.23562 = 0.06438; R ankle roll (11) -0.25: 0.25 - 0.23562 = 0.01438.
        f.s.q[5] = 0.3;
        f.s.q[11] = -0.25;
        assert_close(JointPosLimits.value(&f.ctx()), 0.06438 + 0.01438);
        // Knee range [-0.087267, 2.8798]: middle 1.3962665, half 1.4835335 * 0.9 = 1.33518015,
        // soft low 0.06108635. L knee (3) at 0: +0.06108635.
        f.s.q[3] = 0.0;
        assert_close(
            JointPosLimits.value(&f.ctx()),
            0.06438 + 0.01438 + 0.06108635,
        );
        // Just inside the soft range: nothing.
        let mut f = Fixture::standing();
        f.s.q[5] = 0.235;
        f.s.q[3] = 0.062;
        assert_close(JointPosLimits.value(&f.ctx()), 0.0);
    }

    #[test]
    fn joint_vel_limits() {
        let mut f = Fixture::standing();
        // Hip pitch (0) 28 rad/s, under its soft limit 32 * 0.9 = 28.8: nothing.
        f.s.qd[0] = 28.0;
        assert_close(JointVelLimits.value(&f.ctx()), 0.0);
        // Knee limit 20 * 0.9 = 18: L knee (3) 20 -> 2, R knee (9) -19 -> 1: 3.
        f.s.qd[3] = 20.0;
        f.s.qd[9] = -19.0;
        assert_close(JointVelLimits.value(&f.ctx()), 3.0);
        // No 1 rad/s clip (legged_gym has one): elbow (15) 37 * 0.9 = 33.3, at 40 -> 6.7: 9.7.
        f.s.qd[15] = 40.0;
        assert_close(JointVelLimits.value(&f.ctx()), 9.7);
    }

    #[test]
    fn torque_limits() {
        let mut f = Fixture::standing();
        // Knee (3) 120 N m under its soft limit 139 * 0.9 = 125.1: nothing.
        f.s.tau[3] = 120.0;
        assert_close(TorqueLimits.value(&f.ctx()), 0.0);
        // Knee 130 -> 4.9; L ankle pitch (4) -50, soft 50 * 0.9 = 45 -> 5;
        // hip pitch (0) 80, soft 88 * 0.9 = 79.2 -> 0.8: 4.9 + 5 + 0.8 = 10.7.
        f.s.tau[3] = 130.0;
        f.s.tau[4] = -50.0;
        f.s.tau[0] = 80.0;
        assert_close(TorqueLimits.value(&f.ctx()), 10.7);
    }
}

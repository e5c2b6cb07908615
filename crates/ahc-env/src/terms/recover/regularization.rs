//! Recovery regularization group: smoothness, effort and limit penalties (all non-negative
//! values, negative scales). Eight of its nine rows are the walking table's formulas and reuse
//! those terms under `reg_` names (see `recover/mod.rs`); the joint tracking error is its own.

use ahc_sim::NUM_JOINTS;

use crate::context::StepContext;
use crate::term::Term;

/// `sum_j (q_target_j - q_j)^2` [rad^2], the PD tracking error (HoST's joint tracking term; the
/// paper's row repeats the joint-power formula).
#[derive(Clone, Copy, Debug)]
pub struct RegJointTracking;

impl Term for RegJointTracking {
    fn name(&self) -> &'static str {
        "reg_joint_tracking"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        (0..NUM_JOINTS)
            .map(|i| (ctx.s.q_target[i] - ctx.s.q[i]).powi(2))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::Renamed;
    use crate::terms::test_support::Fixture;
    use crate::terms::walk::JointPower;

    #[test]
    fn joint_tracking_is_target_minus_position() {
        let mut f = Fixture::standing();
        assert_eq!(RegJointTracking.value(&f.ctx()), 0.0);
        // Knee target 0.669 + 0.3, knee at 0.669 - 0.1: error 0.4 -> 0.16; tau/qd play no part.
        f.s.q_target[3] += 0.3;
        f.s.q[3] -= 0.1;
        f.s.tau[3] = 50.0;
        f.s.qd[3] = 3.0;
        assert!((RegJointTracking.value(&f.ctx()) - 0.16).abs() < 1e-9);
    }

    #[test]
    fn renamed_terms_keep_the_formula() {
        let mut f = Fixture::standing();
        // Per joint: |10 * -2| + |20 * 0.5| = 20 + 10 = 30.
        f.s.tau[0] = 10.0;
        f.s.tau[1] = 20.0;
        f.s.qd[0] = -2.0;
        f.s.qd[1] = 0.5;
        let t = Renamed {
            name: "reg_joint_power",
            term: JointPower,
        };
        assert_eq!(t.name(), "reg_joint_power");
        assert!((t.value(&f.ctx()) - 30.0).abs() < 1e-9);
    }
}

//! Recovery task group: base orientation and head height, each an `f_tol` in [0, 1]; the
//! group multiplies them (HoST), so the robot earns task reward only when both hold.

use super::tolerance::f_tol;
use crate::context::StepContext;
use crate::term::Term;

/// `f_tol(-g_z, [min, inf], 1, 0.05)`, `g` the unit gravity in the base frame (`-g_z = 1`
/// upright, the paper's `-theta^z_base`).
#[derive(Clone, Copy, Debug)]
pub struct TaskOrientation {
    /// Lower bound on `-g_z` (paper 0.99).
    pub min: f64,
}

impl Term for TaskOrientation {
    fn name(&self) -> &'static str {
        "task_orientation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        f_tol(-ctx.s.gravity[2], [self.min, f64::INFINITY], 1.0, 0.05)
    }
}

/// `f_tol(h_head, [min, inf], 1, 0.1)`, `h_head` the head height above the terrain under the base.
#[derive(Clone, Copy, Debug)]
pub struct TaskHeadHeight {
    /// Lower bound on the head height [m] (paper 1.0).
    pub min: f64,
}

impl Term for TaskHeadHeight {
    fn name(&self) -> &'static str {
        "task_head_height"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        f_tol(ctx.head_height, [self.min, f64::INFINITY], 1.0, 0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terms::test_support::Fixture;

    #[test]
    fn orientation_upright_is_one() {
        let f = Fixture::standing();
        assert_eq!(TaskOrientation { min: 0.99 }.value(&f.ctx()), 1.0);
    }

    #[test]
    fn orientation_lying_on_the_back() {
        let mut f = Fixture::standing();
        // Supine: gravity along the base x axis, -g_z = 0, 0.99 below the bound, margin 1:
        // 0.05^(0.99^2) = exp(0.9801 * ln 0.05) = exp(0.9801 * -2.995732) = exp(-2.936117)
        // = 0.053071...
        f.s.gravity = [1.0, 0.0, 0.0];
        let v = TaskOrientation { min: 0.99 }.value(&f.ctx());
        assert!((v - 0.053_071).abs() < 1e-6, "{v}");
        // Upside down: -g_z = -1, d = 1.99: 0.05^3.9601 = exp(-11.863398) = 7.0435e-6.
        f.s.gravity = [0.0, 0.0, 1.0];
        let v = TaskOrientation { min: 0.99 }.value(&f.ctx());
        assert!((v - 7.0435e-6).abs() < 1e-9, "{v}");
    }

    #[test]
    fn orientation_slightly_tilted() {
        let mut f = Fixture::standing();
        // -g_z = 0.9: d = 0.09, 0.05^0.0081 = exp(-0.024265) = 0.976027...
        f.s.gravity = [0.0, (1.0f64 - 0.81).sqrt(), -0.9];
        let v = TaskOrientation { min: 0.99 }.value(&f.ctx());
        assert!((v - 0.976_027).abs() < 1e-6, "{v}");
    }

    #[test]
    fn head_height_by_hand() {
        let mut f = Fixture::standing();
        // 1.2 m: inside [1, inf).
        assert_eq!(TaskHeadHeight { min: 1.0 }.value(&f.ctx()), 1.0);
        // 0.3 m: d = 0.7, 0.1^0.49 = exp(0.49 * -2.302585) = exp(-1.128267) = 0.323594...
        f.head_height = 0.3;
        let v = TaskHeadHeight { min: 1.0 }.value(&f.ctx());
        assert!((v - 0.323_594).abs() < 1e-6, "{v}");
        // Reads the context's height above the terrain, not the state's world z (1.2 m).
        assert_eq!(f.s.head_height, 1.2);
    }
}

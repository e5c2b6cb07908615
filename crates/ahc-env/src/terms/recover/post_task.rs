//! Recovery post-task group: stand still in the default pose once up. Every term is gated on
//! `I(h_base > h_stage3)` (the paper prints the gate on the first four rows; the group is HoST's
//! "after standing up" group, so the last two carry it as well).

use ahc_sim::NUM_JOINTS;

use super::tolerance::f_tol;
use crate::context::StepContext;
use crate::term::Term;

/// `I(h_base > h_stage3)`.
fn up(ctx: &StepContext<'_>, h_stage3: f64) -> f64 {
    f64::from(u8::from(ctx.base_height > h_stage3))
}

/// Yaw of a (w, x, y, z) quaternion [rad].
fn yaw(q: [f64; 4]) -> f64 {
    let [w, x, y, z] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// `exp(-2 |omega_xy|^2) * I(h_base > h_stage3)`, `omega` the base angular velocity (base frame).
#[derive(Clone, Copy, Debug)]
pub struct PostAngVelXy {
    pub h_stage3: f64,
}

impl Term for PostAngVelXy {
    fn name(&self) -> &'static str {
        "post_ang_vel_xy"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [wx, wy, _] = ctx.s.base_ang_vel;
        (-2.0 * (wx * wx + wy * wy)).exp() * up(ctx, self.h_stage3)
    }
}

/// `exp(-5 |v_xy|^2) * I(h_base > h_stage3)`, `v` the base linear velocity (base frame).
#[derive(Clone, Copy, Debug)]
pub struct PostLinVelXy {
    pub h_stage3: f64,
}

impl Term for PostLinVelXy {
    fn name(&self) -> &'static str {
        "post_lin_vel_xy"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [vx, vy, _] = ctx.s.base_lin_vel;
        (-5.0 * (vx * vx + vy * vy)).exp() * up(ctx, self.h_stage3)
    }
}

/// `exp(-5 |g_xy|^2) * I(h_base > h_stage3)`, `g` the unit gravity in the base frame.
#[derive(Clone, Copy, Debug)]
pub struct PostOrientation {
    pub h_stage3: f64,
}

impl Term for PostOrientation {
    fn name(&self) -> &'static str {
        "post_orientation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [gx, gy, _] = ctx.s.gravity;
        (-5.0 * (gx * gx + gy * gy)).exp() * up(ctx, self.h_stage3)
    }
}

/// `exp(-20 |h_base - target|) * I(h_base > h_stage3)`, `h_base` above the terrain.
#[derive(Clone, Copy, Debug)]
pub struct PostBaseHeight {
    pub h_stage3: f64,
    /// Target base height [m] (paper 0.75).
    pub target: f64,
}

impl Term for PostBaseHeight {
    fn name(&self) -> &'static str {
        "post_base_height"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        (-20.0 * (ctx.base_height - self.target).abs()).exp() * up(ctx, self.h_stage3)
    }
}

/// `exp(-0.1 sum_all_joints (theta - theta_default)^2) * I(h_base > h_stage3)`.
#[derive(Clone, Copy, Debug)]
pub struct PostJointDeviation {
    pub h_stage3: f64,
}

impl Term for PostJointDeviation {
    fn name(&self) -> &'static str {
        "post_joint_deviation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let d = &ctx.robot.default_q;
        let sq: f64 = (0..NUM_JOINTS).map(|i| (ctx.s.q[i] - d[i]).powi(2)).sum();
        (-0.1 * sq).exp() * up(ctx, self.h_stage3)
    }
}

/// `(1 - f_tol(y_left_foot - y_right_foot, band, margin, 0.05)) * I(h_base > h_stage3)`, `y`
/// lateral in the base's heading (yaw-only) frame; 0 inside the band, so the paper's negative
/// scale penalizes leaving it.
#[derive(Clone, Copy, Debug)]
pub struct PostFeetDistance {
    pub h_stage3: f64,
    /// Wanted lateral feet distance [m] (paper [0.3, 0.4]).
    pub band: [f64; 2],
    /// Distance outside the band where the tolerance has fallen to 0.05 [m] (paper 0.1).
    pub margin: f64,
}

impl Term for PostFeetDistance {
    fn name(&self) -> &'static str {
        "post_feet_distance"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.s.feet_pos;
        let (s, c) = yaw(ctx.s.base_quat).sin_cos();
        let (dx, dy) = (l[0] - r[0], l[1] - r[1]);
        let lateral = -s * dx + c * dy;
        (1.0 - f_tol(lateral, self.band, self.margin, 0.05)) * up(ctx, self.h_stage3)
    }
}

/// `I(fell after standing)`: the step on which the base drops below `recover.fall_base_height`
/// after the head had reached 1 m (`StepContext::fell_after_standing`, the evaluation's
/// failure). Not in the paper's table: a project term, scale 0 unless a preset sets it.
#[derive(Clone, Copy, Debug)]
pub struct PostFallAfterStanding;

impl Term for PostFallAfterStanding {
    fn name(&self) -> &'static str {
        "post_fall_after_standing"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        f64::from(u8::from(ctx.fell_after_standing))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terms::test_support::Fixture;

    const EPS: f64 = 1e-9;
    const H3: f64 = 0.65;

    /// Every post-task term is 0 with the base at or below h_stage3, whatever else holds.
    #[test]
    fn all_gated_off_below_stage3() {
        let mut f = Fixture::standing();
        f.base_height = H3;
        f.s.feet_pos = [[0.0, 0.6, 0.0], [0.0, -0.6, 0.0]];
        let c = f.ctx();
        let terms: [&dyn Term; 6] = [
            &PostAngVelXy { h_stage3: H3 },
            &PostLinVelXy { h_stage3: H3 },
            &PostOrientation { h_stage3: H3 },
            &PostBaseHeight {
                h_stage3: H3,
                target: 0.75,
            },
            &PostJointDeviation { h_stage3: H3 },
            &PostFeetDistance {
                h_stage3: H3,
                band: [0.3, 0.4],
                margin: 0.1,
            },
        ];
        for t in terms {
            assert_eq!(t.value(&c), 0.0, "{}", t.name());
        }
    }

    #[test]
    fn velocities_by_hand() {
        let mut f = Fixture::standing();
        // omega_xy = (0.5, -0.5): exp(-2 * 0.5) = exp(-1) = 0.367879.
        f.s.base_ang_vel = [0.5, -0.5, 2.0];
        assert!((PostAngVelXy { h_stage3: H3 }.value(&f.ctx()) - (-1.0f64).exp()).abs() < EPS);
        // v_xy = (0.2, 0.1), v_z ignored: exp(-5 * 0.05) = exp(-0.25) = 0.778801.
        f.s.base_lin_vel = [0.2, 0.1, 3.0];
        assert!((PostLinVelXy { h_stage3: H3 }.value(&f.ctx()) - (-0.25f64).exp()).abs() < EPS);
    }

    #[test]
    fn orientation_by_hand() {
        let mut f = Fixture::standing();
        assert_eq!(PostOrientation { h_stage3: H3 }.value(&f.ctx()), 1.0);
        // g = (0.6, 0, -0.8): exp(-5 * 0.36) = exp(-1.8) = 0.165299.
        f.s.gravity = [0.6, 0.0, -0.8];
        assert!((PostOrientation { h_stage3: H3 }.value(&f.ctx()) - (-1.8f64).exp()).abs() < EPS);
    }

    #[test]
    fn base_height_by_hand() {
        let mut f = Fixture::standing();
        let t = PostBaseHeight {
            h_stage3: H3,
            target: 0.75,
        };
        // 0.76 m: exp(-20 * 0.01) = exp(-0.2) = 0.818731.
        assert!((t.value(&f.ctx()) - (-0.2f64).exp()).abs() < EPS);
        // 0.70 m: exp(-20 * 0.05) = exp(-1); the world z (0.76) plays no part.
        f.base_height = 0.70;
        assert!((t.value(&f.ctx()) - (-1.0f64).exp()).abs() < EPS);
    }

    #[test]
    fn joint_deviation_by_hand() {
        let mut f = Fixture::standing();
        let t = PostJointDeviation { h_stage3: H3 };
        assert_eq!(t.value(&f.ctx()), 1.0);
        // Knee +1, elbow -2 off their defaults: exp(-0.1 * (1 + 4)) = exp(-0.5) = 0.606531.
        f.s.q[3] += 1.0;
        f.s.q[19] -= 2.0;
        assert!((t.value(&f.ctx()) - (-0.5f64).exp()).abs() < EPS);
    }

    #[test]
    fn feet_distance_in_the_heading_frame() {
        let mut f = Fixture::standing();
        let t = PostFeetDistance {
            h_stage3: H3,
            band: [0.3, 0.4],
            margin: 0.1,
        };
        // Fixture: 0.24 m apart, 0.06 below the band, d = 0.6:
        // 1 - 0.05^0.36 = 1 - exp(0.36 * -2.995732) = 1 - exp(-1.078464) = 1 - 0.340118.
        assert!((t.value(&f.ctx()) - (1.0 - 0.340_118)).abs() < 1e-6);
        // 0.35 m apart: inside the band, no penalty.
        f.s.feet_pos = [[0.0, 0.175, 0.0], [0.0, -0.175, 0.0]];
        assert!(t.value(&f.ctx()).abs() < EPS);
        // Base yawed +90 deg (quat (cos 45, 0, 0, sin 45)); feet 0.35 apart along world -x
        // (left foot at -x): heading-frame lateral = -sin(90) * (-0.35) = 0.35 -> inside.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        f.s.base_quat = [h, 0.0, 0.0, h];
        f.s.feet_pos = [[-0.175, 0.0, 0.0], [0.175, 0.0, 0.0]];
        assert!(t.value(&f.ctx()).abs() < 1e-9, "{}", t.value(&f.ctx()));
        // Same feet unyawed: world y difference 0, 0.3 below the band, d = 3: 1 - 0.05^9 ~ 1.
        f.s.base_quat = [1.0, 0.0, 0.0, 0.0];
        assert!((t.value(&f.ctx()) - 1.0).abs() < 1e-10);
    }

    #[test]
    fn a_fall_after_standing_is_one_event() {
        let mut f = Fixture::standing();
        assert_eq!(PostFallAfterStanding.value(&f.ctx()), 0.0);
        f.fell_after_standing = true;
        assert_eq!(PostFallAfterStanding.value(&f.ctx()), 1.0);
    }
}

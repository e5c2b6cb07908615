//! Feet and contacts: [`FeetClearance`], [`FeetStumble`], [`FeetSlippage`], [`Collision`],
//! [`FeetAirTime`]. Foot velocities and contact forces are world-frame (`RobotState`); contact
//! flags, first contacts and air times come from the env's [`crate::context::FeetState`].

use super::norm_xy;
use crate::context::StepContext;
use crate::term::Term;

/// `sum_feet (h_i - target)^2 * ||v_i,xy||`, `h` the sole height above the terrain, `v` the
/// world-frame foot velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeetClearance {
    /// Swing height asked for, sole above the terrain under the foot [m].
    pub target: f64,
}

impl Term for FeetClearance {
    fn name(&self) -> &'static str {
        "feet_clearance"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        (0..2)
            .map(|i| (ctx.feet_height[i] - self.target).powi(2) * norm_xy(&ctx.s.feet_vel[i]))
            .sum()
    }
}

/// `I(exists foot: ||F_xy|| >= ratio * |F_z| and ||F_xy|| > 0)`, `F` the foot's contact force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeetStumble {
    /// Horizontal over vertical force ratio that counts as hitting a vertical surface [1].
    pub ratio: f64,
}

impl Term for FeetStumble {
    fn name(&self) -> &'static str {
        "feet_stumble"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let stumbles = |f: &[f64; 3]| {
            let fxy = norm_xy(f);
            fxy > 0.0 && fxy >= self.ratio * f[2].abs()
        };
        f64::from(u8::from(ctx.s.feet_force.iter().any(stumbles)))
    }
}

/// `sum_feet ||v_i|| * I(contact_i)`, `v` the foot's 3D world-frame velocity [m/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeetSlippage;

impl Term for FeetSlippage {
    fn name(&self) -> &'static str {
        "feet_slippage"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let speed = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (0..2)
            .filter(|&i| ctx.feet.contact[i])
            .map(|i| speed(&ctx.s.feet_vel[i]))
            .sum()
    }
}

/// `n_collision`, the number of penalized bodies touching anything.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision;

impl Term for Collision {
    fn name(&self) -> &'static str {
        "collision"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        f64::from(ctx.collisions)
    }
}

/// `sum_feet (t_air,i - target) * I(first contact_i) * I(||cmd_xy|| > min_command)` [s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeetAirTime {
    /// Swing length rewarded above, penalized below [s].
    pub target: f64,
    /// Planar command norm up to which the term is zero (standing still needs no steps) [m/s].
    pub min_command: f64,
}

impl Term for FeetAirTime {
    fn name(&self) -> &'static str {
        "feet_air_time"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        if norm_xy(&ctx.command) <= self.min_command {
            return 0.0;
        }
        let feet = ctx.feet;
        (0..2)
            .filter(|&i| feet.first_contact[i])
            .map(|i| feet.air_time[i] - self.target)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::super::assert_close;
    use super::*;
    use crate::terms::test_support::Fixture;

    #[test]
    fn feet_clearance() {
        let t = FeetClearance { target: 0.08 };
        let mut f = Fixture::standing();
        // Feet at rest cost nothing at any height.
        f.feet_height = [0.0, 0.3];
        assert_close(t.value(&f.ctx()), 0.0);
        // Left: h 0.03, v (0.3, 0.4, vz 0.5 ignored): (0.03 - 0.08)^2 * 0.5 = 0.0025 * 0.5
        // = 0.00125.
        // Right: at the target 0.08, v (1, 0, 0): 0.
        f.feet_height = [0.03, 0.08];
        f.s.feet_vel = [[0.3, 0.4, 0.5], [1.0, 0.0, 0.0]];
        assert_close(t.value(&f.ctx()), 0.00125);
        // Right at 0.18 moving (0, 2, 0): (0.1)^2 * 2 = 0.02; total 0.02125.
        f.feet_height[1] = 0.18;
        f.s.feet_vel[1] = [0.0, 2.0, 0.0];
        assert_close(t.value(&f.ctx()), 0.02125);
    }

    #[test]
    fn feet_stumble() {
        let t = FeetStumble { ratio: 3.0 };
        let mut f = Fixture::standing();
        // Standing: F = (0, 0, 163.5) on both feet.
        assert_close(t.value(&f.ctx()), 0.0);
        // Both feet in the air (no force): 0 >= 3 * 0 would hold, but no force is no stumble.
        f.s.feet_force = [[0.0; 3], [0.0; 3]];
        assert_close(t.value(&f.ctx()), 0.0);
        // Left (100, 0, 163.5): 100 < 3 * 163.5 = 490.5: no stumble.
        f.s.feet_force[0] = [100.0, 0.0, 163.5];
        assert_close(t.value(&f.ctx()), 0.0);
        // Right (300, 400, 100): |F_xy| = 500 >= 300: 1.
        f.s.feet_force[1] = [300.0, 400.0, 100.0];
        assert_close(t.value(&f.ctx()), 1.0);
        // Both stumbling is still 1 (an indicator); exactly at the ratio counts (paper's >=):
        // left (0, -300, 100): 300 >= 300.
        f.s.feet_force[0] = [0.0, -300.0, 100.0];
        assert_close(t.value(&f.ctx()), 1.0);
        f.s.feet_force[1] = [0.0, 0.0, 100.0];
        assert_close(t.value(&f.ctx()), 1.0);
        // A pure side push on a foot in the air (F_z 0): 1.
        f.s.feet_force = [[0.0; 3], [5.0, 0.0, 0.0]];
        assert_close(t.value(&f.ctx()), 1.0);
    }

    #[test]
    fn feet_slippage() {
        let mut f = Fixture::standing();
        assert_close(FeetSlippage.value(&f.ctx()), 0.0);
        // Left in contact, v (0.3, 0.4, 0): 0.5. Right in the air moving (1, 1, 1): ignored.
        f.s.feet_vel = [[0.3, 0.4, 0.0], [1.0, 1.0, 1.0]];
        f.feet.contact = [true, false];
        assert_close(FeetSlippage.value(&f.ctx()), 0.5);
        // 3D: left v (0.2, 0.3, 0.6): sqrt(0.04 + 0.09 + 0.36) = sqrt(0.49) = 0.7.
        f.s.feet_vel[0] = [0.2, 0.3, 0.6];
        assert_close(FeetSlippage.value(&f.ctx()), 0.7);
        // Right lands too: + sqrt(3) = 1.7321.
        f.feet.contact = [true, true];
        assert_close(FeetSlippage.value(&f.ctx()), 0.7 + 3.0_f64.sqrt());
    }

    #[test]
    fn collision() {
        let mut f = Fixture::standing();
        assert_close(Collision.value(&f.ctx()), 0.0);
        // Three penalized bodies touching: 3.
        f.collisions = 3;
        assert_close(Collision.value(&f.ctx()), 3.0);
    }

    #[test]
    fn feet_air_time() {
        let t = FeetAirTime {
            target: 0.5,
            min_command: 0.1,
        };
        let mut f = Fixture::standing();
        f.command = [0.5, 0.0, 0.0];
        // No first contact: 0, whatever the air times.
        f.feet.air_time = [0.7, 0.4];
        assert_close(t.value(&f.ctx()), 0.0);
        // Left lands after 0.7 s: 0.7 - 0.5 = 0.2; right still swinging (0.4 s): ignored.
        f.feet.first_contact = [true, false];
        assert_close(t.value(&f.ctx()), 0.2);
        // Right lands after 0.4 s too: 0.2 + (0.4 - 0.5) = 0.1.
        f.feet.first_contact = [true, true];
        assert_close(t.value(&f.ctx()), 0.1);
        // A short step alone is penalized: right only, 0.4 - 0.5 = -0.1.
        f.feet.first_contact = [false, true];
        assert_close(t.value(&f.ctx()), -0.1);
        // Near-zero planar command (0.05, 0.05): |cmd_xy| = 0.0707 <= 0.1, yaw 1.0 ignored: 0.
        f.feet.first_contact = [true, true];
        f.command = [0.05, 0.05, 1.0];
        assert_close(t.value(&f.ctx()), 0.0);
    }
}

//! Terms on the base's motion: velocity tracking, [`AngVelXy`], [`Orientation`], [`Stuck`], and
//! [`Alive`] (not in the paper).
//!
//! Velocities are the base-frame ones of `RobotState` (legged_gym's convention); the command is
//! given in the heading frame, which differs from the base frame only by the base's tilt.

use super::{norm_xy, sq_xy};
use crate::context::StepContext;
use crate::term::Term;

/// `exp(-||cmd_xy - v_xy||^2 / sigma)`, `v` the base linear velocity in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackLinVel {
    /// Kernel width [(m/s)^2].
    pub sigma: f64,
}

impl Term for TrackLinVel {
    fn name(&self) -> &'static str {
        "track_lin_vel"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let v = &ctx.s.base_lin_vel;
        let e = [ctx.command[0] - v[0], ctx.command[1] - v[1], 0.0];
        (-sq_xy(&e) / self.sigma).exp()
    }
}

/// `exp(-(cmd_wz - w_z)^2 / sigma)`, `w` the base angular velocity in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackAngVel {
    /// Kernel width [(rad/s)^2].
    pub sigma: f64,
}

impl Term for TrackAngVel {
    fn name(&self) -> &'static str {
        "track_ang_vel"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let e = ctx.command[2] - ctx.s.base_ang_vel[2];
        (-e * e / self.sigma).exp()
    }
}

/// `w_x^2 + w_y^2`, the base's roll and pitch rates (base frame) [(rad/s)^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngVelXy;

impl Term for AngVelXy {
    fn name(&self) -> &'static str {
        "ang_vel_xy"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sq_xy(&ctx.s.base_ang_vel)
    }
}

/// `g_x^2 + g_y^2`, `g` the unit gravity direction in the base frame (0 when upright).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation;

impl Term for Orientation {
    fn name(&self) -> &'static str {
        "orientation"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        sq_xy(&ctx.s.gravity)
    }
}

/// `I(||v_xy|| <= max_speed) * I(||cmd_xy|| >= min_command)`: commanded to walk but not moving.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stuck {
    /// Planar base speed up to which the base counts as not moving [m/s].
    pub max_speed: f64,
    /// Planar command norm from which the base is asked to move [m/s].
    pub min_command: f64,
}

impl Term for Stuck {
    fn name(&self) -> &'static str {
        "stuck"
    }

    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let slow = norm_xy(&ctx.s.base_lin_vel) <= self.max_speed;
        let asked = norm_xy(&ctx.command) >= self.min_command;
        f64::from(u8::from(slow && asked))
    }
}

#[cfg(test)]
mod tests {
    use super::super::assert_close;
    use super::*;
    use crate::terms::test_support::Fixture;

    const SIGMA: f64 = 0.25;

    #[test]
    fn track_lin_vel() {
        let t = TrackLinVel { sigma: SIGMA };
        let mut f = Fixture::standing();
        // cmd 1.0, v 0.5: exp(-(0.5^2) / 0.25) = exp(-1) = 0.3679.
        f.command = [1.0, 0.0, 0.0];
        f.s.base_lin_vel = [0.5, 0.0, 0.0];
        assert_close(t.value(&f.ctx()), (-1.0_f64).exp());
        // cmd (0.6, 0.3), v (0.4, 0.5, vz 0.9 ignored): (0.2^2 + 0.2^2) / 0.25 = 0.32,
        // exp(-0.32) = 0.7261.
        f.command = [0.6, 0.3, 0.0];
        f.s.base_lin_vel = [0.4, 0.5, 0.9];
        assert_close(t.value(&f.ctx()), (-0.32_f64).exp());
        // Optimum: v_xy = cmd_xy gives exp(0) = 1, whatever the yaw command.
        f.command = [0.7, -0.2, 1.0];
        f.s.base_lin_vel = [0.7, -0.2, 0.3];
        assert_close(t.value(&f.ctx()), 1.0);
    }

    #[test]
    fn track_ang_vel() {
        let t = TrackAngVel { sigma: SIGMA };
        let mut f = Fixture::standing();
        // cmd wz 0.5, w_z 0, roll/pitch rates ignored: exp(-(0.5^2) / 0.25) = exp(-1).
        f.command = [0.0, 0.0, 0.5];
        f.s.base_ang_vel = [1.0, -1.0, 0.0];
        assert_close(t.value(&f.ctx()), (-1.0_f64).exp());
        // cmd -0.3, w_z 0.1: 0.4^2 / 0.25 = 0.64, exp(-0.64) = 0.5273.
        f.command = [0.0, 0.0, -0.3];
        f.s.base_ang_vel = [0.0, 0.0, 0.1];
        assert_close(t.value(&f.ctx()), (-0.64_f64).exp());
        // Optimum.
        f.s.base_ang_vel = [0.0, 0.0, -0.3];
        assert_close(t.value(&f.ctx()), 1.0);
    }

    #[test]
    fn ang_vel_xy() {
        let mut f = Fixture::standing();
        assert_close(AngVelXy.value(&f.ctx()), 0.0);
        // (0.3, -0.4, yaw 2.0 ignored): 0.09 + 0.16 = 0.25.
        f.s.base_ang_vel = [0.3, -0.4, 2.0];
        assert_close(AngVelXy.value(&f.ctx()), 0.25);
        // Turning on the spot costs nothing.
        f.s.base_ang_vel = [0.0, 0.0, 2.0];
        assert_close(AngVelXy.value(&f.ctx()), 0.0);
    }

    #[test]
    fn orientation() {
        let mut f = Fixture::standing();
        // Upright: g = (0, 0, -1).
        assert_close(Orientation.value(&f.ctx()), 0.0);
        // g = (0.1, -0.2, -0.97): 0.01 + 0.04 = 0.05.
        f.s.gravity = [0.1, -0.2, -0.97];
        assert_close(Orientation.value(&f.ctx()), 0.05);
        // Lying on its side: g = (0, 1, 0): 1.
        f.s.gravity = [0.0, 1.0, 0.0];
        assert_close(Orientation.value(&f.ctx()), 1.0);
    }

    #[test]
    fn stuck() {
        let t = Stuck {
            max_speed: 0.1,
            min_command: 0.2,
        };
        let mut f = Fixture::standing();
        // Zero command, not moving: not stuck.
        assert_close(t.value(&f.ctx()), 0.0);
        // cmd (0.3, 0), v (0.05, 0.05, vz 0.5 ignored): |v_xy| = 0.0707 <= 0.1 and
        // |cmd| 0.3 >= 0.2: 1.
        f.command = [0.3, 0.0, 0.0];
        f.s.base_lin_vel = [0.05, 0.05, 0.5];
        assert_close(t.value(&f.ctx()), 1.0);
        // Moving at 0.2 m/s: not stuck.
        f.s.base_lin_vel = [0.0, 0.2, 0.0];
        assert_close(t.value(&f.ctx()), 0.0);
        // cmd (0.1, 0.1, wz 1.0): |cmd_xy| = 0.1414 < 0.2, yaw ignored: not stuck.
        f.command = [0.1, 0.1, 1.0];
        f.s.base_lin_vel = [0.0, 0.0, 0.0];
        assert_close(t.value(&f.ctx()), 0.0);
        // Lateral command counts: cmd (0, -0.25): |cmd| 0.25 >= 0.2: 1.
        f.command = [0.0, -0.25, 0.0];
        assert_close(t.value(&f.ctx()), 1.0);
    }
}

/// `1` on every step the episode goes on: a survival bonus (not in the paper's table, scale 0
/// there; unitree_rl_gym's G1 walks with one). With `only_positive_rewards` a policy that falls
/// early loses nothing while its penalties outweigh the tracking reward; this term makes
/// staying up worth something from the first iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alive;

impl Term for Alive {
    fn name(&self) -> &'static str {
        "alive"
    }

    fn value(&self, _ctx: &StepContext<'_>) -> f64 {
        1.0
    }
}

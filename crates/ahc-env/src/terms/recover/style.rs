//! Recovery style group: posture constraints (indicator penalties) and shaping rewards for a
//! human-like stand-up.

use ahc_sim::robot::joint_index;

use super::tolerance::f_tol;
use crate::context::StepContext;
use crate::term::Term;

fn joint(name: &str) -> usize {
    joint_index(name).unwrap_or_else(|| panic!("the G1 model has no joint {name}"))
}

fn gate(h_base: f64, h_min: Option<f64>) -> f64 {
    match h_min {
        Some(h) if h_base <= h => 0.0,
        _ => 1.0,
    }
}

/// `sum_{p in {hip roll, hip yaw}} I(max_p |theta| > abs_max or min_p |theta| > both_max)`, `p`
/// the joint pair of both legs (HoST's two hip terms in one).
#[derive(Clone, Copy, Debug)]
pub struct StyleHipDeviation {
    /// Paper-order indices: hip roll (left, right), then hip yaw (left, right).
    pub pairs: [[usize; 2]; 2],
    /// Fires when either joint of a pair exceeds this |angle| [rad] (HoST 1.4).
    pub abs_max: f64,
    /// Fires when both joints of a pair exceed this |angle| [rad] (HoST 0.9).
    pub both_max: f64,
}

impl StyleHipDeviation {
    pub fn new(abs_max: f64, both_max: f64) -> Self {
        let pairs = [
            [joint("left_hip_roll_joint"), joint("right_hip_roll_joint")],
            [joint("left_hip_yaw_joint"), joint("right_hip_yaw_joint")],
        ];
        Self {
            pairs,
            abs_max,
            both_max,
        }
    }
}

impl Term for StyleHipDeviation {
    fn name(&self) -> &'static str {
        "style_hip_deviation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let q = &ctx.s.q;
        let fired = |[l, r]: [usize; 2]| {
            let (a, b) = (q[l].abs(), q[r].abs());
            a.max(b) > self.abs_max || a.min(b) > self.both_max
        };
        self.pairs.iter().filter(|&&p| fired(p)).count() as f64
    }
}

/// `I(max_knees |theta| > max or min_knees theta < min)` (one indicator for both knees, HoST).
#[derive(Clone, Copy, Debug)]
pub struct StyleKneeDeviation {
    /// Upper bound on the knee |angle| [rad] (paper 2.85).
    pub max: f64,
    /// Lower bound on the knee angle [rad] (paper -0.06; hyper-extension).
    pub min: f64,
}

impl Term for StyleKneeDeviation {
    fn name(&self) -> &'static str {
        "style_knee_deviation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.robot.knees.map(|i| ctx.s.q[i]);
        let fired = l.abs().max(r.abs()) > self.max || l.min(r) < self.min;
        f64::from(u8::from(fired))
    }
}

/// `I(theta_left_shoulder_roll < -margin or theta_right_shoulder_roll > margin)` (arms inward).
#[derive(Clone, Copy, Debug)]
pub struct StyleShoulderRollDeviation {
    /// Tolerated inward shoulder roll [rad] (paper 0.02).
    pub margin: f64,
}

impl Term for StyleShoulderRollDeviation {
    fn name(&self) -> &'static str {
        "style_shoulder_roll_deviation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.robot.shoulder_rolls.map(|i| ctx.s.q[i]);
        f64::from(u8::from(l < -self.margin || r > self.margin))
    }
}

/// `f_tol(mean_thighs(-g^thigh_z), [min, inf], 1, 0.1) [* I(h_base > gate)]`, `g^thigh` the unit
/// gravity in each thigh's frame (`-g_z = 1` when the thigh hangs straight).
#[derive(Clone, Copy, Debug)]
pub struct StyleThighOrientation {
    /// Lower bound on the mean `-g_z` (paper 0.8).
    pub min: f64,
    /// Optional base-height gate [m] (HoST's h_stage1 gate; the paper prints none).
    pub gate: Option<f64>,
}

impl Term for StyleThighOrientation {
    fn name(&self) -> &'static str {
        "style_thigh_orientation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.s.thigh_gravity;
        let up = -0.5 * (l[2] + r[2]);
        f_tol(up, [self.min, f64::INFINITY], 1.0, 0.1) * gate(ctx.base_height, self.gate)
    }
}

/// `f_tol(u_shin, [min, inf], 1, 0.1) * I(h_base > h_stage1)`, `u_shin` the mean of the two
/// shins' up-components (knee straight above ankle: 1; [`ahc_sim::pd::shin_uprightness`], from
/// the joint angles and the base's gravity direction): HoST's shank orientation, a project term
/// beside the paper's thigh row.
///
/// Why: the thigh row pays only for vertical thighs, that is for standing, so a squat with the
/// knees over the feet (shins 0.6-0.9 up), the posture a stand-up can be caught from, earns what
/// sitting with the legs out earns; HoST's row pays for it once the pelvis is above `h_stage1`.
#[derive(Clone, Copy, Debug)]
pub struct StyleShinOrientation {
    /// Lower bound on the mean up-component (HoST 0.8).
    pub min: f64,
    /// Base height above which the term is on [m] (HoST's h_stage1).
    pub h_stage1: f64,
}

impl Term for StyleShinOrientation {
    fn name(&self) -> &'static str {
        "style_shin_orientation"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let up = ahc_sim::pd::shin_uprightness(&ctx.s.q, &ctx.s.gravity);
        f_tol(up, [self.min, f64::INFINITY], 1.0, 0.1) * gate(ctx.base_height, Some(self.h_stage1))
    }
}

/// `I(|p^xy_left_foot - p^xy_right_foot| > max)`, the feet's horizontal distance (world frame).
#[derive(Clone, Copy, Debug)]
pub struct StyleFeetDistance {
    /// Largest tolerated distance [m] (paper 0.9).
    pub max: f64,
}

impl Term for StyleFeetDistance {
    fn name(&self) -> &'static str {
        "style_feet_distance"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.s.feet_pos;
        let d = (l[0] - r[0]).hypot(l[1] - r[1]);
        f64::from(u8::from(d > self.max))
    }
}

/// `exp(-2 |omega_xy|^2) * I(h_base > h_stage1)`, `omega` the base angular velocity (base frame).
#[derive(Clone, Copy, Debug)]
pub struct StyleAngVelXy {
    /// Base height above which the term is on [m].
    pub h_stage1: f64,
}

impl Term for StyleAngVelXy {
    fn name(&self) -> &'static str {
        "style_ang_vel_xy"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [wx, wy, _] = ctx.s.base_ang_vel;
        (-2.0 * (wx * wx + wy * wy)).exp() * gate(ctx.base_height, Some(self.h_stage1))
    }
}

/// `relu(v^world_z - max)^2` [m^2/s^2]: the base rising faster than `max` (a project term).
///
/// Why: the rising teachers reach standing at 1.5-2.2 m/s upward (base speed when the head
/// first passes 1 m, `recover_probe`), fly off their feet and fall again; a person stands up at
/// well under 1 m/s. Falling (negative speed) is not this term's business.
#[derive(Clone, Copy, Debug)]
pub struct StyleRiseSpeed {
    /// Upward base speed that is free [m/s].
    pub max: f64,
}

impl Term for StyleRiseSpeed {
    fn name(&self) -> &'static str {
        "style_rise_speed"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let excess = (ctx.s.base_lin_vel_world[2] - self.max).max(0.0);
        excess * excess
    }
}

/// `exp(-2 max(|p^xy_base - mean_feet p^xy_foot|^2, min_sq)) [* I(h_base > gate)]`, world frame.
#[derive(Clone, Copy, Debug)]
pub struct StyleFootDisplacement {
    /// Floor of the squared distance [m^2] (paper's clip, 0.3): closer is not rewarded more.
    pub min_sq: f64,
    /// Optional base-height gate [m] (the paper's commented-out row gates on h_stage2).
    pub gate: Option<f64>,
}

impl Term for StyleFootDisplacement {
    fn name(&self) -> &'static str {
        "style_foot_displacement"
    }
    fn value(&self, ctx: &StepContext<'_>) -> f64 {
        let [l, r] = ctx.s.feet_pos;
        let b = ctx.s.base_pos;
        let dx = b[0] - 0.5 * (l[0] + r[0]);
        let dy = b[1] - 0.5 * (l[1] + r[1]);
        let d2 = (dx * dx + dy * dy).max(self.min_sq);
        (-2.0 * d2).exp() * gate(ctx.base_height, self.gate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terms::test_support::Fixture;

    const EPS: f64 = 1e-9;

    #[test]
    fn hip_deviation_counts_pairs() {
        let t = StyleHipDeviation::new(1.4, 0.9);
        // Paper order: hip roll 1 (L), 7 (R); hip yaw 2 (L), 8 (R).
        assert_eq!(t.pairs, [[1, 7], [2, 8]]);
        let mut f = Fixture::standing();
        assert_eq!(t.value(&f.ctx()), 0.0);
        // One roll at 1.0 (< 1.4), other at 0: neither rule fires.
        f.s.q[1] = 1.0;
        assert_eq!(t.value(&f.ctx()), 0.0);
        // Both rolls past 0.9 in |angle|: the roll pair fires -> 1.
        f.s.q[7] = -0.95;
        assert_eq!(t.value(&f.ctx()), 1.0);
        // And one yaw past 1.4: the yaw pair fires too -> 2.
        f.s.q[8] = -1.5;
        assert_eq!(t.value(&f.ctx()), 2.0);
    }

    #[test]
    fn rise_speed_pays_the_square_of_the_excess_upward_speed() {
        let t = StyleRiseSpeed { max: 0.5 };
        let mut f = Fixture::standing();
        // Upward 1.5 m/s in the world frame: (1.5 - 0.5)^2 = 1; the base-frame velocity and
        // the horizontal speed do not count.
        f.s.base_lin_vel_world = [3.0, -2.0, 1.5];
        f.s.base_lin_vel = [0.0, 0.0, 9.0];
        assert!((t.value(&f.ctx()) - 1.0).abs() < EPS);
        f.s.base_lin_vel_world[2] = 0.5;
        assert_eq!(t.value(&f.ctx()), 0.0);
        f.s.base_lin_vel_world[2] = -3.0;
        assert_eq!(t.value(&f.ctx()), 0.0, "falling is not rising");
    }

    #[test]
    fn knee_deviation() {
        let t = StyleKneeDeviation {
            max: 2.85,
            min: -0.06,
        };
        let mut f = Fixture::standing();
        // Default knees 0.669: inside.
        assert_eq!(t.value(&f.ctx()), 0.0);
        f.s.q[9] = -0.07;
        assert_eq!(t.value(&f.ctx()), 1.0);
        f.s.q[9] = -0.05;
        assert_eq!(t.value(&f.ctx()), 0.0);
        // Both out still counts once.
        f.s.q[3] = 2.86;
        f.s.q[9] = -0.1;
        assert_eq!(t.value(&f.ctx()), 1.0);
    }

    #[test]
    fn shoulder_roll_deviation() {
        let t = StyleShoulderRollDeviation { margin: 0.02 };
        let mut f = Fixture::standing();
        // Defaults: left roll 0.2, right roll -0.2 (arms out).
        assert_eq!(t.value(&f.ctx()), 0.0);
        f.s.q[13] = -0.03;
        assert_eq!(t.value(&f.ctx()), 1.0);
        f.s.q[13] = 0.2;
        f.s.q[17] = 0.03;
        assert_eq!(t.value(&f.ctx()), 1.0);
    }

    #[test]
    fn shin_orientation() {
        let mut f = Fixture::standing();
        let t = StyleShinOrientation {
            min: 0.8,
            h_stage1: 0.45,
        };
        // Default pose, base upright: shins 0.94 up, inside [0.8, inf).
        assert_eq!(t.value(&f.ctx()), 1.0);
        // Straight legs (shins along the base's -z) and the base pitched so that the base's -z
        // is 0.5 up: d = 0.3, 0.1^0.09 = 0.812831...
        for i in [0, 1, 2, 3, 6, 7, 8, 9] {
            f.s.q[i] = 0.0;
        }
        f.s.gravity = [0.75f64.sqrt(), 0.0, -0.5];
        assert!((t.value(&f.ctx()) - 0.812_831).abs() < 1e-6);
        // Pelvis at or below h_stage1: off.
        f.base_height = 0.45;
        assert_eq!(t.value(&f.ctx()), 0.0);
    }

    #[test]
    fn thigh_orientation() {
        let mut f = Fixture::standing();
        let t = StyleThighOrientation {
            min: 0.8,
            gate: None,
        };
        assert_eq!(t.value(&f.ctx()), 1.0);
        // Thighs horizontal and straight: mean -g_z = 0.5 * (0 + 1) = 0.5, d = 0.3:
        // 0.1^0.09 = exp(0.09 * -2.302585) = exp(-0.207233) = 0.812831...
        f.s.thigh_gravity = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
        assert!((t.value(&f.ctx()) - 0.812_831).abs() < 1e-6);
        // Gated (HoST) and the base low: off.
        f.base_height = 0.3;
        let gated = StyleThighOrientation {
            min: 0.8,
            gate: Some(0.45),
        };
        assert_eq!(gated.value(&f.ctx()), 0.0);
        assert!((t.value(&f.ctx()) - 0.812_831).abs() < 1e-6);
    }

    #[test]
    fn feet_distance() {
        let t = StyleFeetDistance { max: 0.9 };
        let mut f = Fixture::standing();
        // Feet 0.24 m apart.
        assert_eq!(t.value(&f.ctx()), 0.0);
        // dx 0.8, dy 0.5: sqrt(0.64 + 0.25) = 0.9434 > 0.9.
        f.s.feet_pos = [[0.8, 0.25, 0.5], [0.0, -0.25, 0.0]];
        assert_eq!(t.value(&f.ctx()), 1.0);
        // dx 0.8, dy 0.4: sqrt(0.8) = 0.894 < 0.9 even with 1 m of height difference.
        f.s.feet_pos = [[0.8, 0.2, 1.0], [0.0, -0.2, 0.0]];
        assert_eq!(t.value(&f.ctx()), 0.0);
    }

    #[test]
    fn ang_vel_xy_and_its_gate() {
        let t = StyleAngVelXy { h_stage1: 0.45 };
        let mut f = Fixture::standing();
        // w = (0.3, 0.4, 5): exp(-2 * 0.25) = exp(-0.5) = 0.606531; yaw rate ignored.
        f.s.base_ang_vel = [0.3, 0.4, 5.0];
        assert!((t.value(&f.ctx()) - 0.606_530_66).abs() < 1e-8);
        f.base_height = 0.45;
        assert_eq!(t.value(&f.ctx()), 0.0);
    }

    #[test]
    fn foot_displacement() {
        let t = StyleFootDisplacement {
            min_sq: 0.3,
            gate: None,
        };
        let mut f = Fixture::standing();
        // Feet under the base: d^2 = 0 -> clipped to 0.3, exp(-0.6) = 0.548812.
        assert!((t.value(&f.ctx()) - (-0.6f64).exp()).abs() < EPS);
        // Base at x = 1, feet mean at (0, 0): d^2 = 1, exp(-2) = 0.135335.
        f.s.base_pos = [1.0, 0.0, 0.3];
        assert!((t.value(&f.ctx()) - 0.135_335_283).abs() < 1e-8);
        // Feet mean at (0.2, 0.4) and base at (1, 0): d^2 = 0.64 + 0.16 = 0.8, exp(-1.6).
        f.s.feet_pos = [[0.0, 0.5, 0.0], [0.4, 0.3, 0.0]];
        assert!((t.value(&f.ctx()) - (-1.6f64).exp()).abs() < EPS);
        // Optional gate off below it.
        f.base_height = 0.3;
        let gated = StyleFootDisplacement {
            min_sq: 0.3,
            gate: Some(0.45),
        };
        assert_eq!(gated.value(&f.ctx()), 0.0);
    }
}

//! The walking reward `r^w`: the 21 terms of the paper's appendix table "Reward Functions Used
//! in Both Training Stages" (walking half), all in [`RewardGroup::Walk`], listed by [`terms`] in
//! the table's order with the table's scales, then `alive`, a survival bonus that is not in the
//! paper (scale 0 unless a config sets it). Parameters: [`WalkTermParams`].
//!
//! Notation: `v`, `w` base linear and angular velocity (base frame), `g` unit gravity (base
//! frame), `cmd = (vx, vy, wz)`, `q, qd, qdd, tau` the 20 joints, `a_t` the action, `h_i` sole
//! height above the terrain, `v_i` and `F_i` foot velocity and contact force (world frame).
//!
//! | name | value (before the scale) | scale |
//! |---|---|---|
//! | `track_lin_vel` | `exp(-\|cmd_xy - v_xy\|^2 / sigma)` | 2.0 |
//! | `track_ang_vel` | `exp(-(cmd_wz - w_z)^2 / sigma)` | 2.0 |
//! | `joint_acc` | `sum_i qdd_i^2` | -5e-7 |
//! | `joint_vel` | `sum_i qd_i^2` | -1e-3 |
//! | `action_rate` | `\|a_t - a_{t-1}\|^2` | -0.03 |
//! | `action_smoothness` | `\|a_t - 2 a_{t-1} + a_{t-2}\|^2` | -0.05 |
//! | `ang_vel_xy` | `w_x^2 + w_y^2` | -0.05 |
//! | `orientation` | `g_x^2 + g_y^2` | -2.0 |
//! | `joint_power` | `sum_i \|tau_i\| \|qd_i\|` | -2.5e-5 |
//! | `feet_clearance` | `sum_feet (h_i - h_target)^2 \|v_i,xy\|` | -0.25 |
//! | `feet_stumble` | `I(exists i: \|F_i,xy\| >= ratio \|F_i,z\|, F_i,xy != 0)` | -1.0 |
//! | `torques` | `sum_i tau_i^2` | -1e-5 |
//! | `arm_deviation` | `sum_arms \|q_i - q_default,i\|` | -0.5 |
//! | `hip_deviation` | `sum_hips \|q_i - q_default,i\|` (hip roll and yaw by default) | -0.5 |
//! | `joint_pos_limits` | `sum_i max(lo_i - q_i, 0) + max(q_i - hi_i, 0)` (soft limits) | -2.0 |
//! | `joint_vel_limits` | `sum_i max(\|qd_i\| - qd_soft,i, 0)` | -1.0 |
//! | `torque_limits` | `sum_i max(\|tau_i\| - tau_soft,i, 0)` | -1.0 |
//! | `feet_slippage` | `sum_feet \|v_i\| I(contact_i)` (3D velocity) | -0.25 |
//! | `collision` | `n_collision` (penalized bodies in contact) | -15.0 |
//! | `feet_air_time` | `sum_feet (t_air,i - 0.5) I(first contact_i) I(\|cmd_xy\| > 0.1)` | 1.0 |
//! | `stuck` | `I(\|v_xy\| <= 0.1) I(\|cmd_xy\| >= 0.2)` | -1.0 |
//! | `alive` (not in the paper) | `1` | 0.0 (the cpu walk preset sets 2.0) |
//!
//! Where the paper is not explicit, these choices are made (each term's doc says more):
//! - Velocity tracking, `ang_vel_xy`, `stuck`: base-frame velocities (legged_gym), compared with
//!   the command given in the heading frame; the yaw rate is the base-frame `w_z`.
//! - `joint_acc` uses the simulator's joint accelerations of the last physics substep
//!   (`RobotState::qdd`), not legged_gym's finite difference over the policy step.
//! - `feet_clearance` measures the sole site's height above the terrain under the foot (it reads
//!   about 0 when the foot stands flat) and the foot's horizontal speed in the world frame; both
//!   feet count (a standing foot has no speed, so it costs nothing).
//! - `feet_stumble` keeps the paper's `>=`, but a foot with no horizontal force (a foot in the
//!   air) never stumbles, otherwise `0 >= 3 * 0` would fire for every swing foot.
//! - `hip_deviation` counts hip roll and yaw only (as the public codes this table follows do);
//!   hip pitch, the joint that walks, is included only with `hip_deviation_pitch`.
//! - Limit terms use [`crate::context::RobotInfo`]'s soft limits; the velocity limit term has no
//!   per-joint clip at 1 rad/s (legged_gym has one, the paper prints a plain ReLU).
//! - `feet_slippage` uses the full 3D foot velocity (the paper prints `|v_foot|`, no `xy`) and the
//!   env's contact flags.
//! - `feet_air_time` is zero for a near-zero planar command (legged_gym); the yaw command does
//!   not count.
//! - `stuck` uses the planar speed (the vertical velocity is ignored) and the planar command.
//! - The thresholds 0.5 s, 0.1 m/s, 0.2 m/s, 3 and the targets are [`WalkTermParams`] fields.

mod base;
mod contact;
mod limits;
mod params;
mod smooth;

pub use base::{Alive, AngVelXy, Orientation, Stuck, TrackAngVel, TrackLinVel};
pub use contact::{Collision, FeetAirTime, FeetClearance, FeetSlippage, FeetStumble};
pub use limits::{ArmDeviation, HipDeviation, JointPosLimits, JointVelLimits, TorqueLimits};
pub use params::WalkTermParams;
pub use smooth::{ActionRate, ActionSmoothness, JointAcc, JointPower, JointVel, Torques};

use crate::term::{RewardGroup, TermEntry};

/// The paper's walking terms in the table's order, with its scales, all in the walk group.
pub fn terms(p: &WalkTermParams) -> Vec<TermEntry> {
    let air_time = FeetAirTime {
        target: p.air_time_target,
        min_command: p.air_time_min_command,
    };
    let stuck = Stuck {
        max_speed: p.stuck_max_speed,
        min_command: p.stuck_min_command,
    };
    let g = RewardGroup::Walk;
    vec![
        TermEntry::new(
            TrackLinVel {
                sigma: p.tracking_sigma,
            },
            2.0,
            g,
        ),
        TermEntry::new(
            TrackAngVel {
                sigma: p.tracking_sigma,
            },
            2.0,
            g,
        ),
        TermEntry::new(JointAcc, -5e-7, g),
        TermEntry::new(JointVel, -1e-3, g),
        TermEntry::new(ActionRate, -0.03, g),
        TermEntry::new(ActionSmoothness, -0.05, g),
        TermEntry::new(AngVelXy, -0.05, g),
        TermEntry::new(Orientation, -2.0, g),
        TermEntry::new(JointPower, -2.5e-5, g),
        TermEntry::new(
            FeetClearance {
                target: p.feet_clearance_target,
            },
            -0.25,
            g,
        ),
        TermEntry::new(
            FeetStumble {
                ratio: p.stumble_ratio,
            },
            -1.0,
            g,
        ),
        TermEntry::new(Torques, -1e-5, g),
        TermEntry::new(ArmDeviation, -0.5, g),
        TermEntry::new(
            HipDeviation {
                with_pitch: p.hip_deviation_pitch,
            },
            -0.5,
            g,
        ),
        TermEntry::new(JointPosLimits, -2.0, g),
        TermEntry::new(JointVelLimits, -1.0, g),
        TermEntry::new(TorqueLimits, -1.0, g),
        TermEntry::new(FeetSlippage, -0.25, g),
        TermEntry::new(Collision, -15.0, g),
        TermEntry::new(air_time, 1.0, g),
        TermEntry::new(stuck, -1.0, g),
        TermEntry::new(Alive, 0.0, g),
    ]
}

/// `x^2 + y^2` of the first two components.
fn sq_xy(v: &[f64; 3]) -> f64 {
    v[0] * v[0] + v[1] * v[1]
}

/// Euclidean norm of the first two components.
fn norm_xy(v: &[f64; 3]) -> f64 {
    sq_xy(v).sqrt()
}

/// Asserts `a` equals the hand-computed `b` to 1e-9 relative (1e-12 absolute near 0).
#[cfg(test)]
#[track_caller]
fn assert_close(a: f64, b: f64) {
    let tol = 1e-12_f64.max(1e-9 * b.abs());
    assert!((a - b).abs() <= tol, "got {a}, expected {b}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terms::test_support::Fixture;

    /// The walking half of the paper's table, as printed: (term, scale).
    const PAPER: [(&str, f64); 21] = [
        ("track_lin_vel", 2.0),       // Track lin. vel.
        ("track_ang_vel", 2.0),       // Track ang. vel.
        ("joint_acc", -5e-7),         // Joint acc.
        ("joint_vel", -1e-3),         // Joint vel.
        ("action_rate", -0.03),       // Action rate
        ("action_smoothness", -0.05), // Action smoothness
        ("ang_vel_xy", -0.05),        // Angular vel. (xy)
        ("orientation", -2.0),        // Orientation
        ("joint_power", -2.5e-5),     // Joint power
        ("feet_clearance", -0.25),    // Feet clearance
        ("feet_stumble", -1.0),       // Feet stumble
        ("torques", -1e-5),           // Torques
        ("arm_deviation", -0.5),      // Arm joint deviations
        ("hip_deviation", -0.5),      // Hip joint deviations
        ("joint_pos_limits", -2.0),   // Joint pos. limits
        ("joint_vel_limits", -1.0),   // Joint vel. limits
        ("torque_limits", -1.0),      // Torque limits
        ("feet_slippage", -0.25),     // Feet slippage
        ("collision", -15.0),         // Collision
        ("feet_air_time", 1.0),       // Feet air time
        ("stuck", -1.0),              // Stuck
    ];

    #[test]
    fn default_terms_are_the_papers_table() {
        let list = terms(&WalkTermParams::default());
        assert_eq!(list.len(), 22, "the paper's 21 and alive");
        assert_eq!((list[21].term.name(), list[21].scale), ("alive", 0.0));
        for (e, (name, scale)) in list.iter().zip(PAPER) {
            assert_eq!(e.term.name(), name);
            assert_eq!(e.scale, scale, "{name}");
            assert_eq!(e.group, RewardGroup::Walk, "{name}");
        }
        let mut names: Vec<_> = list.iter().map(|e| e.term.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 22, "names must be unique");
    }

    #[test]
    fn standing_still_with_zero_command_is_optimal() {
        // Default pose, at rest, upright, feet flat, zero actions and command: both tracking
        // kernels exp(0) = 1, every penalty 0, no first contact so no air time reward; `alive`
        // is 1 on every step.
        let f = Fixture::standing();
        let ctx = f.ctx();
        for e in terms(&WalkTermParams::default()) {
            let want = if e.term.name().starts_with("track_") || e.term.name() == "alive" {
                1.0
            } else {
                0.0
            };
            assert_close(e.term.value(&ctx), want);
        }
    }

    #[test]
    fn params_reach_the_terms() {
        // sigma 1.0 instead of 0.25: cmd (vx 1, wz 0.5), v 0, w 0: lin exp(-1 / 1) = 0.3679,
        // yaw exp(-0.25 / 1) = 0.7788.
        let p = WalkTermParams {
            tracking_sigma: 1.0,
            ..Default::default()
        };
        let mut f = Fixture::standing();
        f.command = [1.0, 0.0, 0.5];
        assert_close(terms(&p)[0].term.value(&f.ctx()), (-1.0_f64).exp());
        assert_close(terms(&p)[1].term.value(&f.ctx()), (-0.25_f64).exp());
        f.command = [0.0; 3];
        // hip pitch +0.5 rad counts only with hip_deviation_pitch.
        f.s.q[0] += 0.5;
        assert_close(
            terms(&WalkTermParams::default())[13].term.value(&f.ctx()),
            0.0,
        );
        let p = WalkTermParams {
            hip_deviation_pitch: true,
            ..Default::default()
        };
        assert_close(terms(&p)[13].term.value(&f.ctx()), 0.5);
    }

    #[test]
    fn every_threshold_param_reaches_its_term() {
        let value = |p: &WalkTermParams, name: &str, f: &Fixture| {
            let list = terms(p);
            let e = list.iter().find(|e| e.term.name() == name).unwrap();
            e.term.value(&f.ctx())
        };
        let d = WalkTermParams::default();
        let mut f = Fixture::standing();
        // Left foot at h 0 moving 1 m/s sideways: target 0.08: 0.0064; target 0.1: 0.01.
        f.feet_height = [0.0, 0.0];
        f.s.feet_vel[0] = [0.0, 1.0, 0.0];
        assert_close(value(&d, "feet_clearance", &f), 0.0064);
        let p = WalkTermParams {
            feet_clearance_target: 0.1,
            ..d.clone()
        };
        assert_close(value(&p, "feet_clearance", &f), 0.01);
        // F = (400, 0, 100): 400 >= 3 * 100 stumbles; with ratio 5, 400 < 500 does not.
        f.s.feet_force[0] = [400.0, 0.0, 100.0];
        assert_close(value(&d, "feet_stumble", &f), 1.0);
        let p = WalkTermParams {
            stumble_ratio: 5.0,
            ..d.clone()
        };
        assert_close(value(&p, "feet_stumble", &f), 0.0);
        // Left lands after 0.6 s, cmd 0.15 m/s: target 0.5: 0.1; target 0.4: 0.2;
        // min command 0.2: 0.
        f.command = [0.15, 0.0, 0.0];
        f.feet.first_contact = [true, false];
        f.feet.air_time = [0.6, 0.0];
        assert_close(value(&d, "feet_air_time", &f), 0.1);
        let p = WalkTermParams {
            air_time_target: 0.4,
            ..d.clone()
        };
        assert_close(value(&p, "feet_air_time", &f), 0.2);
        let p = WalkTermParams {
            air_time_min_command: 0.2,
            ..d.clone()
        };
        assert_close(value(&p, "feet_air_time", &f), 0.0);
        // cmd 0.15 < 0.2: not stuck; min command 0.1: stuck; max speed 0 with v 0.05: not.
        f.s.base_lin_vel = [0.05, 0.0, 0.0];
        assert_close(value(&d, "stuck", &f), 0.0);
        let p = WalkTermParams {
            stuck_min_command: 0.1,
            ..d.clone()
        };
        assert_close(value(&p, "stuck", &f), 1.0);
        let p = WalkTermParams {
            stuck_max_speed: 0.0,
            ..p
        };
        assert_close(value(&p, "stuck", &f), 0.0);
    }
}

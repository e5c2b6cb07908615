//! The paper's fail-recovery reward `r^r` (appendix table "Reward Functions Used in Both
//! Training Stages", lower half) in HoST's four groups, one struct per term.
//!
//! Notation: `g` unit gravity in the base frame (`(0, 0, -1)` upright), `omega` / `v` base
//! angular / linear velocity in the base frame, `h_base` / `h_head` base / head height above the
//! terrain, `theta` joint angles, `a_t` actions, `p` world positions, `I(.)` the indicator,
//! `f_tol` the Gaussian tolerance of [`tolerance::f_tol`].
//!
//! | name | formula | scale | group |
//! |---|---|---|---|
//! | `task_orientation` | `f_tol(-g_z, [0.99, inf], 1, 0.05)` | 1.0 | task |
//! | `task_head_height` | `f_tol(h_head, [1, inf], 1, 0.1)` | 1.0 | task |
//! | `style_hip_deviation` | `sum_{roll, yaw pairs} I(max\|theta\| > 1.4 or min\|theta\| > 0.9)` | -10.0 | style |
//! | `style_knee_deviation` | `I(max_knees \|theta\| > 2.85 or min_knees theta < -0.06)` | -0.25 | style |
//! | `style_shoulder_roll_deviation` | `I(theta_l < -0.02 or theta_r > 0.02)` | -2.5 | style |
//! | `style_thigh_orientation` | `f_tol(mean_thighs(-g^thigh_z), [0.8, inf], 1, 0.1)` | 10.0 | style |
//! | `style_feet_distance` | `I(\|p^xy_l - p^xy_r\| > 0.9)` | -10.0 | style |
//! | `style_ang_vel_xy` | `exp(-2 \|omega_xy\|^2) I(h_base > h_stage1)` | 25.0 | style |
//! | `style_foot_displacement` | `exp(-2 max(\|p^xy_base - mean_feet p^xy\|^2, 0.3))` | 2.5 | style |
//! | `reg_joint_acc` | `\|qdd\|^2` | -2.5e-7 | regularization |
//! | `reg_joint_vel` | `\|qd\|^2` | -1e-3 | regularization |
//! | `reg_action_rate` | `\|a_t - a_{t-1}\|^2` | -0.01 | regularization |
//! | `reg_action_smoothness` | `\|a_t - 2 a_{t-1} + a_{t-2}\|^2` | -0.05 | regularization |
//! | `reg_torques` | `sum tau^2` | -1e-5 | regularization |
//! | `reg_joint_power` | `sum \|tau\| \|qd\|` | -2.5e-5 | regularization |
//! | `reg_joint_tracking` | `sum (q_target - q)^2` | -2.5e-5 | regularization |
//! | `reg_joint_pos_limits` | `sum relu(lo - q) + relu(q - hi)` (soft limits) | -2.0 | regularization |
//! | `reg_joint_vel_limits` | `sum relu(\|qd\| - qd_max)` (soft limits) | -1.0 | regularization |
//! | `post_ang_vel_xy` | `exp(-2 \|omega_xy\|^2) I(h_base > h_stage3)` | 10.0 | post_task |
//! | `post_lin_vel_xy` | `exp(-5 \|v_xy\|^2) I(h_base > h_stage3)` | 10.0 | post_task |
//! | `post_orientation` | `exp(-5 \|g_xy\|^2) I(h_base > h_stage3)` | 10.0 | post_task |
//! | `post_base_height` | `exp(-20 \|h_base - 0.75\|) I(h_base > h_stage3)` | 10.0 | post_task |
//! | `post_joint_deviation` | `exp(-0.1 sum (theta - theta_default)^2) I(h_base > h_stage3)` | 10.0 | post_task |
//! | `post_feet_distance` | `(1 - f_tol(y_l - y_r, [0.3, 0.4], 0.1, 0.05)) I(h_base > h_stage3)` | -5.0 | post_task |
//!
//!
//! After the table, terms of this project (scale 0 unless a preset sets one):
//!
//! | name | formula | scale | group |
//! |---|---|---|---|
//! | `post_fall_after_standing` | `I(h_base < 0.5 after h_head reached 1 m)`, once per fall | 0 | post_task |
//! | `style_rise_speed` | `relu(v^world_z - v_rise)^2`, `v_rise` = `rise_speed_max` | 0 | style |
//! | `style_shin_orientation` | `f_tol(mean_shins(u), [0.8, inf], 1, 0.1) I(h_base > h_stage1)`, `u` the shin's up-component (HoST's shank row) | 0 | style |
//!
//! The task group multiplies its terms (HoST; see `crate::term::Combine`), so both task scales
//! are 1.
//!
//! Readings of the table (where it is garbled, silent or differs from HoST):
//! - Stage heights: the table names `h_stage1..3` without values. From HoST's G1 config:
//!   `h_stage1 = 0.45` (its phase 1), `h_stage2 = 0.45` (phase 2), `h_stage3 = 0.65` (phase 3).
//!   `h_stage2` gates only the optional foot-displacement gate (the paper's commented-out row).
//! - Orientation: `-theta^z_base` is `-g_z`.
//! - Head height: above the terrain under the base (HoST: above the feet's mean height).
//! - Hip joint deviation: the printed `I(max|theta| > 0.9 or min|theta| < 0.8)` fires for any
//!   standing pose; implemented is HoST's rule on the hip roll pair and the hip yaw pair
//!   separately (each fires when either joint leaves `|theta| <= 1.4` or both leave
//!   `|theta| <= 0.9`), summed, so the term is 0, 1 or 2 and the scale -10 equals HoST's two
//!   -10 terms.
//! - Knee deviation: the printed `min|theta| < -0.06` can never hold; HoST's `min theta < -0.06`
//!   (hyper-extension) is used, one indicator for both knees.
//! - Thigh orientation: `theta^z_thigh` is `-g^thigh_z`, the thigh's up-component from the
//!   gravity in the thigh frame. HoST's row measures the shank from knee to foot instead,
//!   gated on `h_stage1`; that is not the same idea (a squat has its shins up and its thighs
//!   flat), so it is a project term of its own, `style_shin_orientation`. The thigh row's gate
//!   is `gate_thigh_orientation` (off by default: the table prints none).
//! - Feet distance: the xy distance (not squared; HoST's norm) against 0.9 m.
//! - Foot displacement: the printed `clip(-2 d^2, 0.3, inf)` is constant; HoST's
//!   `exp(-2 max(d^2, 0.3))` is used, `d` the xy distance from the base (pelvis) to the feet's
//!   mean xy (HoST rewards each foot separately, gated on `h_stage3` and a lifted-foot check;
//!   the table's one row is ungated).
//! - Target joint track: the printed formula repeats joint power; HoST's tracking error
//!   `|q_target - q|^2` is used, with the paper's scale -2.5e-5 (HoST -2.5e-4).
//! - Joint acceleration: the simulator's `qdd` of the last substep (HoST differences `qd` over a
//!   policy step). Velocity limits: no per-joint clip (HoST clips each at 1 rad/s).
//! - Post-task: all six rows gated on `h_stage3` (the table prints it on the first four).
//!   Target joint deviations: all 20 joints (HoST: upper body only).
//! - Target feet distance: `y` is lateral in the base's heading (yaw) frame. The row prints
//!   `f_tol` (1 inside [0.3, 0.4] m) with scale -5, which would push the feet out of the band;
//!   the term is `1 - f_tol`, 0 in the band, so -5 penalizes leaving it.

pub mod post_task;
pub mod regularization;
pub mod style;
pub mod task;
pub mod tolerance;

use crate::term::{Renamed, RewardGroup, TermEntry};
use crate::terms::walk;

pub use tolerance::f_tol;

/// Parameters of the recovery terms; the defaults are the paper's (HoST's where it gives none).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RecoverTermParams {
    /// `h_stage1` [m]: `style_ang_vel_xy` (and the optional thigh gate) is on above this base
    /// height. HoST's phase-1 height, 0.45.
    pub h_stage1: f64,
    /// `h_stage2` [m]: the optional foot-displacement gate. HoST's phase-2 height, 0.45.
    pub h_stage2: f64,
    /// `h_stage3` [m]: the post-task terms are on above this base height. HoST's phase-3
    /// height, 0.65.
    pub h_stage3: f64,
    /// Lower bound of `-g_z` in `task_orientation` [-] (paper 0.99).
    pub orientation_min: f64,
    /// Lower bound of the head height in `task_head_height` [m] (paper 1.0).
    pub head_height_min: f64,
    /// Hip band [rad]: a roll or yaw pair fires when either joint's |angle| exceeds this
    /// (HoST 1.4).
    pub hip_abs_max: f64,
    /// Hip band [rad]: a roll or yaw pair fires when both joints' |angle| exceed this (HoST 0.9).
    pub hip_both_max: f64,
    /// Knee band upper end [rad], on |angle| (paper 2.85).
    pub knee_max: f64,
    /// Knee band lower end [rad] (paper -0.06).
    pub knee_min: f64,
    /// Inward shoulder roll tolerated [rad] (paper 0.02).
    pub shoulder_roll_margin: f64,
    /// Lower bound of the thighs' mean up-component in `style_thigh_orientation` [-] (paper 0.8).
    pub thigh_up_min: f64,
    /// Gate `style_thigh_orientation` on `h_base > h_stage1` as HoST does [bool] (the paper
    /// prints no gate; default false).
    pub gate_thigh_orientation: bool,
    /// Feet xy distance above which `style_feet_distance` fires [m] (paper 0.9).
    pub feet_distance_max: f64,
    /// Floor of the squared base-to-feet xy distance in `style_foot_displacement` [m^2]
    /// (paper's clip, 0.3).
    pub foot_displacement_min_sq: f64,
    /// Gate `style_foot_displacement` on `h_base > h_stage2` as the paper's commented-out row
    /// does [bool] (default false: the active row is ungated).
    pub gate_foot_displacement: bool,
    /// Target base height of `post_base_height` [m] (paper 0.75).
    pub base_height_target: f64,
    /// Wanted lateral feet distance in `post_feet_distance` [m] (paper [0.3, 0.4]).
    pub feet_distance_band: [f64; 2],
    /// Margin of `post_feet_distance`'s tolerance [m] (paper 0.1).
    pub feet_distance_margin: f64,
    /// Lower bound of the shins' mean up-component in `style_shin_orientation` [-] (HoST 0.8).
    pub shin_up_min: f64,
    /// Upward base speed above which `style_rise_speed` penalizes [m/s] (a project term;
    /// 0.6: a brisk human stand-up).
    pub rise_speed_max: f64,
}

impl Default for RecoverTermParams {
    fn default() -> Self {
        Self {
            h_stage1: 0.45,
            h_stage2: 0.45,
            h_stage3: 0.65,
            orientation_min: 0.99,
            head_height_min: 1.0,
            hip_abs_max: 1.4,
            hip_both_max: 0.9,
            knee_max: 2.85,
            knee_min: -0.06,
            shoulder_roll_margin: 0.02,
            thigh_up_min: 0.8,
            gate_thigh_orientation: false,
            feet_distance_max: 0.9,
            foot_displacement_min_sq: 0.3,
            gate_foot_displacement: false,
            base_height_target: 0.75,
            feet_distance_band: [0.3, 0.4],
            feet_distance_margin: 0.1,
            shin_up_min: 0.8,
            rise_speed_max: 0.6,
        }
    }
}

impl RecoverTermParams {
    /// Checks ranges and orderings; the error names the field and its value.
    pub fn validate(&self) -> Result<(), String> {
        let p = self;
        let [lo, hi] = p.feet_distance_band;
        let unit = -1.0..=1.0;
        // (field, value, requirement holds, requirement); every value must also be finite.
        #[rustfmt::skip]
        let rules: [(&str, f64, bool, String); 19] = [
            ("h_stage1", p.h_stage1, p.h_stage1 > 0.0, "> 0".into()),
            ("h_stage2", p.h_stage2, p.h_stage2 >= p.h_stage1, format!(">= h_stage1 = {}", p.h_stage1)),
            ("h_stage3", p.h_stage3, p.h_stage3 >= p.h_stage2, format!(">= h_stage2 = {}", p.h_stage2)),
            ("orientation_min", p.orientation_min, unit.contains(&p.orientation_min), "in [-1, 1]".into()),
            ("head_height_min", p.head_height_min, p.head_height_min > 0.0, "> 0".into()),
            ("hip_both_max", p.hip_both_max, p.hip_both_max > 0.0, "> 0".into()),
            ("hip_abs_max", p.hip_abs_max, p.hip_abs_max >= p.hip_both_max,
                format!(">= hip_both_max = {}", p.hip_both_max)),
            ("knee_min", p.knee_min, true, String::new()),
            ("knee_max", p.knee_max, p.knee_max > p.knee_min, format!("> knee_min = {}", p.knee_min)),
            ("shoulder_roll_margin", p.shoulder_roll_margin, p.shoulder_roll_margin >= 0.0, ">= 0".into()),
            ("thigh_up_min", p.thigh_up_min, unit.contains(&p.thigh_up_min), "in [-1, 1]".into()),
            ("shin_up_min", p.shin_up_min, unit.contains(&p.shin_up_min), "in [-1, 1]".into()),
            ("feet_distance_max", p.feet_distance_max, p.feet_distance_max > 0.0, "> 0".into()),
            ("foot_displacement_min_sq", p.foot_displacement_min_sq, p.foot_displacement_min_sq >= 0.0,
                ">= 0".into()),
            ("base_height_target", p.base_height_target, p.base_height_target > 0.0, "> 0".into()),
            ("feet_distance_band[0]", lo, lo >= 0.0, ">= 0".into()),
            ("feet_distance_band[1]", hi, hi > lo, format!("> feet_distance_band[0] = {lo}")),
            ("feet_distance_margin", p.feet_distance_margin, p.feet_distance_margin >= 0.0, ">= 0".into()),
            ("rise_speed_max", p.rise_speed_max, p.rise_speed_max >= 0.0, ">= 0".into()),
        ];
        for (field, v, holds, req) in rules {
            if !v.is_finite() || !holds {
                let req = if req.is_empty() {
                    String::new()
                } else {
                    format!(" and {req}")
                };
                return Err(format!(
                    "recover term param {field} = {v}: must be finite{req}"
                ));
            }
        }
        Ok(())
    }
}

/// Every term of the paper's recovery table, in the table's order, with its scale and group.
pub fn terms(p: &RecoverTermParams) -> Vec<TermEntry> {
    use RewardGroup::{PostTask, Regularization, Style, Task};
    use post_task::*;
    use regularization::*;
    use style::*;
    use task::*;
    let h3 = p.h_stage3;
    vec![
        TermEntry::new(
            TaskOrientation {
                min: p.orientation_min,
            },
            1.0,
            Task,
        ),
        TermEntry::new(
            TaskHeadHeight {
                min: p.head_height_min,
            },
            1.0,
            Task,
        ),
        TermEntry::new(
            StyleHipDeviation::new(p.hip_abs_max, p.hip_both_max),
            -10.0,
            Style,
        ),
        TermEntry::new(
            StyleKneeDeviation {
                max: p.knee_max,
                min: p.knee_min,
            },
            -0.25,
            Style,
        ),
        TermEntry::new(
            StyleShoulderRollDeviation {
                margin: p.shoulder_roll_margin,
            },
            -2.5,
            Style,
        ),
        TermEntry::new(
            StyleThighOrientation {
                min: p.thigh_up_min,
                gate: p.gate_thigh_orientation.then_some(p.h_stage1),
            },
            10.0,
            Style,
        ),
        TermEntry::new(
            StyleFeetDistance {
                max: p.feet_distance_max,
            },
            -10.0,
            Style,
        ),
        TermEntry::new(
            StyleAngVelXy {
                h_stage1: p.h_stage1,
            },
            25.0,
            Style,
        ),
        TermEntry::new(
            StyleFootDisplacement {
                min_sq: p.foot_displacement_min_sq,
                gate: p.gate_foot_displacement.then_some(p.h_stage2),
            },
            2.5,
            Style,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_joint_acc",
                term: walk::JointAcc,
            },
            -2.5e-7,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_joint_vel",
                term: walk::JointVel,
            },
            -1e-3,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_action_rate",
                term: walk::ActionRate,
            },
            -0.01,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_action_smoothness",
                term: walk::ActionSmoothness,
            },
            -0.05,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_torques",
                term: walk::Torques,
            },
            -1e-5,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_joint_power",
                term: walk::JointPower,
            },
            -2.5e-5,
            Regularization,
        ),
        TermEntry::new(RegJointTracking, -2.5e-5, Regularization),
        TermEntry::new(
            Renamed {
                name: "reg_joint_pos_limits",
                term: walk::JointPosLimits,
            },
            -2.0,
            Regularization,
        ),
        TermEntry::new(
            Renamed {
                name: "reg_joint_vel_limits",
                term: walk::JointVelLimits,
            },
            -1.0,
            Regularization,
        ),
        TermEntry::new(PostAngVelXy { h_stage3: h3 }, 10.0, PostTask),
        TermEntry::new(PostLinVelXy { h_stage3: h3 }, 10.0, PostTask),
        TermEntry::new(PostOrientation { h_stage3: h3 }, 10.0, PostTask),
        TermEntry::new(
            PostBaseHeight {
                h_stage3: h3,
                target: p.base_height_target,
            },
            10.0,
            PostTask,
        ),
        TermEntry::new(PostJointDeviation { h_stage3: h3 }, 10.0, PostTask),
        TermEntry::new(
            PostFeetDistance {
                h_stage3: h3,
                band: p.feet_distance_band,
                margin: p.feet_distance_margin,
            },
            -5.0,
            PostTask,
        ),
        // Project terms after the table (scale 0: off unless a preset or `recover.scales`
        // sets them).
        TermEntry::new(PostFallAfterStanding, 0.0, PostTask),
        TermEntry::new(
            StyleRiseSpeed {
                max: p.rise_speed_max,
            },
            0.0,
            Style,
        ),
        TermEntry::new(
            StyleShinOrientation {
                min: p.shin_up_min,
                h_stage1: p.h_stage1,
            },
            0.0,
            Style,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use std::collections::HashSet;

    use super::*;
    use crate::terms::test_support::Fixture;
    use RewardGroup::{PostTask, Regularization, Style, Task};

    /// The paper's recovery table as printed: row, scale, group; and the name we give the row.
    const TABLE: [(&str, &str, f64, RewardGroup); 24] = [
        ("Orientation", "task_orientation", 1.0, Task),
        ("Head height", "task_head_height", 1.0, Task),
        ("Hip joint deviation", "style_hip_deviation", -10.0, Style),
        ("Knee deviation", "style_knee_deviation", -0.25, Style),
        (
            "Shoulder roll deviation",
            "style_shoulder_roll_deviation",
            -2.5,
            Style,
        ),
        ("Thigh orientation", "style_thigh_orientation", 10.0, Style),
        ("Feet distance", "style_feet_distance", -10.0, Style),
        ("Angular vel. (x,y)", "style_ang_vel_xy", 25.0, Style),
        ("Foot displacement", "style_foot_displacement", 2.5, Style),
        ("Joint acc.", "reg_joint_acc", -2.5e-7, Regularization),
        ("Joint vel.", "reg_joint_vel", -1e-3, Regularization),
        ("Action rate", "reg_action_rate", -0.01, Regularization),
        (
            "Action smoothness",
            "reg_action_smoothness",
            -0.05,
            Regularization,
        ),
        ("Torques", "reg_torques", -1e-5, Regularization),
        ("Joint power", "reg_joint_power", -2.5e-5, Regularization),
        (
            "Target joint track",
            "reg_joint_tracking",
            -2.5e-5,
            Regularization,
        ),
        (
            "Joint pos. limits",
            "reg_joint_pos_limits",
            -2.0,
            Regularization,
        ),
        (
            "Joint vel. limits",
            "reg_joint_vel_limits",
            -1.0,
            Regularization,
        ),
        ("Angular vel. (x,y)", "post_ang_vel_xy", 10.0, PostTask),
        ("Base lin. vel. (x,y)", "post_lin_vel_xy", 10.0, PostTask),
        ("Orientation", "post_orientation", 10.0, PostTask),
        ("Base height", "post_base_height", 10.0, PostTask),
        (
            "Target joint deviations",
            "post_joint_deviation",
            10.0,
            PostTask,
        ),
        ("Target feet distance", "post_feet_distance", -5.0, PostTask),
    ];

    /// Terms this project adds after the table, in order.
    const PROJECT_TERMS: [&str; 3] = [
        "post_fall_after_standing",
        "style_rise_speed",
        "style_shin_orientation",
    ];

    #[test]
    fn terms_match_the_paper_table_in_order() {
        let list = terms(&RecoverTermParams::default());
        assert_eq!(list.len(), TABLE.len() + PROJECT_TERMS.len());
        for (e, name) in list[TABLE.len()..].iter().zip(PROJECT_TERMS) {
            assert_eq!(
                (e.term.name(), e.scale),
                (name, 0.0),
                "project terms are off"
            );
        }
        for (e, (row, name, scale, group)) in list.iter().zip(TABLE) {
            assert_eq!(e.term.name(), name, "row {row}");
            assert_eq!(e.scale, scale, "row {row} ({name})");
            assert_eq!(e.group, group, "row {row} ({name})");
        }
        let names: HashSet<_> = list.iter().map(|e| e.term.name()).collect();
        assert_eq!(names.len(), list.len(), "duplicate term names");
        // Group sizes as printed: task 2, style 7, regularization 9, post-task 6.
        for (g, n) in [(Task, 2), (Style, 7), (Regularization, 9), (PostTask, 6)] {
            let table = list[..TABLE.len()].iter().filter(|e| e.group == g).count();
            assert_eq!(table, n, "{g:?}");
        }
    }

    #[test]
    fn names_are_snake_case() {
        for e in terms(&RecoverTermParams::default()) {
            let n = e.term.name();
            assert!(
                n.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
                "{n}"
            );
        }
    }

    #[test]
    fn defaults_are_valid_and_hosts_stage_heights() {
        let p = RecoverTermParams::default();
        assert_eq!(p.validate(), Ok(()));
        assert_eq!((p.h_stage1, p.h_stage2, p.h_stage3), (0.45, 0.45, 0.65));
        assert_eq!(p.base_height_target, 0.75);
        assert_eq!(p.feet_distance_band, [0.3, 0.4]);
    }

    #[test]
    fn validate_rejects_bad_stage_order() {
        let p = RecoverTermParams {
            h_stage3: 0.4,
            ..Default::default()
        };
        let e = p.validate().unwrap_err();
        assert!(e.contains("h_stage3") && e.contains("0.4"), "{e}");
        let p = RecoverTermParams {
            h_stage1: 0.5,
            h_stage2: 0.45,
            ..Default::default()
        };
        let e = p.validate().unwrap_err();
        assert!(
            e.contains("h_stage2") && e.contains("h_stage1 = 0.5"),
            "{e}"
        );
    }

    #[test]
    fn validate_rejects_other_bad_values() {
        let cases = [
            (
                RecoverTermParams {
                    h_stage1: 0.0,
                    ..Default::default()
                },
                "h_stage1",
            ),
            (
                RecoverTermParams {
                    hip_abs_max: 0.5,
                    ..Default::default()
                },
                "hip_abs_max",
            ),
            (
                RecoverTermParams {
                    knee_max: -1.0,
                    ..Default::default()
                },
                "knee_max",
            ),
            (
                RecoverTermParams {
                    feet_distance_band: [0.4, 0.3],
                    ..Default::default()
                },
                "feet_distance_band[1]",
            ),
            (
                RecoverTermParams {
                    base_height_target: f64::NAN,
                    ..Default::default()
                },
                "base_height_target",
            ),
            (
                RecoverTermParams {
                    orientation_min: 1.5,
                    ..Default::default()
                },
                "orientation_min",
            ),
        ];
        for (p, field) in cases {
            let e = p.validate().unwrap_err();
            assert!(e.contains(field), "{field}: {e}");
        }
    }

    #[test]
    fn config_defaults_and_unknown_fields() {
        let p: RecoverTermParams =
            toml::from_str("h_stage3 = 0.7\nfeet_distance_band = [0.25, 0.35]").unwrap();
        assert_eq!(p.h_stage3, 0.7);
        assert_eq!(p.feet_distance_band, [0.25, 0.35]);
        assert_eq!(p.h_stage1, 0.45);
        assert!(toml::from_str::<RecoverTermParams>("h_stage4 = 1.0").is_err());
        let back: RecoverTermParams = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn params_reach_the_terms() {
        let f = Fixture::standing();
        let value = |p: &RecoverTermParams, name: &str| {
            let list = terms(p);
            let e = list.iter().find(|e| e.term.name() == name).unwrap();
            e.term.value(&f.ctx())
        };
        // Base at 0.76 m: above the default h_stage3 (0.65), below 0.8.
        let high = RecoverTermParams {
            h_stage3: 0.8,
            ..Default::default()
        };
        assert_eq!(
            value(&RecoverTermParams::default(), "post_orientation"),
            1.0
        );
        assert_eq!(value(&high, "post_orientation"), 0.0);
        // Base 0.76 vs target 0.70: exp(-20 * 0.06) = exp(-1.2).
        let target = RecoverTermParams {
            base_height_target: 0.70,
            ..Default::default()
        };
        assert!((value(&target, "post_base_height") - (-1.2f64).exp()).abs() < 1e-12);
        // Optional gates switched on with all stage heights at 0.8 (base at 0.76): the gated
        // style terms are off; ungated by default.
        let gated = RecoverTermParams {
            gate_thigh_orientation: true,
            gate_foot_displacement: true,
            h_stage1: 0.8,
            h_stage2: 0.8,
            h_stage3: 0.8,
            ..Default::default()
        };
        assert_eq!(value(&gated, "style_thigh_orientation"), 0.0);
        assert_eq!(value(&gated, "style_foot_displacement"), 0.0);
        assert_eq!(value(&gated, "style_ang_vel_xy"), 0.0);
        assert_eq!(
            value(&RecoverTermParams::default(), "style_thigh_orientation"),
            1.0
        );
    }

    #[test]
    fn standing_fixture_values_are_finite() {
        let f = Fixture::standing();
        for e in terms(&RecoverTermParams::default()) {
            let v = e.term.value(&f.ctx());
            assert!(v.is_finite(), "{}: {v}", e.term.name());
        }
    }
}

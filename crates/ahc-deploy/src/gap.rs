//! The sim-to-sim gap table: one row per task, patch and metric, the two simulators side by
//! side and their difference (second minus training).
//!
//! ```text
//! | task | patch | metric | training sim | sim2sim | gap |
//! | locomotion | Plane | Succ. | 0.992 | 0.950 | -0.042 |
//! | locomotion | Plane | Dist. [m] | 7.951 | 7.600 | -0.351 |
//! | recovery | Plane | Succ. | 1.000 | 0.960 | -0.040 |
//! ```
//!
//! Success is a fraction in [0, 1], distance the mean +x distance [m]; "-" where a run lacks
//! the patch.

use std::fmt::Write as _;

use ahc_eval::report::column_name;
use ahc_eval::{EvalReport, PatchResult};
use ahc_terrain::EVAL_KINDS;

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.3}"))
}

fn gap(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:+.3}", b - a),
        _ => "-".into(),
    }
}

/// Success rate and, for locomotion, mean distance of one patch.
fn metrics(r: Option<&PatchResult>) -> [Option<f64>; 2] {
    [r.map(|r| r.success_rate), r.and_then(|r| r.mean_distance)]
}

/// The Markdown gap table of two evaluations of one policy.
pub fn gap_markdown(training: &EvalReport, sim2sim: &EvalReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Sim-to-sim gap\n");
    let _ = writeln!(out, "- training sim: {}", training.policy);
    let _ = writeln!(out, "- sim2sim: {}\n", sim2sim.policy);
    out.push_str("| task | patch | metric | training sim | sim2sim | gap (sim2sim - training) |\n");
    out.push_str("|---|---|---|---|---|---|\n");
    let tasks = [
        ("locomotion", &training.locomotion, &sim2sim.locomotion),
        ("recovery", &training.recovery, &sim2sim.recovery),
    ];
    for (task, a, b) in tasks {
        for kind in EVAL_KINDS {
            let find = |rs: &[PatchResult]| rs.iter().find(|r| r.terrain == kind).cloned();
            let (ma, mb) = (metrics(find(a).as_ref()), metrics(find(b).as_ref()));
            for (k, metric) in ["Succ.", "Dist. [m]"].iter().enumerate() {
                let (va, vb) = (ma[k], mb[k]);
                if va.is_none() && vb.is_none() {
                    continue;
                }
                let _ = writeln!(
                    out,
                    "| {task} | {} | {metric} | {} | {} | {} |",
                    column_name(kind),
                    cell(va),
                    cell(vb),
                    gap(va, vb)
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ahc_eval::{EvalConfig, Outcome, Trial};
    use ahc_terrain::TerrainKind;

    fn report(name: &str, loco: &[Trial], rec: &[Trial]) -> EvalReport {
        EvalReport {
            policy: name.into(),
            multi_behavior: true,
            config: EvalConfig::default(),
            locomotion: vec![PatchResult::from_trials(TerrainKind::Flat, loco, true)],
            recovery: vec![PatchResult::from_trials(TerrainKind::Slope, rec, false)],
            wall_seconds: 1.0,
        }
    }

    fn t(outcome: Outcome, distance: f64) -> Trial {
        Trial {
            outcome,
            time: 1.0,
            distance,
        }
    }

    #[test]
    fn rows_side_by_side_with_the_difference() {
        let a = report(
            "a",
            &[t(Outcome::Success, 8.0), t(Outcome::Success, 8.0)],
            &[t(Outcome::Success, 0.0)],
        );
        let b = report(
            "b",
            &[t(Outcome::Success, 8.0), t(Outcome::OffPatch, 2.0)],
            &[t(Outcome::NeverStood, 0.0)],
        );
        let md = gap_markdown(&a, &b);
        // Success 1 -> 0.5; distance 8 -> (8 + 2) / 2 = 5; recovery 1 -> 0.
        assert!(
            md.contains("| locomotion | Plane | Succ. | 1.000 | 0.500 | -0.500 |"),
            "{md}"
        );
        assert!(
            md.contains("| locomotion | Plane | Dist. [m] | 8.000 | 5.000 | -3.000 |"),
            "{md}"
        );
        assert!(
            md.contains("| recovery | Slope | Succ. | 1.000 | 0.000 | -1.000 |"),
            "{md}"
        );
        // Patches neither run has are left out; recovery has no distance row.
        assert!(!md.contains("| Hurdle |") && !md.contains("| recovery | Slope | Dist."));
    }
}

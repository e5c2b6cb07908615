//! Results of an evaluation and their tables.
//!
//! Success rates are fractions in [0, 1] as Table 1 prints them (0.992; `success_percent` gives
//! 99.2), distances metres, times seconds. [`EvalReport::to_markdown`] and [`compare_markdown`]
//! print Table 1's layout: one row per policy; columns Locomotion (Succ., Dist. for plane,
//! slope, hurdle, discrete) then Fail Recovery (Succ. for the same four); "-" where a task was
//! not run.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use ahc_terrain::{EVAL_KINDS, TerrainKind};
use serde::{Deserialize, Serialize};

use crate::config::EvalConfig;
use crate::error::EvalError;
use crate::paper::{self, PaperRow};
use crate::rules::Trial;

/// One task on one patch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatchResult {
    pub terrain: TerrainKind,
    /// Trials run (one per env).
    pub trials: usize,
    pub successes: usize,
    /// `successes / trials` in [0, 1].
    pub success_rate: f64,
    /// Locomotion: mean distance over all trials [m]; recovery: `None`.
    pub mean_distance: Option<f64>,
    /// Mean time at which the trials were decided [s].
    pub mean_episode_time: f64,
    /// Trials by outcome name (`rules::Outcome::name`).
    pub outcomes: BTreeMap<String, usize>,
}

impl PatchResult {
    /// Summarizes `trials` on `terrain`; `with_distance` for locomotion.
    pub fn from_trials(terrain: TerrainKind, trials: &[Trial], with_distance: bool) -> Self {
        let n = trials.len();
        let mean = |f: &dyn Fn(&Trial) -> f64| {
            if n == 0 {
                0.0
            } else {
                trials.iter().map(f).sum::<f64>() / n as f64
            }
        };
        let successes = trials.iter().filter(|t| t.outcome.is_success()).count();
        let mut outcomes = BTreeMap::new();
        for t in trials {
            *outcomes.entry(t.outcome.name().to_string()).or_insert(0) += 1;
        }
        Self {
            terrain,
            trials: n,
            successes,
            success_rate: if n == 0 {
                0.0
            } else {
                successes as f64 / n as f64
            },
            mean_distance: with_distance.then(|| mean(&|t| t.distance)),
            mean_episode_time: mean(&|t| t.time),
            outcomes,
        }
    }

    /// The success rate in percent.
    pub fn success_percent(&self) -> f64 {
        100.0 * self.success_rate
    }

    /// The 95 % Wilson score interval `[lo, hi]` of the success rate: what the trials allow the
    /// policy's true rate to be (250 trials at 0.5: about +-0.06; `[0, 1]` with no trials).
    pub fn success_interval(&self) -> [f64; 2] {
        wilson_interval(self.successes, self.trials, 1.96)
    }
}

/// The Wilson score interval of `successes` in `trials` at `z` standard deviations (1.96: 95 %),
/// clamped to [0, 1]; `[0, 1]` for no trials.
pub fn wilson_interval(successes: usize, trials: usize, z: f64) -> [f64; 2] {
    if trials == 0 {
        return [0.0, 1.0];
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// One policy's evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// The policy's name (the table row label).
    pub policy: String,
    /// Whether the policy was evaluated as multi-behavior (falls did not end locomotion trials).
    pub multi_behavior: bool,
    pub config: EvalConfig,
    /// Per patch, in the table's order; empty when locomotion was not run.
    pub locomotion: Vec<PatchResult>,
    /// Per patch, in the table's order; empty when recovery was not run.
    pub recovery: Vec<PatchResult>,
    /// Wall-clock time of the evaluation [s].
    pub wall_seconds: f64,
}

impl EvalReport {
    pub fn to_json(&self) -> Result<String, EvalError> {
        serde_json::to_string_pretty(self).map_err(|e| EvalError::Report(e.to_string()))
    }

    /// Reads a report written by [`Self::to_json`]; `source` is named in errors.
    pub fn from_json(text: &str, source: &str) -> Result<Self, EvalError> {
        serde_json::from_str(text).map_err(|e| EvalError::Parse {
            source_name: source.to_string(),
            message: format!("not an eval report: {e}"),
        })
    }

    /// Table 1's row of this report, then the per-patch details (trials, outcomes, times).
    pub fn to_markdown(&self) -> String {
        let mut out = table(&[self.row()]);
        out.push_str(&self.details_markdown());
        out
    }

    /// The per-patch details under a report's Table 1 row: trials, successes, the success
    /// rate's 95 % interval, distance, mean time and outcomes per task and patch.
    pub fn details_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "\n{} trials per patch and task (seed {}), {}, {:.0} s wall clock.\n",
            self.config.envs_per_patch,
            self.config.seed,
            if self.multi_behavior {
                "multi-behavior: falls do not end locomotion trials"
            } else {
                "single-behavior: a fall ends a locomotion trial"
            },
            self.wall_seconds
        );
        out.push_str("| task | patch | trials | successes | Succ. | 95 % interval | Dist. [m] | mean time [s] | outcomes |\n");
        out.push_str("|---|---|---|---|---|---|---|---|---|\n");
        for (task, results) in [
            ("locomotion", &self.locomotion),
            ("recovery", &self.recovery),
        ] {
            for r in results {
                let outcomes: Vec<String> =
                    r.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect();
                let [lo, hi] = r.success_interval();
                let _ = writeln!(
                    out,
                    "| {task} | {} | {} | {} | {:.3} | {lo:.3}-{hi:.3} | {} | {:.2} | {} |",
                    column_name(r.terrain),
                    r.trials,
                    r.successes,
                    r.success_rate,
                    fmt(r.mean_distance),
                    r.mean_episode_time,
                    outcomes.join(", ")
                );
            }
        }
        out
    }

    fn row(&self) -> Row {
        let find = |rs: &[PatchResult], k: TerrainKind| rs.iter().find(|r| r.terrain == k).cloned();
        Row {
            name: self.policy.clone(),
            locomotion: EVAL_KINDS.map(|k| {
                let r = find(&self.locomotion, k);
                (
                    r.as_ref().map(|r| r.success_rate),
                    r.and_then(|r| r.mean_distance),
                )
            }),
            recovery: EVAL_KINDS.map(|k| find(&self.recovery, k).map(|r| r.success_rate)),
        }
    }
}

/// Several reports side by side in Table 1's layout, with the paper's AHC row last as the
/// reference.
pub fn compare_markdown(reports: &[EvalReport]) -> String {
    let mut rows: Vec<Row> = reports.iter().map(EvalReport::row).collect();
    rows.push(Row::paper(&paper::AHC));
    table(&rows)
}

/// The paper's label of a patch.
pub fn column_name(kind: TerrainKind) -> &'static str {
    match kind {
        TerrainKind::Flat => "Plane",
        TerrainKind::Slope => "Slope",
        TerrainKind::Hurdle => "Hurdle",
        TerrainKind::Discrete => "Discrete",
    }
}

/// One table row: locomotion (success, distance) and recovery success per patch.
struct Row {
    name: String,
    locomotion: [(Option<f64>, Option<f64>); 4],
    recovery: [Option<f64>; 4],
}

impl Row {
    fn paper(p: &PaperRow) -> Self {
        Self {
            name: p.name.to_string(),
            locomotion: std::array::from_fn(|k| match p.locomotion {
                Some(l) => (Some(l[k].0), Some(l[k].1)),
                None => (None, None),
            }),
            recovery: std::array::from_fn(|k| p.recovery.map(|r| r[k])),
        }
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.3}"))
}

/// Table 1's three header rows (task, patch, metric) and the rows.
fn table(rows: &[Row]) -> String {
    let mut out = String::new();
    out.push_str("| Method | Locomotion |  |  |  |  |  |  |  | Fail Recovery |  |  |  |\n");
    out.push_str(&format!("|{}\n", "---|".repeat(13)));
    let names = EVAL_KINDS.map(column_name);
    let _ = writeln!(
        out,
        "|  | {} |  | {} |  | {} |  | {} |  | {} |",
        names[0],
        names[1],
        names[2],
        names[3],
        names.join(" | ")
    );
    let _ = writeln!(
        out,
        "|  |{}{}",
        " Succ. | Dist. |".repeat(4),
        " Succ. |".repeat(4)
    );
    for r in rows {
        let mut cells = vec![r.name.replace('|', "/")];
        for (s, d) in r.locomotion {
            cells.push(fmt(s));
            cells.push(fmt(d));
        }
        cells.extend(r.recovery.iter().map(|s| fmt(*s)));
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::Outcome;

    fn trial(outcome: Outcome, time: f64, distance: f64) -> Trial {
        Trial {
            outcome,
            time,
            distance,
        }
    }

    fn hand_made() -> EvalReport {
        let loco = [
            trial(Outcome::Success, 10.0, 8.0),
            trial(Outcome::Terminated, 2.0, 1.0),
            trial(Outcome::Success, 12.0, 8.0),
            trial(Outcome::OffPatch, 4.0, 3.0),
        ];
        let rec = [
            trial(Outcome::Success, 10.0, 0.0),
            trial(Outcome::NeverStood, 10.0, 0.0),
        ];
        EvalReport {
            policy: "student".into(),
            multi_behavior: true,
            config: EvalConfig {
                envs_per_patch: 4,
                ..EvalConfig::default()
            },
            locomotion: vec![
                PatchResult::from_trials(TerrainKind::Flat, &loco, true),
                PatchResult::from_trials(TerrainKind::Hurdle, &loco[1..], true),
            ],
            recovery: vec![PatchResult::from_trials(TerrainKind::Slope, &rec, false)],
            wall_seconds: 3.0,
        }
    }

    #[test]
    fn patch_results_count_and_average() {
        let r = &hand_made().locomotion[0];
        assert_eq!((r.trials, r.successes), (4, 2));
        assert_eq!(r.success_rate, 0.5);
        assert_eq!(r.success_percent(), 50.0);
        assert_eq!(r.mean_distance, Some(5.0));
        assert_eq!(r.mean_episode_time, 7.0);
        assert_eq!(r.outcomes["success"], 2);
        assert_eq!(r.outcomes["off_patch"], 1);
        assert_eq!(hand_made().recovery[0].mean_distance, None);
    }

    #[test]
    fn markdown_has_table_1_layout() {
        let md = hand_made().to_markdown();
        let lines: Vec<&str> = md.lines().collect();
        assert!(
            lines[0].starts_with("| Method | Locomotion |") && lines[0].contains("Fail Recovery")
        );
        let cols = |l: &str| l.trim().trim_matches('|').split('|').count();
        for l in &lines[..5] {
            assert_eq!(cols(l), 13, "{l}");
        }
        assert_eq!(
            lines[2],
            "|  | Plane |  | Slope |  | Hurdle |  | Discrete |  | Plane | Slope | Hurdle | Discrete |"
        );
        assert!(lines[3].starts_with("|  | Succ. | Dist. | Succ. | Dist."));
        // Plane 0.5 / 5 m, slope not run, hurdle 1 of 3 over 4 m mean; recovery on the slope 0.5.
        assert_eq!(
            lines[4],
            "| student | 0.500 | 5.000 | - | - | 0.333 | 4.000 | - | - | - | 0.500 | - | - |"
        );
        assert!(md.contains(
            "| recovery | Slope | 2 | 1 | 0.500 | 0.095-0.905 | - | 10.00 | never_stood 1, success 1 |"
        ));
    }

    #[test]
    fn wilson_interval_matches_hand_computed_values() {
        // 1 of 2: centre 0.5, half-width 1.96 sqrt(0.125 + 0.4802) / 2.9208 = 0.5221.
        let [lo, hi] = wilson_interval(1, 2, 1.96);
        assert!(
            (lo - 0.0945).abs() < 1e-3 && (hi - 0.9055).abs() < 1e-3,
            "{lo} {hi}"
        );
        // No success in 10 trials still allows up to 0.278; all 10 down to 0.722.
        let [lo, hi] = wilson_interval(0, 10, 1.96);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-3, "{lo} {hi}");
        let [lo, hi] = wilson_interval(10, 10, 1.96);
        assert!((lo - 0.7225).abs() < 1e-3 && hi == 1.0, "{lo} {hi}");
        // 125 of 250: about +-0.06; the interval narrows with more trials.
        let [lo, hi] = wilson_interval(125, 250, 1.96);
        assert!((hi - lo - 0.123).abs() < 2e-3, "{lo} {hi}");
        let [lo4, hi4] = wilson_interval(500, 1000, 1.96);
        assert!(hi4 - lo4 < 0.5 * (hi - lo) + 1e-3);
        assert_eq!(wilson_interval(0, 0, 1.96), [0.0, 1.0]);
    }

    #[test]
    fn comparison_ends_with_the_papers_ahc_row() {
        let a = hand_made();
        let mut b = hand_made();
        b.policy = "teacher".into();
        let md = compare_markdown(&[a, b]);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4 + 3);
        assert!(lines[4].starts_with("| student |") && lines[5].starts_with("| teacher |"));
        assert_eq!(
            lines[6],
            "| AHC (paper, Table 1) | 0.992 | 7.951 | 0.975 | 7.987 | 0.922 | 7.866 | 0.969 | 7.951 | 1.000 | 1.000 | 0.985 | 0.969 |"
        );
    }

    #[test]
    fn json_round_trips_and_names_bad_input() {
        let r = hand_made();
        let json = r.to_json().unwrap();
        assert!(json.contains("\"success_rate\": 0.5") && json.contains("\"terrain\": \"hurdle\""));
        assert_eq!(EvalReport::from_json(&json, "r.json").unwrap(), r);
        let e = EvalReport::from_json("{}", "r.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.json"), "{e}");
    }
}

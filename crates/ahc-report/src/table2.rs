//! The paper's Table 2 from fine-tuning logs: the mean cosine similarity between the walk and
//! recovery actor gradients over a run (`pcgrad/cos_before`, the gradients as the tasks give
//! them; `pcgrad/cos_after`, after surgery), per ablation, with the paper's values beside.
//!
//! The method of a run comes from its `config.toml` (`critics` = `shared` | `behavior`,
//! `surgery` = `off` | `one_random` | `symmetric`).

use std::fmt::Write as _;

use crate::MetricsLog;

/// The paper's Table 2: method and mean gradient cosine similarity.
pub const PAPER: [(&str, f64); 4] = [
    ("AHC-SC-w/o-PC", 0.247),
    ("AHC-SC-PC", 0.519),
    ("AHC-BC-w/o-PC", 0.334),
    ("AHC (ours)", 0.535),
];

/// The Table 2 method name of a fine-tuning config; `Ok(None)` when the config is not a
/// fine-tuning one (no `critics` key). A config that does not parse, or a fine-tuning config
/// whose `critics` or `surgery` is missing or unknown, is an error `(line, message)` (line
/// 1-based, 0 when the problem has no place), so a report never leaves Table 2 out in silence.
pub fn method_of(config_toml: &str) -> Result<Option<&'static str>, (usize, String)> {
    let v: toml::Table = config_toml.parse().map_err(|e: toml::de::Error| {
        let line = e
            .span()
            .map_or(0, |s| config_toml[..s.start].lines().count().max(1));
        (line, e.message().to_string())
    })?;
    let Some(critics) = v.get("critics") else {
        return Ok(None);
    };
    let text = |key: &str, value: Option<&toml::Value>| {
        value
            .and_then(|x| x.as_str())
            .map(str::to_string)
            .ok_or_else(|| {
                (
                    0,
                    format!("a fine-tuning config needs `{key}` as a string (found {value:?})"),
                )
            })
    };
    let critics = text("critics", Some(critics))?;
    let surgery = text("surgery", v.get("surgery"))?;
    let pc = surgery != "off";
    Ok(Some(match (critics.as_str(), pc) {
        ("shared", false) => PAPER[0].0,
        ("shared", true) => PAPER[1].0,
        ("behavior", false) => PAPER[2].0,
        ("behavior", true) => PAPER[3].0,
        _ => {
            return Err((
                0,
                format!("critics = {critics:?}: expected \"shared\" or \"behavior\""),
            ));
        }
    }))
}

/// One measured row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub run: String,
    pub method: String,
    pub iterations: usize,
    /// Means over all logged iterations.
    pub cos_before: f64,
    pub cos_after: f64,
    pub projected_share: f64,
}

fn mean(log: &MetricsLog, column: &str) -> f64 {
    log.window_mean(column, usize::MAX, false)
        .unwrap_or(f64::NAN)
}

/// The row of one run's log; None when it logged no gradient cosine (not a fine-tuning run).
pub fn row(run: &str, method: &str, log: &MetricsLog) -> Option<Row> {
    log.series("pcgrad/cos_before")?;
    Some(Row {
        run: run.into(),
        method: method.into(),
        iterations: log.len(),
        cos_before: mean(log, "pcgrad/cos_before"),
        cos_after: mean(log, "pcgrad/cos_after"),
        projected_share: mean(log, "pcgrad/projected_share"),
    })
}

/// Measured rows, then the paper's values, as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut md = String::from(
        "| method | run | iterations | cos before surgery | cos after surgery | share of updates projected | paper |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let paper = PAPER
            .iter()
            .find(|(m, _)| *m == r.method)
            .map_or("".into(), |(_, v)| format!("{v:.3}"));
        let _ = writeln!(
            md,
            "| {} | `{}` | {} | {:+.3} | {:+.3} | {:.2} | {paper} |",
            r.method, r.run, r.iterations, r.cos_before, r.cos_after, r.projected_share
        );
    }
    md.push_str(
        "\nThe paper reports one mean cosine per method (higher = less conflict); it does not say whether before or after surgery, so both are given.\n",
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_from_configs() {
        let cfg = |c: &str, s: &str| format!("seed = 0\ncritics = \"{c}\"\nsurgery = \"{s}\"\n");
        assert_eq!(method_of(&cfg("shared", "off")), Ok(Some("AHC-SC-w/o-PC")));
        assert_eq!(
            method_of(&cfg("shared", "one_random")),
            Ok(Some("AHC-SC-PC"))
        );
        assert_eq!(
            method_of(&cfg("behavior", "off")),
            Ok(Some("AHC-BC-w/o-PC"))
        );
        assert_eq!(
            method_of(&cfg("behavior", "symmetric")),
            Ok(Some("AHC (ours)"))
        );
        assert_eq!(method_of("seed = 0\n"), Ok(None));
        // Broken configs are errors that say where, not a silent "no Table 2".
        let (line, msg) = method_of("seed = 0\ncritics = \n").unwrap_err();
        assert_eq!(line, 2, "{msg}");
        let (_, msg) = method_of(&cfg("both", "off")).unwrap_err();
        assert!(msg.contains("both"), "{msg}");
        let (_, msg) = method_of("critics = \"shared\"\n").unwrap_err();
        assert!(msg.contains("surgery"), "{msg}");
    }

    #[test]
    fn row_means_over_the_run() {
        let text = "iteration,pcgrad/cos_before,pcgrad/cos_after,pcgrad/projected_share\n0,-0.2,0.0,1\n1,0.4,0.4,0\n";
        let log = MetricsLog::parse(text, std::path::Path::new("m.csv")).unwrap();
        let r = row("r", "AHC (ours)", &log).unwrap();
        assert!((r.cos_before - 0.1).abs() < 1e-12);
        assert!((r.cos_after - 0.2).abs() < 1e-12);
        assert!((r.projected_share - 0.5).abs() < 1e-12);
        let md = markdown(&[r]);
        assert!(
            md.contains("| AHC (ours) | `r` | 2 | +0.100 | +0.200 | 0.50 | 0.535 |"),
            "{md}"
        );
        let teacher = MetricsLog::parse(
            "iteration,reward/task\n0,1\n",
            std::path::Path::new("m.csv"),
        )
        .unwrap();
        assert!(row("t", "x", &teacher).is_none());
    }
}

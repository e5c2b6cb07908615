//! Scalar metrics per iteration: a CSV (`metrics.csv`, one row per iteration, columns fixed by
//! the first row, appended line by line and flushed) and TensorBoard events beside it.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::RunError;
use crate::tensorboard::EventWriter;

/// Writes one row of named scalars per iteration.
pub struct Metrics {
    csv: File,
    csv_path: PathBuf,
    columns: Option<Vec<String>>,
    events: EventWriter,
    abort_after: Option<u64>,
}

/// Test hook for deterministic kill tests: with `AHC_ABORT_AFTER_ROW=N` set, the process aborts
/// (`std::process::abort`: no unwinding, no clean-up, as under SIGKILL) right after the row of
/// iteration N is written, before that iteration's checkpoint.
pub const ABORT_AFTER_ROW_VAR: &str = "AHC_ABORT_AFTER_ROW";

impl Metrics {
    /// Opens `dir/metrics.csv` for a run whose next iteration is `start` (0: a new run), and a
    /// new event file in `dir/tb`. On resume, rows of iteration `start` and later (logged
    /// after the newest checkpoint, before a kill) and a half-written last line are dropped
    /// first, and so are the events of those iterations in the earlier event files
    /// ([`crate::tensorboard::rewind`]), so every iteration appears once in each.
    pub fn open(dir: &Path, start: u64) -> Result<Self, RunError> {
        let csv_path = dir.join("metrics.csv");
        let columns = match std::fs::read_to_string(&csv_path) {
            Ok(text) => {
                let kept = rows_before(&text, start);
                if kept.len() != text.len() {
                    ahc_atomic::replace(&csv_path, kept.as_bytes())?;
                }
                kept.lines()
                    .next()
                    .map(|h| h.split(',').map(str::to_string).collect())
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(RunError::io(&csv_path, e)),
        };
        let csv = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&csv_path)
            .map_err(|e| RunError::io(&csv_path, e))?;
        crate::tensorboard::rewind(&dir.join("tb"), start)?;
        Ok(Self {
            csv,
            csv_path,
            columns,
            events: EventWriter::create(&dir.join("tb"))?,
            abort_after: std::env::var(ABORT_AFTER_ROW_VAR)
                .ok()
                .and_then(|v| v.parse().ok()),
        })
    }

    /// Appends `values` (column name -> value) for `iteration`; the first call fixes the columns,
    /// later missing values are written empty. A name the CSV has no column for (a resumed run
    /// of an older version) adds a column at the end: the file is rewritten once (atomically)
    /// with that column empty in the earlier rows.
    pub fn log(&mut self, iteration: u64, values: &BTreeMap<String, f64>) -> Result<(), RunError> {
        if let Some(cols) = &self.columns {
            let new: Vec<&String> = values.keys().filter(|k| !cols.contains(k)).collect();
            if !new.is_empty() {
                let mut cols = cols.clone();
                cols.extend(new.iter().map(|k| k.to_string()));
                self.widen(cols)?;
            }
        }
        let mut line = String::new();
        if self.columns.is_none() {
            let mut cols = vec!["iteration".to_string()];
            cols.extend(values.keys().cloned());
            line.push_str(&cols.join(","));
            line.push('\n');
            self.columns = Some(cols);
        }
        let cols = self.columns.as_ref().expect("set above");
        let row: Vec<String> = cols
            .iter()
            .map(|c| {
                if c == "iteration" {
                    iteration.to_string()
                } else {
                    values.get(c).map_or(String::new(), |v| format!("{v}"))
                }
            })
            .collect();
        line.push_str(&row.join(","));
        line.push('\n');
        self.csv
            .write_all(line.as_bytes())
            .map_err(|e| RunError::io(&self.csv_path, e))?;
        self.csv
            .flush()
            .map_err(|e| RunError::io(&self.csv_path, e))?;
        let scalars: Vec<(String, f64)> = values.iter().map(|(k, v)| (k.clone(), *v)).collect();
        self.events.scalars(iteration as i64, &scalars)?;
        if self.abort_after == Some(iteration) {
            eprintln!("{ABORT_AFTER_ROW_VAR}={iteration}: aborting after this row");
            std::process::abort();
        }
        Ok(())
    }
}

impl Metrics {
    /// Rewrites the CSV with the header `cols` (the old columns first, in order), padding the
    /// earlier rows with empty cells, and reopens it for appending.
    fn widen(&mut self, cols: Vec<String>) -> Result<(), RunError> {
        let old = self.columns.as_ref().map_or(0, Vec::len);
        let pad = ",".repeat(cols.len() - old);
        let text =
            std::fs::read_to_string(&self.csv_path).map_err(|e| RunError::io(&self.csv_path, e))?;
        let mut out = cols.join(",");
        out.push('\n');
        for line in text.lines().skip(1) {
            out.push_str(line);
            out.push_str(&pad);
            out.push('\n');
        }
        ahc_atomic::replace(&self.csv_path, out.as_bytes())?;
        self.csv = std::fs::OpenOptions::new()
            .append(true)
            .open(&self.csv_path)
            .map_err(|e| RunError::io(&self.csv_path, e))?;
        self.columns = Some(cols);
        Ok(())
    }
}

/// The header and the complete rows of iterations before `start` of a metrics CSV's text.
fn rows_before(text: &str, start: u64) -> String {
    let mut out = String::new();
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if !line.ends_with('\n') {
            break; // half-written by a killed process
        }
        let keep = i == 0
            || line
                .split(',')
                .next()
                .and_then(|s| s.parse::<u64>().ok())
                .is_some_and(|it| it < start);
        if keep {
            out.push_str(line);
        }
    }
    out
}

/// Reads `metrics.csv` into columns (name -> values), for reports and tests.
pub fn read_csv(path: &Path) -> Result<BTreeMap<String, Vec<f64>>, RunError> {
    let text = std::fs::read_to_string(path).map_err(|e| RunError::io(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut out: BTreeMap<String, Vec<f64>> =
        header.iter().map(|h| (h.to_string(), Vec::new())).collect();
    for (row, line) in lines.enumerate() {
        for (col, cell) in line.split(',').enumerate() {
            let Some(name) = header.get(col) else {
                return Err(RunError::Invalid {
                    path: path.into(),
                    reason: format!("row {} has more cells than the header", row + 2),
                });
            };
            out.get_mut(*name)
                .expect("header name")
                .push(cell.parse().unwrap_or(f64::NAN));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_and_resume_keep_the_columns() {
        let dir = std::env::temp_dir().join(format!("ahc-metrics-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = |a: f64, b: f64| BTreeMap::from([("a".to_string(), a), ("b".to_string(), b)]);
        let mut m = Metrics::open(&dir, 0).unwrap();
        m.log(0, &row(1.0, 2.0)).unwrap();
        drop(m);
        let mut m = Metrics::open(&dir, 1).unwrap();
        m.log(1, &row(3.0, 4.0)).unwrap();
        let cols = read_csv(&dir.join("metrics.csv")).unwrap();
        assert_eq!(cols["iteration"], vec![0.0, 1.0]);
        assert_eq!(cols["b"], vec![2.0, 4.0]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn resume_rewinds_the_tensorboard_events_as_the_csv() {
        let dir = std::env::temp_dir().join(format!("ahc-metrics-tb-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let row = |a: f64| BTreeMap::from([("a".to_string(), a)]);
        let mut m = Metrics::open(&dir, 0).unwrap();
        for it in 0..4 {
            m.log(it, &row(it as f64)).unwrap();
        }
        drop(m);
        // The newest checkpoint was after iteration 1: iterations 2 and 3 are logged again.
        let mut m = Metrics::open(&dir, 2).unwrap();
        for it in 2..4 {
            m.log(it, &row(10.0 + it as f64)).unwrap();
        }
        let mut steps = Vec::new();
        for f in std::fs::read_dir(dir.join("tb")).unwrap() {
            for r in crate::tensorboard::read_records(&f.unwrap().path()).unwrap() {
                if let Some((step, true)) = crate::tensorboard::event_step(&r) {
                    steps.push(step);
                }
            }
        }
        steps.sort_unstable();
        assert_eq!(
            steps,
            vec![0, 1, 2, 3],
            "each iteration once over the event files"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn resume_drops_rows_past_the_checkpoint_and_a_torn_line() {
        let dir = std::env::temp_dir().join(format!("ahc-metrics-torn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("metrics.csv");
        // Killed while writing iteration 3; the newest checkpoint is after iteration 1.
        std::fs::write(&p, "iteration,a\n0,1\n1,2\n2,3\n3,4").unwrap();
        let mut m = Metrics::open(&dir, 2).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "iteration,a\n0,1\n1,2\n"
        );
        m.log(2, &BTreeMap::from([("a".to_string(), 9.0)])).unwrap();
        let cols = read_csv(&p).unwrap();
        assert_eq!(cols["iteration"], vec![0.0, 1.0, 2.0]);
        assert_eq!(cols["a"], vec![1.0, 2.0, 9.0]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_new_column_on_resume_widens_the_csv() {
        let dir = std::env::temp_dir().join(format!("ahc-metrics-wide-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("metrics.csv");
        std::fs::write(&p, "iteration,a\n0,1\n1,2\n").unwrap();
        let mut m = Metrics::open(&dir, 2).unwrap();
        let row = BTreeMap::from([("a".to_string(), 3.0), ("b".to_string(), 7.0)]);
        m.log(2, &row).unwrap();
        m.log(3, &row).unwrap();
        let cols = read_csv(&p).unwrap();
        assert_eq!(cols["iteration"], vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(cols["a"], vec![1.0, 2.0, 3.0, 3.0]);
        assert!(cols["b"][0].is_nan() && cols["b"][1].is_nan());
        assert_eq!(cols["b"][2..], [7.0, 7.0]);
        std::fs::remove_dir_all(&dir).ok();
    }
}

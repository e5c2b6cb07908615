//! A run's `metrics.csv` read back: one column per metric, `iteration` first, empty cells for
//! values not logged that iteration. A resumed run appends rows again for iterations after its
//! last checkpoint; the last row of an iteration wins, so every series is a function of the
//! iteration.

use std::collections::BTreeMap;
use std::path::Path;

use crate::ReportError;

/// Named series over iterations.
#[derive(Clone, Debug, Default)]
pub struct MetricsLog {
    /// Column names in file order (without `iteration`).
    pub columns: Vec<String>,
    /// `iteration -> values` in column order (NaN where empty).
    rows: BTreeMap<u64, Vec<f64>>,
}

impl MetricsLog {
    /// Reads `path` (a `metrics.csv`); errors name the file and line.
    pub fn read(path: &Path) -> Result<Self, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|e| ReportError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses CSV text (`path` only names errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, ReportError> {
        let err = |line: usize, message: String| ReportError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines().enumerate();
        let (_, header) = lines
            .next()
            .ok_or_else(|| err(1, "empty file: no header".into()))?;
        let cols: Vec<&str> = header.split(',').collect();
        if cols.first() != Some(&"iteration") {
            return Err(err(1, "the first column must be 'iteration'".into()));
        }
        let mut rows = BTreeMap::new();
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != cols.len() {
                // A row cut by a kill mid-write is only possible as the last line.
                if i + 1 == text.lines().count() {
                    break;
                }
                return Err(err(
                    i + 1,
                    format!("{} cells, the header has {}", cells.len(), cols.len()),
                ));
            }
            let it: u64 = cells[0]
                .parse()
                .map_err(|_| err(i + 1, format!("iteration '{}' is not an integer", cells[0])))?;
            let values = cells[1..]
                .iter()
                .zip(&cols[1..])
                .map(|(c, name)| {
                    if c.is_empty() {
                        Ok(f64::NAN)
                    } else {
                        c.parse::<f64>()
                            .map_err(|_| err(i + 1, format!("{name} = '{c}' is not a number")))
                    }
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.insert(it, values);
        }
        Ok(Self {
            columns: cols[1..].iter().map(|s| s.to_string()).collect(),
            rows,
        })
    }

    /// Number of distinct iterations.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// `(iteration, value)` of a column, finite values only; None for an unknown column.
    pub fn series(&self, column: &str) -> Option<Vec<(f64, f64)>> {
        let c = self.columns.iter().position(|n| n == column)?;
        Some(
            self.rows
                .iter()
                .filter(|(_, v)| v[c].is_finite())
                .map(|(&it, v)| (it as f64, v[c]))
                .collect(),
        )
    }

    /// Columns starting with `prefix`, in file order.
    pub fn columns_with_prefix(&self, prefix: &str) -> Vec<&str> {
        self.columns
            .iter()
            .filter(|c| c.starts_with(prefix))
            .map(String::as_str)
            .collect()
    }

    /// Mean of a column's finite values over the first (`from_end = false`) or last `n` rows that
    /// have one; None when the column is unknown or has no finite value.
    pub fn window_mean(&self, column: &str, n: usize, from_end: bool) -> Option<f64> {
        let s = self.series(column)?;
        let take: Vec<f64> = if from_end {
            s.iter().rev().take(n).map(|p| p.1).collect()
        } else {
            s.iter().take(n).map(|p| p.1).collect()
        };
        (!take.is_empty()).then(|| take.iter().sum::<f64>() / take.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("m.csv")
    }

    #[test]
    fn last_row_of_an_iteration_wins_and_empty_cells_are_skipped() {
        let text = "iteration,a,b\n0,1.0,\n1,2.0,5\n2,3.0,6\n1,20.0,50\n2,30.0,\n";
        let log = MetricsLog::parse(text, p()).unwrap();
        assert_eq!(log.len(), 3);
        assert_eq!(
            log.series("a").unwrap(),
            vec![(0.0, 1.0), (1.0, 20.0), (2.0, 30.0)]
        );
        assert_eq!(log.series("b").unwrap(), vec![(1.0, 50.0)]);
        assert!(log.series("c").is_none());
        assert_eq!(log.window_mean("a", 2, true), Some(25.0));
        assert_eq!(log.window_mean("a", 2, false), Some(10.5));
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = MetricsLog::parse("iteration,a\n0,1\n1,x\n2,3\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.csv:3") && e.contains("a = 'x'"), "{e}");
        let e = MetricsLog::parse("step,a\n", p()).unwrap_err().to_string();
        assert!(e.contains("m.csv:1") && e.contains("iteration"), "{e}");
        let e = MetricsLog::parse("iteration,a\n0,1,2\n1,2\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.csv:2") && e.contains("3 cells"), "{e}");
    }

    #[test]
    fn a_cut_last_line_is_dropped() {
        let log = MetricsLog::parse("iteration,a,b\n0,1,2\n1,2", p()).unwrap();
        assert_eq!(log.len(), 1);
    }
}

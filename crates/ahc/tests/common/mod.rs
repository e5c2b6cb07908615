//! Helpers shared by the `ahc` end-to-end tests.

/// The values of `metrics.csv`'s column `name` (text `csv`), one per row; a cell that is not a
/// number reads NaN. Panics naming the column when it is absent.
pub fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("{name}"));
    lines
        .map(|l| {
            l.split(',')
                .nth(c)
                .unwrap()
                .parse::<f64>()
                .unwrap_or(f64::NAN)
        })
        .collect()
}

//! Monotone cubic interpolation through keyframes (Fritsch-Carlson slopes with Butland's
//! harmonic mean): C1, passes through every key, never overshoots the values of the two keys
//! around it (so keyframes inside joint limits give a curve inside them), and has zero slope
//! at the first and last key and at every local extremum of the keys (a motion starts and ends
//! at rest). Units are whatever the keys carry (s on the time axis here).

/// A monotone cubic through `(t[k], y[k])`, `t` strictly increasing.
#[derive(Clone, Debug)]
pub struct MonotoneCubic {
    t: Vec<f64>,
    y: Vec<f64>,
    slope: Vec<f64>,
}

impl MonotoneCubic {
    /// # Panics
    /// When `t` and `y` differ in length, are empty, or `t` is not strictly increasing.
    pub fn new(t: Vec<f64>, y: Vec<f64>) -> Self {
        assert_eq!(t.len(), y.len(), "one value per key time");
        assert!(!t.is_empty(), "at least one key");
        assert!(
            t.windows(2).all(|w| w[1] > w[0]),
            "key times must increase strictly: {t:?}"
        );
        let n = t.len();
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n.saturating_sub(1))
            .map(|k| (y[k + 1] - y[k]) / h[k])
            .collect();
        let mut slope = vec![0.0; n];
        for k in 1..n.saturating_sub(1) {
            let (d0, d1) = (delta[k - 1], delta[k]);
            if d0 * d1 > 0.0 {
                let w0 = 2.0 * h[k] + h[k - 1];
                let w1 = h[k] + 2.0 * h[k - 1];
                slope[k] = (w0 + w1) / (w0 / d0 + w1 / d1);
            }
        }
        Self { t, y, slope }
    }

    /// The curve at `t`, held constant outside the keys.
    pub fn eval(&self, t: f64) -> f64 {
        let n = self.t.len();
        if n == 1 || t <= self.t[0] {
            return self.y[0];
        }
        if t >= self.t[n - 1] {
            return self.y[n - 1];
        }
        let k = self.t.partition_point(|&tk| tk <= t) - 1;
        let h = self.t[k + 1] - self.t[k];
        let u = (t - self.t[k]) / h;
        let (u2, u3) = (u * u, u * u * u);
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = -2.0 * u3 + 3.0 * u2;
        let h11 = u3 - u2;
        h00 * self.y[k]
            + h10 * h * self.slope[k]
            + h01 * self.y[k + 1]
            + h11 * h * self.slope[k + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_keys_and_stays_between_them() {
        let t = vec![0.0, 0.5, 1.0, 2.0, 2.5];
        let y = vec![0.0, 1.0, 1.2, -0.5, -0.5];
        let c = MonotoneCubic::new(t.clone(), y.clone());
        for (tk, yk) in t.iter().zip(&y) {
            assert!((c.eval(*tk) - yk).abs() < 1e-12);
        }
        for k in 0..t.len() - 1 {
            let (lo, hi) = (y[k].min(y[k + 1]), y[k].max(y[k + 1]));
            for i in 0..=100 {
                let s = t[k] + (t[k + 1] - t[k]) * i as f64 / 100.0;
                let v = c.eval(s);
                assert!(
                    v >= lo - 1e-12 && v <= hi + 1e-12,
                    "t {s}: {v} not in [{lo}, {hi}]"
                );
            }
        }
        assert_eq!(c.eval(-1.0), 0.0);
        assert_eq!(c.eval(9.0), -0.5);
    }

    #[test]
    fn starts_and_ends_at_rest_and_is_smooth_through_a_key() {
        let c = MonotoneCubic::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 3.0]);
        let e = 1e-6;
        assert!(
            ((c.eval(e) - c.eval(0.0)) / e).abs() < 1e-4,
            "rest at start"
        );
        assert!(
            ((c.eval(2.0) - c.eval(2.0 - e)) / e).abs() < 1e-4,
            "rest at end"
        );
        let left = (c.eval(1.0) - c.eval(1.0 - e)) / e;
        let right = (c.eval(1.0 + e) - c.eval(1.0)) / e;
        assert!(
            left > 0.5 && (left - right).abs() < 1e-3,
            "{left} vs {right}"
        );
    }
}

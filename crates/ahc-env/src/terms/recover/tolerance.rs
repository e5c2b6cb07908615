//! `f_tol`, the paper's "Gaussian-style" tolerance (the paper's reference `standup2`, HoST, which uses
//! dm_control's `rewards.tolerance` with `sigmoid = "gaussian"`).
//!
//! `f_tol(x, [lo, hi], margin, v)` is 1 for `lo <= x <= hi`; outside, with `d` the distance to
//! the nearer bound in units of `margin`, it is the Gaussian `exp(-0.5 (d s)^2)` whose scale
//! `s = sqrt(-2 ln v)` makes it equal `v` at `d = 1`, i.e. `v^(d^2)`. With `margin = 0` it is
//! the indicator of the bounds.

/// Gaussian tolerance: 1 inside `bounds` (inclusive, either end may be infinite), outside
/// `value_at_margin^((dist / margin)^2)` with `dist` the distance to the nearer bound, so it
/// falls to `value_at_margin` at `dist = margin`; `margin = 0` gives the indicator of `bounds`.
///
/// `value_at_margin` is meant to lie in (0, 1) as in dm_control; 0 gives the indicator, 1 gives
/// 1 everywhere. Requires `bounds[0] <= bounds[1]` and `margin >= 0` (checked in debug builds).
pub fn f_tol(x: f64, bounds: [f64; 2], margin: f64, value_at_margin: f64) -> f64 {
    let [lo, hi] = bounds;
    debug_assert!(lo <= hi, "f_tol: lower bound {lo} above upper bound {hi}");
    debug_assert!(margin >= 0.0, "f_tol: negative margin {margin}");
    if (lo..=hi).contains(&x) {
        return 1.0;
    }
    if margin == 0.0 {
        return 0.0;
    }
    let dist = if x < lo { lo - x } else { x - hi };
    let d = dist / margin;
    // v^(d^2) = exp(d^2 ln v) = exp(-0.5 (d sqrt(-2 ln v))^2); ln 0 = -inf gives 0 for d > 0.
    (d * d * value_at_margin.ln()).exp()
}

#[cfg(test)]
mod tests {
    use super::f_tol;

    const EPS: f64 = 1e-12;

    #[test]
    fn one_inside_bounds_including_the_ends() {
        for x in [0.3, 0.35, 0.4] {
            assert_eq!(f_tol(x, [0.3, 0.4], 0.1, 0.05), 1.0, "x = {x}");
        }
        // Infinite upper bound: anything above the lower one is inside.
        assert_eq!(f_tol(1e9, [0.99, f64::INFINITY], 1.0, 0.05), 1.0);
        assert_eq!(f_tol(-1e9, [f64::NEG_INFINITY, 0.0], 1.0, 0.05), 1.0);
    }

    #[test]
    fn equals_value_at_margin_one_margin_out() {
        // Below: 0.99 - 1 = -0.01.
        assert!((f_tol(-0.01, [0.99, f64::INFINITY], 1.0, 0.05) - 0.05).abs() < EPS);
        // Above: 0.4 + 0.1.
        assert!((f_tol(0.5, [0.3, 0.4], 0.1, 0.05) - 0.05).abs() < EPS);
        assert!((f_tol(0.2, [0.3, 0.4], 0.1, 0.1) - 0.1).abs() < EPS);
    }

    #[test]
    fn gaussian_shape_by_hand() {
        // Half a margin out: v^(0.5^2) = 0.1^0.25 = 0.562341325...
        let v = f_tol(0.5, [1.0, f64::INFINITY], 1.0, 0.1);
        assert!((v - 0.562_341_325_190_349).abs() < 1e-12, "{v}");
        // Two margins out: 0.1^4 = 1e-4.
        let v = f_tol(-1.0, [1.0, f64::INFINITY], 1.0, 0.1);
        assert!((v - 1e-4).abs() < 1e-15, "{v}");
        // Same as dm_control's form exp(-0.5 (d s)^2), s = sqrt(-2 ln v), at d = 0.7.
        let s = (-2.0 * 0.05f64.ln()).sqrt();
        let dm = (-0.5 * (0.7 * s).powi(2)).exp();
        assert!((f_tol(0.57, [0.4, 0.5], 0.1, 0.05) - dm).abs() < EPS);
    }

    #[test]
    fn symmetric_about_the_band() {
        for d in [0.01, 0.05, 0.1, 0.3] {
            let below = f_tol(0.3 - d, [0.3, 0.4], 0.1, 0.05);
            let above = f_tol(0.4 + d, [0.3, 0.4], 0.1, 0.05);
            assert!((below - above).abs() < EPS, "d = {d}: {below} vs {above}");
            assert!(below < 1.0);
        }
    }

    #[test]
    fn monotone_away_from_the_band() {
        let mut last = 1.0;
        for k in 1..200 {
            let x = 0.4 + 0.005 * k as f64;
            let v = f_tol(x, [0.3, 0.4], 0.1, 0.05);
            // Strictly decreasing until it underflows to 0.
            assert!(v < last || v == 0.0, "x = {x}: {v} after {last}");
            last = v;
        }
        assert!(last < 1e-10);
    }

    #[test]
    fn zero_margin_is_an_indicator() {
        assert_eq!(f_tol(0.35, [0.3, 0.4], 0.0, 0.05), 1.0);
        assert_eq!(f_tol(0.41, [0.3, 0.4], 0.0, 0.05), 0.0);
        assert_eq!(f_tol(0.29, [0.3, 0.4], 0.0, 0.05), 0.0);
    }

    #[test]
    fn degenerate_values_at_margin() {
        assert_eq!(f_tol(0.5, [0.3, 0.4], 0.1, 0.0), 0.0);
        assert_eq!(f_tol(0.5, [0.3, 0.4], 0.1, 1.0), 1.0);
    }
}

//! Hurdle bars: heights, orientation, spacing, clear platform, clear edges.

use ahc_terrain::HurdleParams;
use ahc_terrain::generators::hurdle::{self, BarAxis};

use crate::common::{DIFFS, EPS, PATCH, central, max_abs_on_boundary, patch_field, spread_in};

#[test]
fn bar_heights_follow_the_formula_and_stay_under_10cm() {
    let p = HurdleParams::default();
    let mut field = patch_field();
    for &d in &DIFFS {
        let want = 0.02 + d * (0.10 - 0.02);
        for variant in 0..3 {
            let info = hurdle::fill(&mut field, d, variant, &p);
            assert!(!info.obstacles.is_empty());
            for bar in &info.obstacles {
                assert!((bar.height - want).abs() < 1e-6, "{} vs {want}", bar.height);
                assert!(bar.height <= 0.10 + 1e-6);
            }
            let (lo, hi) = field.min_max();
            assert_eq!(lo, 0.0);
            assert!((hi - want).abs() < 1e-6);
            // Every vertex is ground or bar top.
            assert!(
                field
                    .heights
                    .iter()
                    .all(|&h| h == 0.0 || (h - want).abs() < 1e-6)
            );
        }
    }
}

#[test]
fn orientation_and_spacing_per_variant() {
    let p = HurdleParams::default();
    let mut field = patch_field();
    for variant in 0..3 {
        let info = hurdle::fill(&mut field, 1.0, variant, &p);
        let axis = BarAxis::of_variant(variant);
        assert_eq!(axis == BarAxis::ConstY, variant == 2);
        let mut centres = Vec::new();
        for bar in &info.obstacles {
            let [w, l] = bar.size();
            let (across, along) = if axis == BarAxis::ConstX {
                (w, l)
            } else {
                (l, w)
            };
            assert!((across - p.thickness).abs() < 1e-5);
            assert!(along > 0.8 * PATCH, "bar spans the patch");
            let r = bar.rect;
            centres.push(if axis == BarAxis::ConstX {
                0.5 * (r[0] + r[2])
            } else {
                0.5 * (r[1] + r[3])
            });
        }
        // Bars come in mirror pairs around the centre, a whole number of spacings apart.
        let sp = p.spacing[variant];
        let n = centres.len();
        assert!(n >= 4 && n % 2 == 0, "variant {variant}: {n} bars");
        for w in centres.windows(2) {
            let k = (w[1] - w[0]) / sp;
            assert!(
                (k - k.round()).abs() < 1e-4 && k.round() >= 1.0,
                "gap {} / {sp}",
                w[1] - w[0]
            );
        }
        for (a, b) in centres.iter().zip(centres.iter().rev()) {
            assert!((a + b - PATCH).abs() < 1e-4);
        }
    }
}

#[test]
fn platform_and_edges_stay_clear() {
    let p = HurdleParams::default();
    let mut field = patch_field();
    for &d in &DIFFS {
        for variant in 0..3 {
            hurdle::fill(&mut field, d, variant, &p);
            let plat = central([0.0, 0.0, PATCH, PATCH], 2.0);
            assert!(field.max_in(plat).unwrap() < EPS);
            assert!(spread_in(&field, plat) < EPS);
            assert!(max_abs_on_boundary(&field, [0.0, 0.0, PATCH, PATCH]) < EPS);
        }
    }
}

#[test]
fn smaller_height_range_is_respected() {
    let p = HurdleParams {
        min_height: 0.05,
        max_height: 0.06,
        ..HurdleParams::default()
    };
    let mut field = patch_field();
    let info = hurdle::fill(&mut field, 0.5, 0, &p);
    assert!(
        info.obstacles
            .iter()
            .all(|b| (b.height - 0.055).abs() < 1e-6)
    );
}

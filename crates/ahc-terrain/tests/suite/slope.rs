//! Pyramid slope: gradient bound, steepest gradient, direction, platform, edges.

use ahc_terrain::generators::slope;
use ahc_terrain::rng::stream;
use ahc_terrain::{
    DiscreteParams, GeneratorParams, HurdleParams, SlopeParams, TerrainKind, generate,
};

use crate::common::{
    DIFFS, EPS, PATCH, SEEDS, central, max_abs_on_boundary, patch_field, spread_in,
};

#[test]
fn gradient_bounded_and_reached_for_every_seed_and_difficulty() {
    let (s, h, d) = (
        SlopeParams::default(),
        HurdleParams::default(),
        DiscreteParams::default(),
    );
    let params = GeneratorParams {
        slope: &s,
        hurdle: &h,
        discrete: &d,
    };
    let bound = 16.6f32.to_radians().tan();
    let mut field = patch_field();
    for seed in SEEDS {
        for &diff in &DIFFS {
            for variant in 0..3 {
                let mut rng = stream(seed, 1, 2, 3);
                let info = generate(
                    TerrainKind::Slope,
                    &mut field,
                    diff,
                    variant,
                    &mut rng,
                    params,
                );
                let g = field.max_slope_in(0.0, 0.0, PATCH, PATCH);
                let want = (diff * 16.6f32).to_radians().tan();
                assert!(g <= bound + 1e-4, "seed {seed} d {diff}: {g} > {bound}");
                assert!(
                    (g - want).abs() < 1e-4,
                    "seed {seed} d {diff}: steepest {g} != {want}"
                );
                let sign = if variant % 2 == 0 { 1.0 } else { -1.0 };
                assert!((info.slope_deg - sign * diff * 16.6).abs() < 1e-4);
            }
        }
    }
}

#[test]
fn even_variants_rise_odd_variants_fall() {
    let p = SlopeParams::default();
    let mut field = patch_field();
    for &d in &DIFFS[1..] {
        let top = (d * 16.6f32).to_radians().tan() * 3.0; // cap = (8 - 2) / 2 = 3 m
        for variant in 0..4 {
            slope::fill(&mut field, d, variant, &p);
            let centre = field.height_at(4.0, 4.0);
            let want = if variant % 2 == 0 { top } else { -top };
            assert!(
                (centre - want).abs() < 1e-4,
                "variant {variant}: {centre} vs {want}"
            );
            // Monotone from the edge to the platform along the centre line.
            let mut prev = field.height_at(0.0, 4.0);
            for i in 1..=30 {
                let h = field.height_at(i as f32 * 0.1, 4.0);
                if variant % 2 == 0 {
                    assert!(h >= prev - EPS);
                } else {
                    assert!(h <= prev + EPS);
                }
                prev = h;
            }
        }
    }
}

#[test]
fn platform_flat_and_edges_zero() {
    let p = SlopeParams::default();
    let mut field = patch_field();
    for &d in &DIFFS {
        for variant in 0..3 {
            slope::fill(&mut field, d, variant, &p);
            let plat = central([0.0, 0.0, PATCH, PATCH], 2.0);
            assert!(spread_in(&field, plat) < EPS, "platform not flat");
            assert!(max_abs_on_boundary(&field, [0.0, 0.0, PATCH, PATCH]) < EPS);
        }
    }
}

#[test]
fn ridge_climbs_then_descends_and_is_constant_along_y() {
    let mut field = patch_field();
    let info = slope::fill_ridge(&mut field, 14.0);
    assert_eq!(info.slope_deg, 14.0);
    let g = 14f32.to_radians().tan();
    assert!((field.max_slope_in(0.0, 0.0, PATCH, PATCH) - g).abs() < 1e-4);
    assert!((field.height_at(4.0, 1.0) - 4.0 * g).abs() < 1e-4);
    assert!((field.height_at(2.0, 7.0) - 2.0 * g).abs() < 1e-4);
    assert!((field.height_at(6.0, 3.0) - 2.0 * g).abs() < 1e-4);
    for ix in 0..field.nx {
        for iy in 1..field.ny {
            assert_eq!(field.vertex(ix, iy), field.vertex(ix, 0));
        }
    }
}

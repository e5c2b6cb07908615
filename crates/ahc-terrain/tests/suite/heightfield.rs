//! HeightField: indexing, bilinear lookup, clamping, spans, slopes, blits.

use ahc_terrain::HeightField;
use ahc_terrain::rng::{stream, uniform};

fn random_field(nx: usize, ny: usize, seed: u64) -> HeightField {
    let mut f = HeightField::new(nx, ny, 0.1, [-1.0, 2.0]);
    let mut rng = stream(seed, 99, 0, 0);
    for h in &mut f.heights {
        *h = uniform(&mut rng, -1.0, 1.0);
    }
    f
}

#[test]
fn layout_is_row_major_x_fastest() {
    let mut f = HeightField::new(4, 3, 0.5, [1.0, -2.0]);
    f.set(3, 1, 7.0);
    assert_eq!(f.heights[4 + 3], 7.0);
    assert_eq!(f.vertex(3, 1), 7.0);
    assert_eq!(f.vertex_pos(3, 1), [2.5, -1.5]);
    assert_eq!(f.extent(), [1.0, -2.0, 2.5, -1.0]);
}

#[test]
fn height_at_is_exact_at_vertices() {
    for seed in 0..5 {
        let f = random_field(13, 9, seed);
        for iy in 0..f.ny {
            for ix in 0..f.nx {
                let [x, y] = f.vertex_pos(ix, iy);
                let got = f.height_at(x, y);
                assert!((got - f.vertex(ix, iy)).abs() < 1e-5, "({ix},{iy}): {got}");
            }
        }
    }
}

#[test]
fn height_at_is_linear_between_two_vertices() {
    // h(0,0) = 1, h(1,0) = 3, cell 0.1: along y = 0, h(x) = 1 + (3 - 1) * x / 0.1,
    // so x = 0.025 gives 1.5, x = 0.05 gives 2.0, x = 0.075 gives 2.5.
    let mut f = HeightField::new(3, 3, 0.1, [0.0, 0.0]);
    f.set(0, 0, 1.0);
    f.set(1, 0, 3.0);
    for (x, want) in [
        (0.0, 1.0),
        (0.025, 1.5),
        (0.05, 2.0),
        (0.075, 2.5),
        (0.1, 3.0),
    ] {
        assert!((f.height_at(x, 0.0) - want).abs() < 1e-5, "x={x}");
    }
    // Cell centre = mean of its four corners: (1 + 3 + 0 + 0) / 4 = 1.
    assert!((f.height_at(0.05, 0.05) - 1.0).abs() < 1e-5);
    // Along y at x = 0: from 1 at y = 0 to 0 at y = 0.1, so y = 0.03 gives 0.7.
    assert!((f.height_at(0.0, 0.03) - 0.7).abs() < 1e-5);
}

#[test]
fn height_at_clamps_outside() {
    let f = random_field(6, 5, 3);
    let [x0, y0, x1, y1] = f.extent();
    assert_eq!(f.height_at(x0 - 10.0, y0 - 10.0), f.vertex(0, 0));
    assert_eq!(f.height_at(x1 + 10.0, y1 + 10.0), f.vertex(5, 4));
    let [_, yv] = f.vertex_pos(0, 2);
    assert!((f.height_at(x1 + 3.0, yv) - f.vertex(5, 2)).abs() < 1e-6);
    // Exactly on the far edge uses the last cell with t = 1.
    assert!((f.height_at(x1, y1) - f.vertex(5, 4)).abs() < 1e-6);
}

#[test]
fn single_vertex_field_is_constant() {
    let mut f = HeightField::new(1, 1, 0.1, [0.0, 0.0]);
    f.set(0, 0, 0.4);
    assert_eq!(f.height_at(3.0, -2.0), 0.4);
    assert_eq!(f.min_max(), (0.4, 0.4));
}

#[test]
fn spans_include_boundary_vertices() {
    let f = HeightField::new(81, 81, 0.1, [0.0, 0.0]);
    assert_eq!(f.x_span(3.0, 5.0), 30..51);
    assert_eq!(f.x_span(3.05, 3.15), 31..32);
    assert_eq!(f.x_span(-5.0, 100.0), 0..81);
    assert!(f.x_span(3.01, 3.09).is_empty());
    assert!(f.x_span(9.0, 10.0).is_empty());
    assert!(f.x_span(-3.0, -1.0).is_empty());
}

#[test]
fn min_max_and_slope() {
    let mut f = HeightField::new(5, 5, 0.5, [0.0, 0.0]);
    f.set(2, 2, 1.0);
    f.set(0, 0, -0.5);
    assert_eq!(f.min_max(), (-0.5, 1.0));
    // |1 - 0| / 0.5 = 2 next to the peak; the -0.5 corner gives 1.
    assert!((f.max_slope_in(0.0, 0.0, 2.0, 2.0) - 2.0).abs() < 1e-6);
    assert!((f.max_slope_in(0.0, 0.0, 0.5, 0.5) - 1.0).abs() < 1e-6);
    assert_eq!(f.max_slope_in(1.5, 1.5, 2.0, 2.0), 0.0);
}

#[test]
fn raise_and_blit() {
    let mut f = HeightField::new(10, 10, 0.1, [0.0, 0.0]);
    f.raise_rect([0.2, 0.2, 0.4, 0.3], 0.5);
    f.raise_rect([0.3, 0.2, 0.5, 0.3], 0.2);
    assert_eq!(f.vertex(2, 2), 0.5);
    assert_eq!(f.vertex(3, 3), 0.5);
    assert_eq!(f.vertex(5, 3), 0.2);
    assert_eq!(f.vertex(6, 3), 0.0);
    assert_eq!(f.max_in([0.0, 0.0, 0.9, 0.9]), Some(0.5));
    let mut big = HeightField::new(20, 20, 0.1, [0.0, 0.0]);
    big.blit(&f, 5, 7);
    assert_eq!(big.vertex(7, 9), 0.5);
    assert_eq!(big.vertex(2, 2), 0.0);
}

//! Shared helpers: seeds, difficulties, patch buffers, a cached default grid.

use std::sync::OnceLock;

use ahc_terrain::{HeightField, Terrain, TerrainGridConfig, build_grid};

/// Seeds every property test loops over.
pub const SEEDS: std::ops::Range<u64> = 0..50;
/// Difficulties every property test loops over.
pub const DIFFS: [f32; 4] = [0.0, 0.3, 0.7, 1.0];
/// Patch side [m] of the paper's grid.
pub const PATCH: f32 = 8.0;
/// Absolute tolerance on heights [m].
pub const EPS: f32 = 1e-5;

/// An empty 8 m x 8 m patch buffer at 0.1 m (81 x 81 vertices).
pub fn patch_field() -> HeightField {
    HeightField::new(81, 81, 0.1, [0.0, 0.0])
}

/// The default grid for seed 7, built once per test run.
pub fn default_grid() -> &'static Terrain {
    static GRID: OnceLock<Terrain> = OnceLock::new();
    GRID.get_or_init(|| build_grid(&TerrainGridConfig::default(), 7).expect("default grid"))
}

/// `[x0, y0, x1, y1]` of the square of side `side` centred in `bounds`.
pub fn central(bounds: [f32; 4], side: f32) -> [f32; 4] {
    let cx = 0.5 * (bounds[0] + bounds[2]);
    let cy = 0.5 * (bounds[1] + bounds[3]);
    let h = 0.5 * side;
    [cx - h, cy - h, cx + h, cy + h]
}

/// Highest minus lowest vertex inside `rect`.
pub fn spread_in(field: &HeightField, rect: [f32; 4]) -> f32 {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for iy in field.y_span(rect[1], rect[3]) {
        for ix in field.x_span(rect[0], rect[2]) {
            lo = lo.min(field.vertex(ix, iy));
            hi = hi.max(field.vertex(ix, iy));
        }
    }
    hi - lo
}

/// Largest |height| over the boundary vertices of `rect` (the patch edge).
pub fn max_abs_on_boundary(field: &HeightField, rect: [f32; 4]) -> f32 {
    let xs = field.x_span(rect[0], rect[2]);
    let ys = field.y_span(rect[1], rect[3]);
    let mut m = 0.0f32;
    for ix in xs.clone() {
        m = m.max(field.vertex(ix, ys.start).abs());
        m = m.max(field.vertex(ix, ys.end - 1).abs());
    }
    for iy in ys {
        m = m.max(field.vertex(xs.start, iy).abs());
        m = m.max(field.vertex(xs.end - 1, iy).abs());
    }
    m
}

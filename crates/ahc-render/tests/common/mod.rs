//! The scenes the tests render: the 20-DoF G1 standing in its default pose at the origin, on
//! the plane or on a height field; scratch folders; pixel comparisons.

#![allow(dead_code)]

use std::path::PathBuf;

use ahc_render::Frame;
use ahc_sim::{G1Model, Ground, RobotSim, SimConfig, build_g1};
use ahc_terrain::HeightField;

pub fn g1(ground: Ground<'_>) -> (G1Model, RobotSim) {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, ground).expect("make setup has installed the G1 model");
    let sim = RobotSim::new(&g1, &cfg, [0.0, 0.0, 0.0]);
    (g1, sim)
}

pub fn g1_on_plane() -> (G1Model, RobotSim) {
    g1(Ground::Plane)
}

/// A flat 8 m x 8 m field around the origin, or the same with a 0.4 m block at x in [0.6, 1.6].
pub fn field(with_block: bool) -> HeightField {
    let mut f = HeightField::new(81, 81, 0.1, [-4.0, -4.0]);
    if with_block {
        f.raise_rect([0.6, -1.0, 1.6, 1.0], 0.4);
    }
    f
}

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-render-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir is writable");
    dir
}

/// Sum of absolute channel differences.
pub fn diff(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3).map(|i| a[i].abs_diff(b[i]) as u32).sum()
}

/// Fraction of pixels whose colours differ by more than `tol` between two frames.
pub fn changed_fraction(a: &Frame, b: &Frame, tol: u32) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let n = a.rgb.len() / 3;
    let changed = a
        .rgb
        .chunks_exact(3)
        .zip(b.rgb.chunks_exact(3))
        .filter(|(p, q)| diff([p[0], p[1], p[2]], [q[0], q[1], q[2]]) > tol)
        .count();
    changed as f64 / n as f64
}

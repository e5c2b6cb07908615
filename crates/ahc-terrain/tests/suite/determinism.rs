//! Same seed -> identical terrain; different seed -> different random layout.

use ahc_terrain::{TerrainGridConfig, TerrainKind, build_grid};

use crate::common::default_grid;

#[test]
fn same_seed_identical_heights() {
    let again = build_grid(&TerrainGridConfig::default(), 7).unwrap();
    let first = default_grid();
    assert!(
        first.field.heights == again.field.heights,
        "heights differ for the same seed"
    );
    assert_eq!(first.patches, again.patches);
}

#[test]
fn different_seed_different_discrete_layout() {
    let cfg = TerrainGridConfig {
        levels: 2,
        ..TerrainGridConfig::default()
    };
    let a = build_grid(&cfg, 1).unwrap();
    let b = build_grid(&cfg, 2).unwrap();
    assert_ne!(a.field.heights, b.field.heights);
    for l in 0..2 {
        for c in 0..12 {
            let (pa, pb) = (a.patch(l, c), b.patch(l, c));
            if pa.kind == TerrainKind::Discrete {
                assert_ne!(pa.info.obstacles, pb.info.obstacles, "({l}, {c})");
            } else {
                // Deterministic kinds do not depend on the seed.
                assert_eq!(pa.info, pb.info);
            }
        }
    }
    // Within one seed, discrete patches differ across columns and across levels
    // (each patch has its own stream; compare positions, heights scale with level).
    // Patch-local corners in millimetres, so equal layouts compare equal across patches.
    let rects = |l, c| {
        let p = a.patch(l, c);
        let [bx, by, _, _] = p.bounds;
        let mm = |v: f32, o: f32| ((v - o) * 1000.0).round() as i64;
        p.info
            .obstacles
            .iter()
            .map(|o| {
                let [x0, y0, x1, y1] = o.rect;
                [mm(x0, bx), mm(y0, by), mm(x1, bx), mm(y1, by)]
            })
            .collect::<Vec<_>>()
    };
    assert_ne!(rects(1, 9), rects(1, 10));
    assert_ne!(rects(0, 9), rects(1, 9));
}

#[test]
fn a_patch_does_not_depend_on_the_rest_of_the_grid() {
    // Patch (1, 9) draws from its own stream: a grid with fewer levels gives it the same blocks.
    let small = TerrainGridConfig {
        levels: 2,
        ..TerrainGridConfig::default()
    };
    let a = build_grid(&small, 7).unwrap();
    let full = default_grid();
    let pa = &a.patch(1, 9).info;
    // Difficulty differs (1/1 vs 1/9), so compare positions only.
    let pos = |o: &ahc_terrain::Obstacle| o.rect;
    let rects_small: Vec<_> = pa.obstacles.iter().map(pos).collect();
    let rects_full: Vec<_> = full.patch(1, 9).info.obstacles.iter().map(pos).collect();
    assert_eq!(rects_small, rects_full);
}

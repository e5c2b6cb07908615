//! Evaluation strip: order, layout and the paper's ranges for any seed.

use ahc_terrain::{EvalTask, EvalTerrainConfig, Terrain, TerrainKind, build_eval};

use crate::common::{EPS, PATCH, SEEDS, central, max_abs_on_boundary};

fn build(task: EvalTask, seed: u64) -> Terrain {
    build_eval(&EvalTerrainConfig::default(), task, seed).unwrap()
}

#[test]
fn four_patches_in_order_side_by_side_along_y() {
    let t = build(EvalTask::Locomotion, 0);
    assert_eq!((t.levels, t.columns, t.patches.len()), (1, 4, 4));
    let kinds = [
        TerrainKind::Flat,
        TerrainKind::Slope,
        TerrainKind::Hurdle,
        TerrainKind::Discrete,
    ];
    for (i, p) in t.patches.iter().enumerate() {
        assert_eq!(
            (p.level, p.column, p.kind, p.difficulty),
            (0, i, kinds[i], 1.0)
        );
        let y0 = 8.0 + i as f32 * 9.0; // border 8 m, patch 8 m + gap 1 m
        let want = [8.0, y0, 16.0, y0 + 8.0];
        for (a, b) in p.bounds.iter().zip(want) {
            assert!((a - b).abs() < 1e-4, "{:?}", p.bounds);
        }
        assert!(std::ptr::eq(t.patch(0, i), p));
    }
    // Gaps and border are flat.
    for i in 0..3 {
        let y = 16.0 + i as f32 * 9.0;
        assert_eq!(t.field.max_in([0.0, y + 0.1, 24.0, y + 0.9]), Some(0.0));
    }
    assert_eq!(t.field.max_in([0.0, 0.0, 7.9, 51.0]), Some(0.0));
    assert!((t.field.extent()[3] - 51.0).abs() < 1e-4);
}

#[test]
fn patches_within_paper_ranges_for_any_seed() {
    for seed in SEEDS {
        for task in [EvalTask::Locomotion, EvalTask::Recovery] {
            let t = build(task, seed);
            let f = &t.field;
            // Plane.
            let plane = t.patch(0, 0);
            assert_eq!(f.max_in(plane.bounds), Some(0.0));
            assert_eq!(f.min_max().0, 0.0);
            // Slope: ridge along x at 12..16 deg.
            let s = t.patch(0, 1);
            let ang = s.info.slope_deg;
            assert!((12.0..=16.0).contains(&ang), "angle {ang}");
            let g = ang.to_radians().tan();
            let [x0, y0, x1, y1] = s.bounds;
            assert!((f.max_slope_in(x0, y0, x1, y1) - g).abs() < 1e-4);
            let yc = 0.5 * (y0 + y1);
            assert!(f.height_at(x0, yc).abs() < EPS && f.height_at(x1, yc).abs() < EPS);
            assert!((f.height_at(x0 + 4.0, yc) - 4.0 * g).abs() < 1e-4, "crest");
            assert!(
                (f.height_at(x0 + 2.0, y0 + 1.0) - f.height_at(x0 + 2.0, y1 - 1.0)).abs() < EPS
            );
            // Hurdle: 3 or 8 bars of constant x, evenly spaced, 0.08..0.10 m.
            let h = t.patch(0, 2);
            let n = if task == EvalTask::Locomotion { 3 } else { 8 };
            assert_eq!(h.info.obstacles.len(), n);
            for (k, bar) in h.info.obstacles.iter().enumerate() {
                assert!((0.08..=0.10).contains(&bar.height), "bar {}", bar.height);
                let cx = 0.5 * (bar.rect[0] + bar.rect[2]);
                let want = h.bounds[0] + (k + 1) as f32 * PATCH / (n + 1) as f32;
                assert!((cx - want).abs() < 1e-4, "bar centre {cx} vs {want}");
                let [w, l] = bar.size();
                assert!(w < 0.3 && l > 7.0, "constant-x line");
            }
            let hmax = f.max_in(h.bounds).unwrap();
            assert!((0.08 - EPS..=0.10 + EPS).contains(&hmax));
            // Discrete: 20 blocks, sides 0.5..2.0, heights 0.08..0.10.
            let d = t.patch(0, 3);
            assert_eq!(d.info.obstacles.len(), 20);
            for b in &d.info.obstacles {
                assert!((0.08..=0.10).contains(&b.height), "block {}", b.height);
                for side in b.size() {
                    assert!((0.5 - 1e-4..=2.0 + 1e-4).contains(&side));
                }
            }
            let dmax = f.max_in(d.bounds).unwrap();
            assert!((0.08 - EPS..=0.10 + EPS).contains(&dmax));
            for p in [h, d] {
                assert!(max_abs_on_boundary(f, p.bounds) < EPS);
            }
        }
    }
}

#[test]
fn start_points_per_task() {
    for seed in 0..10 {
        let loco = build(EvalTask::Locomotion, seed);
        let rec = build(EvalTask::Recovery, seed);
        for (lp, rp) in loco.patches.iter().zip(&rec.patches) {
            let c = lp.centre();
            let [x, y, z] = lp.start();
            assert!((x - (lp.bounds[0] + 0.5)).abs() < 1e-4 && (y - c[1]).abs() < 1e-4);
            assert!((z - loco.height_at(x, y)).abs() < EPS);
            let [x, y, z] = rp.start();
            let want_x = if rp.kind == TerrainKind::Slope {
                rp.bounds[0] + 2.0
            } else {
                c[0]
            };
            assert!((x - want_x).abs() < 1e-4 && (y - c[1]).abs() < 1e-4);
            assert!((z - rec.height_at(x, y)).abs() < EPS);
        }
        // The locomotion start on the discrete patch is clear of blocks (1 m square).
        let d = loco.patch(0, 3);
        let [sx, sy, sz] = d.start();
        assert_eq!(sz, 0.0);
        assert_eq!(loco.field.max_in(central([sx, sy, sx, sy], 1.0)), Some(0.0));
        let dr = rec.patch(0, 3);
        assert_eq!(rec.field.max_in(central(dr.bounds, 1.0)), Some(0.0));
        // On the slope the locomotion start is 0.5 m up the rising face.
        let s = loco.patch(0, 1);
        let g = s.info.slope_deg.to_radians().tan();
        assert!((s.start()[2] - 0.5 * g).abs() < 1e-4);
    }
}

#[test]
fn seeds_change_draws() {
    let a = build(EvalTask::Recovery, 1);
    let b = build(EvalTask::Recovery, 2);
    assert_ne!(a.patch(0, 1).info.slope_deg, b.patch(0, 1).info.slope_deg);
    assert_ne!(a.patch(0, 3).info.obstacles, b.patch(0, 3).info.obstacles);
    assert_eq!(a, build(EvalTask::Recovery, 1));
}

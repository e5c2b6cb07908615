//! Training grid: layout, difficulties, env origins, no cliffs between patches.

use ahc_terrain::{TerrainGridConfig, TerrainKind, build_grid};

use crate::common::{EPS, central, default_grid, spread_in};

#[test]
fn layout_matches_the_paper() {
    let t = default_grid();
    assert_eq!((t.levels, t.columns), (10, 12));
    assert_eq!(t.patches.len(), 120);
    // 8 m border + 10 (12) patches of 8 m + 8 m border at 0.1 m: 960 (1120) cells.
    assert_eq!((t.field.nx, t.field.ny), (961, 1121));
    assert_eq!(t.field.origin, [0.0, 0.0]);
    let kinds = [
        TerrainKind::Flat,
        TerrainKind::Slope,
        TerrainKind::Hurdle,
        TerrainKind::Discrete,
    ];
    for l in 0..10 {
        for c in 0..12 {
            let p = t.patch(l, c);
            assert_eq!((p.level, p.column), (l, c));
            assert_eq!(p.kind, kinds[c / 3]);
            assert!((p.difficulty - l as f32 / 9.0).abs() < 1e-6);
            let want = [
                8.0 + 8.0 * l as f32,
                8.0 + 8.0 * c as f32,
                16.0 + 8.0 * l as f32,
                16.0 + 8.0 * c as f32,
            ];
            for (a, b) in p.bounds.iter().zip(want) {
                assert!((a - b).abs() < 1e-4, "{:?} vs {want:?}", p.bounds);
            }
            assert_eq!(t.env_origin(l, c), p.origin);
            assert_eq!(p.start(), p.origin);
        }
    }
    assert!(t.get_patch(10, 0).is_none() && t.get_patch(0, 12).is_none());
}

#[test]
#[should_panic(expected = "out of range")]
fn patch_out_of_range_panics() {
    default_grid().patch(0, 12);
}

#[test]
fn env_origins_sit_on_flat_ground() {
    let t = default_grid();
    for p in &t.patches {
        let [x, y, z] = p.origin;
        let c = p.centre();
        assert!((x - c[0]).abs() < 1e-4 && (y - c[1]).abs() < 1e-4);
        assert!(
            (z - t.height_at(x, y)).abs() < EPS,
            "{:?} z {z}",
            (p.level, p.column)
        );
        let sq = central(p.bounds, 2.0);
        assert!(
            spread_in(&t.field, sq) < EPS,
            "central 2 m not flat at {:?}",
            (p.level, p.column)
        );
        // z is the max of the central square (legged_gym's rule).
        assert!((t.field.max_in(sq).unwrap() - z).abs() < EPS);
    }
}

#[test]
fn slope_origins_follow_direction_and_difficulty() {
    let t = default_grid();
    for l in 0..10 {
        let top = (l as f32 / 9.0 * 16.6f32).to_radians().tan() * 3.0;
        for (c, sign) in [(3, 1.0), (4, -1.0), (5, 1.0)] {
            let z = t.env_origin(l, c)[2];
            assert!((z - sign * top).abs() < 1e-4, "level {l} column {c}: {z}");
        }
    }
}

#[test]
fn patch_edges_are_zero_so_neighbours_never_form_cliffs() {
    let t = default_grid();
    let f = &t.field;
    for p in &t.patches {
        let xs = f.x_span(p.bounds[0], p.bounds[2]);
        let ys = f.y_span(p.bounds[1], p.bounds[3]);
        for ix in xs.clone() {
            assert_eq!(f.vertex(ix, ys.start), 0.0);
            assert_eq!(f.vertex(ix, ys.end - 1), 0.0);
        }
        for iy in ys {
            assert_eq!(f.vertex(xs.start, iy), 0.0);
            assert_eq!(f.vertex(xs.end - 1, iy), 0.0);
        }
    }
    // The border is flat.
    assert_eq!(f.max_in([0.0, 0.0, 8.0, 112.0]), Some(0.0));
    assert_eq!(f.max_in([88.0, 0.0, 96.0, 112.0]), Some(0.0));
    let g = 16.6f32.to_radians().tan();
    assert!(
        f.max_slope_in(0.0, 0.0, 96.0, 8.0 + 48.0) <= g + 1e-4,
        "flat+slope columns"
    );
}

#[test]
fn obstacles_are_in_world_coordinates_inside_their_patch() {
    let t = default_grid();
    for p in &t.patches {
        for o in &p.info.obstacles {
            let [x0, y0, x1, y1] = o.rect;
            assert!(
                p.contains(x0, y0) && p.contains(x1, y1),
                "{:?} outside {:?}",
                o.rect,
                p.bounds
            );
        }
        let n = p.info.obstacles.len();
        match p.kind {
            TerrainKind::Discrete => assert_eq!(n, 20),
            TerrainKind::Hurdle => assert!(n >= 4),
            _ => assert_eq!(n, 0),
        }
        assert!(t.patch_at(p.centre()[0], p.centre()[1]) == Some(p));
    }
}

#[test]
fn custom_columns_and_single_level() {
    let cfg = TerrainGridConfig {
        levels: 1,
        columns: vec![
            TerrainKind::Slope,
            TerrainKind::Discrete,
            TerrainKind::Slope,
        ],
        border: 1.0,
        ..TerrainGridConfig::default()
    };
    assert_eq!(cfg.variant(2), 1);
    let t = build_grid(&cfg, 1).unwrap();
    assert_eq!((t.field.nx, t.field.ny), (101, 261));
    assert_eq!(t.patch(0, 0).difficulty, 0.0);
    assert_eq!(t.patch(0, 1).info.obstacles.len(), 20);
    assert_eq!(t.field.min_max().0, 0.0);
}

//! The height field in MuJoCo matches ahc-terrain's grid: vertex heights and env origins agree
//! with ray casts against the compiled model, and a robot placed at an origin lands on it.

use ahc_sim::{Ground, NUM_JOINTS, RobotSim, SimConfig, build_g1};
use ahc_terrain::{
    EvalTask, EvalTerrainConfig, TerrainGridConfig, TerrainKind, build_eval, build_grid,
};

/// The geom a ray cast straight down from 5 m at (x, y) hits first, and the height of the hit.
fn ray_hit(sim: &mut RobotSim, x: f64, y: f64) -> (Option<usize>, f64) {
    let (geom, dist) = sim
        .data_mut()
        .ray(&[x, y, 5.0], &[0.0, 0.0, -1.0], None, true, None, None);
    (geom, 5.0 - dist)
}

/// Height of the simulated ground under (x, y), asserting that the ray hits `ground_geom`.
fn ray_height(sim: &mut RobotSim, ground_geom: usize, x: f64, y: f64) -> f64 {
    let (geom, z) = ray_hit(sim, x, y);
    assert_eq!(
        geom,
        Some(ground_geom),
        "the ray at ({x}, {y}) hits the ground"
    );
    z
}

#[test]
fn mujoco_height_field_matches_the_grid_and_origins_sit_on_it() {
    let terrain = build_grid(&TerrainGridConfig::default(), 3).unwrap();
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Terrain(&terrain.field)).unwrap();
    let ground = g1.layout.ground_geoms[0];
    assert_eq!(
        g1.layout.ground_geoms.len(),
        1,
        "a grid with pits is a height field alone"
    );
    // The robot stands in the border's corner, clear of every ray below.
    let mut sim = RobotSim::new(&g1, &cfg, [0.5, 0.5, 0.0]);
    let f = &terrain.field;
    let (lo, hi) = f.min_max();
    // Vertices spread over the field, including the highest and lowest ones.
    let imax = f.heights.iter().position(|h| *h == hi).unwrap();
    let imin = f.heights.iter().position(|h| *h == lo).unwrap();
    let mut checked = 0;
    for idx in (0..f.heights.len()).step_by(9973).chain([imax, imin]) {
        let (ix, iy) = (idx % f.nx, idx / f.nx);
        if ix < 20 || iy < 20 || ix + 1 == f.nx || iy + 1 == f.ny {
            continue;
        }
        let [x, y] = f.vertex_pos(ix, iy);
        let z = ray_height(&mut sim, ground, f64::from(x), f64::from(y));
        // MuJoCo stores the field as f32 normalized to [0, 1] times the range (1.8 m here).
        assert!(
            (z - f64::from(f.vertex(ix, iy))).abs() < 2e-3,
            "vertex ({ix}, {iy}): mujoco {z} vs {}",
            f.vertex(ix, iy)
        );
        checked += 1;
    }
    assert!(checked > 50, "{checked} vertices checked");
    for p in &terrain.patches {
        let [x, y, z] = p.origin;
        let hit = ray_height(&mut sim, ground, f64::from(x), f64::from(y));
        assert!(
            (hit - f64::from(z)).abs() < 2e-3,
            "patch ({}, {}) {:?}: origin z {z} vs ground {hit}",
            p.level,
            p.column,
            p.kind
        );
    }
}

#[test]
fn robot_at_a_hard_patch_origin_lands_on_it() {
    let terrain = build_grid(&TerrainGridConfig::default(), 3).unwrap();
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Terrain(&terrain.field)).unwrap();
    // The top slope level: the origin sits on the pyramid's platform, ~0.9 m above the border.
    let column = terrain
        .patches
        .iter()
        .find(|p| format!("{:?}", p.kind) == "Slope")
        .unwrap()
        .column;
    let origin = terrain
        .env_origin(terrain.levels - 1, column)
        .map(f64::from);
    assert!(origin[2].abs() > 0.3, "a high or low platform: {origin:?}");
    let mut sim = RobotSim::new(&g1, &cfg, origin);
    for _ in 0..15 {
        sim.step(&[0.0; NUM_JOINTS]);
    }
    let s = sim.state();
    assert!(
        s.foot_in_contact(0, 1.0) && s.foot_in_contact(1, 1.0),
        "both feet on the platform"
    );
    let height = s.base_pos[2] - origin[2];
    assert!(
        (0.6..0.8).contains(&height),
        "base {height} m above the platform"
    );
}

#[test]
fn a_field_without_pits_stands_on_the_plane() {
    let terrain = build_eval(&EvalTerrainConfig::default(), EvalTask::Recovery, 3).unwrap();
    let f = &terrain.field;
    assert!(f.min_max().0 >= 0.0, "the evaluation strip has no pits");
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Terrain(f)).unwrap();
    let [plane, field] = g1.layout.ground_geoms[..] else {
        panic!("a plane and a field: {:?}", g1.layout.ground_geoms);
    };
    let mut sim = RobotSim::new(&g1, &cfg, [0.5, 0.5, 0.0]);
    // Raised vertices are the field's surface at their height; flat ones the plane's, at 0.
    let (mut raised, mut flat) = (0, 0);
    for idx in (0..f.heights.len()).step_by(97) {
        let (ix, iy) = (idx % f.nx, idx / f.nx);
        if ix < 20 || iy < 20 || ix + 1 == f.nx || iy + 1 == f.ny {
            continue;
        }
        let [x, y] = f.vertex_pos(ix, iy);
        let h = f64::from(f.vertex(ix, iy));
        let (geom, z) = ray_hit(&mut sim, f64::from(x), f64::from(y));
        if h > 0.0 {
            assert_eq!(
                geom,
                Some(field),
                "vertex ({ix}, {iy}) at {h} m is the field's"
            );
            assert!(
                (z - h).abs() < 2e-3,
                "vertex ({ix}, {iy}): mujoco {z} vs {h}"
            );
            raised += 1;
        } else {
            assert_eq!(geom, Some(plane), "flat vertex ({ix}, {iy}) is the plane's");
            assert!(z.abs() < 1e-9, "the plane is at 0, hit at {z}");
            flat += 1;
        }
    }
    assert!(
        raised > 20 && flat > 20,
        "{raised} raised, {flat} flat vertices checked"
    );
    // A robot standing on the flat patch touches the plane only.
    let p = terrain
        .patches
        .iter()
        .find(|p| p.kind == TerrainKind::Flat)
        .unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, p.start.map(f64::from));
    for _ in 0..15 {
        sim.step(&[0.0; NUM_JOINTS]);
    }
    let touching: Vec<usize> = sim
        .data()
        .contact()
        .iter()
        .flat_map(|c| [c.geom1 as usize, c.geom2 as usize])
        .filter(|g| g1.layout.ground_geoms.contains(g))
        .collect();
    assert!(!touching.is_empty(), "the robot stands on the ground");
    assert!(
        touching.iter().all(|g| *g == plane),
        "ground geoms touched: {touching:?}"
    );
}

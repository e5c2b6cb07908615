//! The real renderer (EGL, Mesa, MuJoCo) on the G1: what a frame shows and what changes it.

mod common;

use ahc_render::{Camera, RenderError, RenderOptions, Renderer, Target};
use ahc_sim::{Ground, SimConfig, build_g1, robot};
use common::{changed_fraction, diff, g1, g1_on_plane};

const W: u32 = 320;
const H: u32 = 240;

#[test]
fn standing_g1_is_drawn_at_the_centre_against_the_background() {
    let (g1, sim) = g1_on_plane();
    let mut r = Renderer::new(&g1.model, W, H).unwrap();
    let cam = Camera::tracking_named(&g1.model, robot::names::PELVIS).unwrap();
    let f = r.render(sim.data(), &cam).unwrap();
    assert_eq!(
        (f.width, f.height, f.rgb.len()),
        (W, H, (3 * W * H) as usize)
    );
    assert!(
        f.distinct_colours() > 50,
        "only {} colours",
        f.distinct_colours()
    );

    let corners =
        [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)].map(|(x, y)| f.pixel(x, y).unwrap());
    // The box around the image centre (the tracked pelvis) shows the robot, unlike any corner.
    let (mut robot_like, mut total) = (0, 0);
    for y in H / 2 - 20..H / 2 + 20 {
        for x in W / 2 - 8..W / 2 + 8 {
            let p = f.pixel(x, y).unwrap();
            total += 1;
            if corners.iter().all(|&c| diff(p, c) > 60) {
                robot_like += 1;
            }
        }
    }
    assert!(
        robot_like * 2 > total,
        "{robot_like} of {total} centre pixels differ from the corners {corners:?}"
    );
    // Sky (top) and ground (bottom) are different colours.
    assert!(diff(corners[0], corners[2]) > 30, "{corners:?}");
}

#[test]
fn moving_the_robot_sideways_changes_the_frame_and_the_same_state_does_not() {
    let (g1, mut sim) = g1_on_plane();
    let mut r = Renderer::new(&g1.model, W, H).unwrap();
    let start = sim.data().xpos()[g1.layout.pelvis];
    let cam = Camera::fixed(start);
    let a = r.render(sim.data(), &cam).unwrap();
    let again = r.render(sim.data(), &cam).unwrap();
    assert_eq!(a, again, "the same state rendered twice differs");

    sim.data_mut().qpos_mut()[1] += 1.0;
    sim.data_mut().forward();
    let b = r.render(sim.data(), &cam).unwrap();
    let changed = changed_fraction(&a, &b, 30);
    assert!(
        changed > 0.05,
        "only {:.1} % of the pixels changed",
        100.0 * changed
    );

    // A camera that tracks the pelvis keeps the robot where it was.
    let track = Camera {
        target: Target::Body(g1.layout.pelvis),
        offset: [0.0; 3],
        ..cam
    };
    sim.data_mut().qpos_mut()[1] -= 1.0;
    sim.data_mut().forward();
    let at_start = r.render(sim.data(), &track).unwrap();
    sim.data_mut().qpos_mut()[1] += 1.0;
    sim.data_mut().forward();
    let tracked = r.render(sim.data(), &track).unwrap();
    let tracked_change = changed_fraction(&at_start, &tracked, 30);
    assert!(
        tracked_change < changed / 2.0,
        "tracking changed {:.1} % of the pixels, a fixed camera {:.1} %",
        100.0 * tracked_change,
        100.0 * changed
    );
}

#[test]
fn the_height_field_is_drawn() {
    let flat = common::field(false);
    let block = common::field(true);
    let (g_flat, sim) = g1(Ground::Terrain(&flat));
    let (g_block, _) = g1(Ground::Terrain(&block));
    // The block stands at +x, in front of the robot; look from its side.
    let cam = Camera::fixed([0.8, 0.0, 0.4])
        .with_angles(90.0, -20.0)
        .with_distance(3.5);
    let a = Renderer::new(&g_flat.model, W, H)
        .unwrap()
        .render(sim.data(), &cam)
        .unwrap();
    let b = Renderer::new(&g_block.model, W, H)
        .unwrap()
        .render(sim.data(), &cam)
        .unwrap();
    assert!(a.distinct_colours() > 20);
    let changed = changed_fraction(&a, &b, 20);
    assert!(
        changed > 0.03,
        "the 0.4 m block changed {:.2} % of the pixels",
        100.0 * changed
    );
}

#[test]
fn data_of_another_model_is_rejected() {
    let (g1, _) = g1_on_plane();
    let cfg = SimConfig {
        fixed_base: true,
        ..SimConfig::default()
    };
    let fixed = build_g1(&cfg, Ground::Plane).unwrap();
    let other = ahc_sim::RobotSim::new(&fixed, &cfg, [0.0; 3]);
    let mut r = Renderer::new(&g1.model, 64, 48).unwrap();
    let err = r
        .render(other.data(), &Camera::fixed([0.0; 3]))
        .unwrap_err();
    assert!(matches!(err, RenderError::ModelMismatch { .. }), "{err}");
}

#[test]
fn bad_sizes_options_and_targets_are_errors() {
    let (g1, sim) = g1_on_plane();
    let err = Renderer::new(&g1.model, 0, 240).err().unwrap().to_string();
    assert!(err.contains("0x240"), "{err}");
    let opts = RenderOptions {
        multisample: 64,
        ..RenderOptions::default()
    };
    let err = Renderer::with_options(&g1.model, 32, 32, opts)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("multisample count 64"), "{err}");
    let err = Camera::tracking_named(&g1.model, "no_such_link")
        .unwrap_err()
        .to_string();
    assert!(err.contains("'no_such_link'"), "{err}");

    let mut r = Renderer::new(&g1.model, 32, 32).unwrap();
    let err = r
        .render(sim.data(), &Camera::tracking(10_000))
        .unwrap_err()
        .to_string();
    assert!(err.contains("body id 10000 is out of range"), "{err}");
}

#[test]
fn multisampling_and_styling_options_change_the_picture() {
    let (g1, sim) = g1_on_plane();
    let cam = Camera::tracking_named(&g1.model, robot::names::PELVIS).unwrap();
    let plain = Renderer::new(&g1.model, W, H)
        .unwrap()
        .render(sim.data(), &cam)
        .unwrap();
    let smooth_opts = RenderOptions {
        multisample: 4,
        ..RenderOptions::default()
    };
    let smooth = Renderer::with_options(&g1.model, W, H, smooth_opts)
        .unwrap()
        .render(sim.data(), &cam)
        .unwrap();
    // Antialiasing blends edge pixels: more distinct colours, few pixels changed.
    assert!(smooth.distinct_colours() > plain.distinct_colours());
    assert!(changed_fraction(&plain, &smooth, 30) < 0.2);

    // The model's own colours: mjlab's collision geoms are translucent green.
    let model_colours = RenderOptions {
        robot_rgba: None,
        ..RenderOptions::default()
    };
    let green = Renderer::with_options(&g1.model, W, H, model_colours)
        .unwrap()
        .render(sim.data(), &cam)
        .unwrap();
    let p = green.pixel(W / 2, H / 2 - 40).unwrap();
    let q = plain.pixel(W / 2, H / 2 - 40).unwrap();
    assert!(
        p[1] > p[0] && p[1] > p[2],
        "model colours at the torso: {p:?}"
    );
    assert!(diff(p, q) > 30, "{p:?} vs {q:?}");
}

/// Mean luma (Rec. 601) of a frame, 0-255.
fn mean_luma(f: &ahc_render::Frame) -> f64 {
    let px = f.rgb.chunks_exact(3);
    let n = px.len() as f64;
    px.map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .sum::<f64>()
        / n
}

#[test]
fn the_lean_state_is_drawn_with_the_visual_meshes_in_a_lit_scene() {
    let (lean, mut sim) = g1_on_plane();
    let visual = ahc_sim::build_g1_visual(&SimConfig::default(), Ground::Plane).unwrap();
    assert_eq!(visual.model.nq(), lean.model.nq(), "same joints");
    assert!(
        visual.model.ngeom() > lean.model.ngeom() + 20,
        "{} geoms, lean {}: the meshes are kept",
        visual.model.ngeom(),
        lean.model.ngeom()
    );
    let cam = Camera::tracking_named(&visual.model, robot::names::PELVIS).unwrap();
    let mut r = Renderer::with_options(&visual.model, W, H, RenderOptions::meshes()).unwrap();
    let meshes = r.render(sim.data(), &cam).unwrap();
    let mut old = Renderer::new(&lean.model, W, H).unwrap();
    let capsules = old.render(sim.data(), &cam).unwrap();
    assert!(
        mean_luma(&meshes) > mean_luma(&capsules) + 30.0,
        "luma {:.0} (meshes) vs {:.0} (capsules)",
        mean_luma(&meshes),
        mean_luma(&capsules)
    );
    assert!(changed_fraction(&meshes, &capsules, 30) > 0.3);
    // The pose comes from the lean state: moving the robot moves the drawing.
    sim.data_mut().qpos_mut()[1] += 0.5;
    sim.data_mut().forward();
    let moved = r
        .render(sim.data(), &Camera::fixed([0.0, 0.0, 0.7]))
        .unwrap();
    let still = {
        sim.data_mut().qpos_mut()[1] -= 0.5;
        sim.data_mut().forward();
        r.render(sim.data(), &Camera::fixed([0.0, 0.0, 0.7]))
            .unwrap()
    };
    assert!(changed_fraction(&moved, &still, 30) > 0.01);
}

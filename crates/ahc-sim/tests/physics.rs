//! The bare simulator against physics a person can check (issue 2): PD holds the default pose
//! with the base fixed; a released robot lands and its feet carry its weight; a robot laid on its
//! back or front comes to rest with the expected gravity vector.

use ahc_sim::math::quat_from_axis_angle;
use ahc_sim::{Ground, NUM_JOINTS, ResetState, RobotSim, SimConfig, build_g1};

const G: f64 = 9.81;

#[test]
fn pd_holds_the_default_pose_with_the_base_fixed() {
    let cfg = SimConfig {
        fixed_base: true,
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let zero = [0.0f32; NUM_JOINTS];
    for _ in 0..200 {
        // 4 s at 50 Hz: the legs creep into place for ~3 s
        assert!(sim.step(&zero).is_none());
    }
    let s = sim.state();
    let default_q = cfg.default_q();
    for i in 0..NUM_JOINTS {
        // Gravity sag of a hanging leg under Kp 40..200: well under 0.05 rad.
        assert!(
            (s.q[i] - default_q[i]).abs() < 0.05,
            "joint {i}: q {} vs default {}",
            s.q[i],
            default_q[i]
        );
        assert!(
            s.qd[i].abs() < 1e-3,
            "joint {i} still moves: {} rad/s",
            s.qd[i]
        );
    }
    assert_eq!(s.base_lin_vel, [0.0; 3], "the base is welded");
}

#[test]
fn released_robot_lands_and_its_feet_carry_its_weight() {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let weight = g1.layout.mass * G;
    let zero = [0.0f32; NUM_JOINTS];
    let mut sum = 0.0;
    let mut n = 0;
    // Steps 10..30 (0.2-0.6 s): landed, not yet toppled (PD alone topples after ~0.8 s).
    for step in 0..30 {
        sim.step(&zero);
        let s = sim.state();
        if step >= 10 {
            assert!(
                s.gravity[2] < -0.97,
                "still upright at step {step}: gravity {:?}",
                s.gravity
            );
            assert!(
                s.foot_in_contact(0, 1.0) && s.foot_in_contact(1, 1.0),
                "both feet down at step {step}"
            );
            sum += s.feet_force[0][2] + s.feet_force[1][2];
            n += 1;
            // The feet carry everything: no other body touches the ground.
            let other: f64 = s
                .body_force
                .iter()
                .enumerate()
                .filter(|(b, _)| !g1.layout.feet.contains(b))
                .map(|(_, f)| f[2].abs())
                .sum();
            assert!(
                other < 1e-6,
                "non-foot contact force {other} N at step {step}"
            );
        }
    }
    let mean = sum / n as f64;
    assert!(
        (mean / weight - 1.0).abs() < 0.05,
        "mean foot force {mean:.1} N vs weight {weight:.1} N"
    );
}

fn lying(sim: &mut RobotSim, cfg: &SimConfig, pitch: f64) {
    let q = quat_from_axis_angle([0.0, 1.0, 0.0], pitch);
    sim.reset(&ResetState {
        base_pos: [0.0, 0.0, 0.3],
        base_quat: q,
        base_vel: [0.0; 6],
        q: cfg.default_q(),
        qd: [0.0; NUM_JOINTS],
    });
}

#[test]
fn robot_laid_on_its_back_or_front_comes_to_rest() {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    // Supine: pitched -90 deg about y (body x, the chest's forward axis, points up), so gravity
    // in the base frame is -x. Prone: +90 deg, gravity +x.
    for (name, pitch, gx) in [
        ("supine", -std::f64::consts::FRAC_PI_2, -1.0),
        ("prone", std::f64::consts::FRAC_PI_2, 1.0),
    ] {
        lying(&mut sim, &cfg, pitch);
        for _ in 0..150 {
            // 3 s
            assert!(
                sim.step(&[0.0; NUM_JOINTS]).is_none(),
                "{name}: no divergence"
            );
        }
        let s = sim.state();
        let speed = s
            .base_lin_vel_world
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        assert!(speed < 0.02, "{name}: base still moves at {speed} m/s");
        assert!(
            s.qd.iter().all(|v| v.abs() < 0.05),
            "{name}: joints still move: {:?}",
            s.qd
        );
        assert!(
            s.base_pos[2] < 0.25,
            "{name}: the pelvis rests low ({} m)",
            s.base_pos[2]
        );
        assert!(
            s.head_height < 0.3,
            "{name}: the head is on the ground ({} m)",
            s.head_height
        );
        assert!(
            (s.gravity[0] - gx).abs() < 0.25,
            "{name}: gravity in base frame {:?}",
            s.gravity
        );
    }
}

/// `ActionMode::Current` (HoST's recovery convention): an action moves the targets from where
/// the joints are, so a constant action keeps moving a joint (the target walks with it);
/// `joint_targets` and `action_for` are each other's inverse.
#[test]
fn current_mode_actions_move_the_joints_from_where_they_are() {
    let cfg = SimConfig {
        fixed_base: true,
        action_mode: ahc_sim::ActionMode::Current,
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let knee = 3; // left knee (paper order)
    let start = sim.state().q[knee];
    let mut push = [0.0f32; NUM_JOINTS];
    push[knee] = 0.4; // 0.1 rad per policy step from the current angle
    for _ in 0..10 {
        assert!(sim.step(&push).is_none());
    }
    let moved = sim.state().q[knee] - start;
    // In Default mode this action would hold the knee 0.1 rad past the default; here it walks.
    assert!(moved > 0.4, "the knee moved {moved:.3} rad in 10 steps");
    let q: [f64; NUM_JOINTS] = std::array::from_fn(|i| 0.1 * i as f64);
    let a: [f32; NUM_JOINTS] = std::array::from_fn(|i| 0.5 - 0.05 * i as f32);
    for c in [cfg.clone(), SimConfig::default()] {
        let t = c.joint_targets(&q, &UP, &a);
        let back = c.action_for(&q, &UP, &t);
        assert!(back.iter().zip(&a).all(|(x, y)| (x - y).abs() < 1e-6));
    }
    let t = cfg.joint_targets(&q, &UP, &a);
    assert!((t[2] - (0.2 + 0.25 * 0.4)).abs() < 1e-6);
}

/// Base-frame gravity of an upright pelvis.
const UP: [f64; 3] = [0.0, 0.0, -1.0];

/// `upright_action_scale`: the same action asks for a quarter of the knee bend when the pelvis
/// is upright as when it lies on its back, both in the simulator's step and in
/// `joint_targets` (with its inverse `action_for`), and linearly between inside the band; an
/// upright pelvis over bent legs (sitting, kneeling) keeps the full scale.
#[test]
fn the_upright_action_scale_shrinks_actions_once_the_pelvis_is_upright() {
    let cfg = SimConfig {
        fixed_base: true,
        action_scale: 1.0,
        upright_action_scale: Some(0.25),
        ..SimConfig::default()
    };
    cfg.validate().unwrap();
    let knee = 3; // left knee (paper order)
    let mut push = [0.0f32; NUM_JOINTS];
    push[knee] = 0.4;
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let q0 = sim.state().q;
    for _ in 0..50 {
        assert!(sim.step(&push).is_none());
    }
    let qt = sim.state().q_target[knee];
    assert!(
        (qt - (cfg.default_q()[knee] + 0.1)).abs() < 1e-6,
        "{qt} {:?}",
        sim.state().gravity
    );
    let lying = [1.0, 0.0, 0.0]; // gravity along the pelvis x axis: lying on its back
    let tilted = [0.0, (1.0f64 - 0.7 * 0.7).sqrt(), -0.7]; // uprightness 0.7: mid-band
    let (t_up, t_lying, t_mid) = (
        cfg.joint_targets(&q0, &UP, &push),
        cfg.joint_targets(&q0, &lying, &push),
        cfg.joint_targets(&q0, &tilted, &push),
    );
    assert!((t_up[knee] - (q0[knee] + 0.1)).abs() < 1e-6);
    assert!((t_lying[knee] - (q0[knee] + 0.4)).abs() < 1e-6);
    assert!((t_mid[knee] - (q0[knee] + 0.4 * 0.625)).abs() < 1e-6);
    let back = cfg.action_for(&q0, &tilted, &t_mid);
    assert!((back[knee] - 0.4).abs() < 1e-6);
    // Legs 0.35 rad (RMS) from the default pose: mid leg band, half way back to the full
    // scale; a kneel (knees +1.0, hip pitches -0.8: 0.52 rad RMS) is past the band.
    let d = cfg.default_q();
    let mut q_mid = d;
    for (i, j) in ahc_sim::robot::JOINTS.iter().enumerate().take(12) {
        assert!(!j.name.contains("shoulder") && !j.name.contains("elbow"));
        q_mid[i] += 0.35;
    }
    let mut q_kneel = d;
    for (i, v) in [(3, 1.0), (9, 1.0), (0, -0.8), (6, -0.8)] {
        q_kneel[i] += v;
    }
    assert!((ahc_sim::pd::leg_deviation(&q_mid, &d) - 0.35).abs() < 1e-12);
    let t_legs = cfg.joint_targets(&q_mid, &UP, &push);
    assert!((t_legs[knee] - (d[knee] + 0.4 * 0.625)).abs() < 1e-6);
    let t_kneel = cfg.joint_targets(&q_kneel, &UP, &push);
    assert!((t_kneel[knee] - (d[knee] + 0.4)).abs() < 1e-6);
    // Sitting upright with the legs out (hip pitches -1.5, knees 0.1: 0.54 rad RMS), under a
    // leg band that reads it as standing ([0.6, 1.3]): the upright scale, unless the shin band
    // sees the shins lying flat.
    let mut q_sit = d;
    for (hip, k) in [(0, 3), (6, 9)] {
        (q_sit[hip], q_sit[k]) = (-1.5, 0.1);
    }
    let wide = SimConfig {
        upright_leg_band: [0.6, 1.3],
        ..cfg.clone()
    };
    let t_sit = wide.joint_targets(&q_sit, &UP, &push);
    assert!((t_sit[knee] - (d[knee] + 0.1)).abs() < 1e-6);
    let shins = SimConfig {
        upright_shin_band: Some([0.3, 0.6]),
        ..wide
    };
    shins.validate().unwrap();
    let t_sit = shins.joint_targets(&q_sit, &UP, &push);
    assert!((t_sit[knee] - (d[knee] + 0.4)).abs() < 1e-6);
    let t_up = shins.joint_targets(&d, &UP, &push);
    assert!((t_up[knee] - (d[knee] + 0.1)).abs() < 1e-6);
    let rejects = |bad: SimConfig, field: &str| {
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    };
    rejects(
        SimConfig {
            upright_leg_band: [0.5, 0.2],
            ..cfg.clone()
        },
        "upright_leg_band",
    );
    rejects(
        SimConfig {
            upright_band: [0.9, 0.5],
            ..cfg.clone()
        },
        "upright_band",
    );
    rejects(
        SimConfig {
            upright_shin_band: Some([0.6, 1.2]),
            ..cfg.clone()
        },
        "upright_shin_band",
    );
    rejects(
        SimConfig {
            upright_action_scale: Some(0.0),
            ..cfg
        },
        "upright_action_scale",
    );
}

/// `pd::shin_uprightness` (the posture scale's shin weight, from what the encoders and IMU
/// give) against MuJoCo's own kinematics: the knee-to-ankle direction of each leg in the world,
/// over random poses of the legs and random base orientations; and the postures it is for.
#[test]
fn shin_uprightness_matches_the_models_kinematics() {
    use ahc_sim::pd::shin_uprightness;
    use mujoco_rs::prelude::MjtObjBase;
    use rand::{Rng, SeedableRng};
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let body = |name: &str| {
        sim.model()
            .name_to_id(MjtObjBase::mjOBJ_BODY, name)
            .unwrap_or_else(|| panic!("no body {name}"))
    };
    let legs = [
        (body("left_knee_link"), body("left_ankle_pitch_link")),
        (body("right_knee_link"), body("right_ankle_pitch_link")),
    ];
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let mut q = cfg.default_q();
        for (i, r) in [
            (0, 2.0),
            (1, 0.5),
            (2, 0.8),
            (3, 1.2),
            (6, 2.0),
            (7, 0.5),
            (8, 0.8),
            (9, 1.2),
        ] {
            q[i] += rng.random_range(-r..r);
        }
        q[3] = q[3].max(0.0);
        q[9] = q[9].max(0.0);
        let axis: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
        let quat = quat_from_axis_angle(axis.map(|a| a / n), rng.random_range(-2.0..2.0));
        sim.reset(&ResetState {
            base_pos: [0.0, 0.0, 2.0],
            base_quat: quat,
            base_vel: [0.0; 6],
            q,
            qd: [0.0; NUM_JOINTS],
        });
        let xpos = sim.data().xpos();
        let mut truth = 0.0;
        for (knee, ankle) in legs {
            let d: [f64; 3] = std::array::from_fn(|k| xpos[ankle][k] - xpos[knee][k]);
            let len = d.iter().map(|a| a * a).sum::<f64>().sqrt();
            truth += 0.5 * (-d[2] / len);
        }
        let st = sim.state();
        let ours = shin_uprightness(&st.q, &st.gravity);
        worst = worst.max((ours - truth).abs());
    }
    assert!(
        worst < 1e-3,
        "worst |shin uprightness - MuJoCo's| = {worst}"
    );
    // The postures: standing in the default pose; the deep squat of the standing starts;
    // sitting upright with the legs out in front; kneeling upright.
    let d = cfg.default_q();
    let up = [0.0, 0.0, -1.0];
    let standing = shin_uprightness(&d, &up);
    assert!(
        (standing - (0.312f64 - 0.669).cos()).abs() < 0.01,
        "{standing}"
    );
    let mut sit = d;
    let mut kneel = d;
    for (hip, knee) in [(0, 3), (6, 9)] {
        (sit[hip], sit[knee]) = (-1.5, 0.1);
        (kneel[hip], kneel[knee]) = (0.0, 2.5);
    }
    assert!(shin_uprightness(&sit, &up) < 0.2);
    assert!(shin_uprightness(&kneel, &up) < -0.5);
}

/// `ActionMode::Offset` (HoST's convention as its code runs it): the target is re-based on the
/// joint position every substep, so a constant action is a constant drive `Kp alpha a` (less
/// damping) wherever the joint is, and the joint keeps going where Default mode would hold it.
#[test]
fn offset_mode_actions_are_torques_wherever_the_joint_is() {
    let cfg = SimConfig {
        fixed_base: true,
        action_mode: ahc_sim::ActionMode::Offset,
        torque_speed_limit: false,
        decimation: 1, // one substep per step: the torque of a step is the one at its start
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let elbow = 19; // right elbow (paper order)
    let mut push = [0.0f32; NUM_JOINTS];
    push[elbow] = 0.4; // 0.1 rad at alpha 0.25
    let start = sim.state().q[elbow];
    assert_eq!(sim.state().qd[elbow], 0.0, "at rest after the reset");
    assert!(sim.step(&push).is_none());
    let (kp, _) = cfg.gains.per_joint();
    let (tau, want) = (sim.state().tau[elbow], kp[elbow] * 0.25 * 0.4);
    // The action is an f32: 0.4f32 is 0.4 to 6e-9.
    assert!(
        (tau - want).abs() < 1e-6,
        "tau {tau}, want Kp alpha a = {want}"
    );
    assert!((sim.state().q_target[elbow] - (start + 0.1)).abs() < 1e-7);
    for _ in 0..39 {
        assert!(sim.step(&push).is_none());
    }
    let moved = sim.state().q[elbow] - start;
    // Default mode would hold the elbow 0.1 rad past the default; a torque keeps going.
    assert!(moved > 0.2, "the elbow moved {moved:.3} rad in 0.2 s");
    sim.set_action_scale(0.5).unwrap();
    assert_eq!(sim.action_scale(), 0.5);
    assert!(sim.set_action_scale(0.0).is_err());
    let snap = sim.snapshot();
    sim.set_action_scale(1.0).unwrap();
    sim.restore(&snap).unwrap();
    assert_eq!(
        sim.action_scale(),
        0.5,
        "the snapshot keeps the action scale"
    );
}

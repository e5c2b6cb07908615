//! Sim-side randomization: a model copy with friction, masses and CoM changed behaves as such;
//! the action delay delays the PD target by the set number of substeps.

use std::sync::Arc;

use ahc_sim::physics::{self, PhysicsParams};
use ahc_sim::{Ground, NUM_JOINTS, RobotSim, SimConfig, build_g1};

#[test]
fn physics_params_land_in_the_env_model_only() {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let l = &g1.layout;
    let mut p = PhysicsParams::nominal(l, cfg.foot_friction);
    p.friction = 0.3;
    p.payload = 5.0;
    p.com_offset = [0.03, 0.0, -0.01];
    p.link_mass_scale[l.feet[0]] = 1.2;
    let m = physics::apply(&g1.model, l, &p).unwrap();
    let mut a = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let b = RobotSim::new(&g1, &cfg, [0.0; 3]);
    a.set_model(Arc::new(m));
    let (ma, mb) = (a.model(), b.model());
    assert_eq!(ma.geom_friction()[l.foot_geoms[0]][0], 0.3);
    assert_eq!(ma.geom_friction()[l.ground_geoms[0]][0], 0.3);
    assert_eq!(
        mb.geom_friction()[l.foot_geoms[0]][0],
        cfg.foot_friction,
        "the shared model is untouched"
    );
    let total_a: f64 = ma.body_mass().iter().sum();
    let foot = mb.body_mass()[l.feet[0]];
    // nominal + 5 kg payload + 20 % of one foot's mass
    assert!(
        (total_a - (l.mass + 5.0 + 0.2 * foot)).abs() < 1e-9,
        "{total_a}"
    );
    assert!((ma.body_ipos()[l.pelvis][0] - mb.body_ipos()[l.pelvis][0] - 0.03).abs() < 1e-12);
    // Restitution maps to a damping ratio below critical.
    assert_eq!(physics::damping_ratio(0.0), 1.0);
    let z = physics::damping_ratio(0.3);
    // -ln 0.3 / sqrt(pi^2 + ln^2 0.3) = 1.2040 / 3.3644 = 0.3579
    assert!((z - 0.3579).abs() < 1e-3, "{z}");
    // e = 0.5 would give 0.2155: floored for stability.
    assert_eq!(physics::damping_ratio(0.5), physics::MIN_DAMPING_RATIO);
}

#[test]
fn heavier_robot_presses_harder_on_its_feet() {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut p = PhysicsParams::nominal(&g1.layout, cfg.foot_friction);
    p.payload = 5.0;
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    sim.set_model(Arc::new(physics::apply(&g1.model, &g1.layout, &p).unwrap()));
    let reset = sim.reset_state().clone();
    sim.reset(&reset);
    let mut sum = 0.0;
    for step in 0..25 {
        sim.step(&[0.0; NUM_JOINTS]);
        if step >= 10 {
            sum += sim.state().feet_force[0][2] + sim.state().feet_force[1][2];
        }
    }
    let mean = sum / 15.0;
    let weight = (g1.layout.mass + 5.0) * 9.81;
    assert!(
        (mean / weight - 1.0).abs() < 0.05,
        "{mean:.1} N vs {weight:.1} N"
    );
}

#[test]
fn action_delay_delays_the_target_by_whole_substeps() {
    // decimation 4: a delay of 6 substeps reaches into the step before last.
    let cfg = SimConfig {
        fixed_base: true,
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let mut sim = RobotSim::new(&g1, &cfg, [0.0; 3]);
    sim.set_delay_substeps(6).unwrap();
    let q0 = cfg.default_q();
    let a = [0.1; NUM_JOINTS];
    let b = [0.2; NUM_JOINTS];
    // Step 1 commands a: substeps 0..3 need targets from 6..3 substeps ago: before step 1,
    // i.e. the reset pose; the last substep uses what was commanded 1.5 steps ago (still q0).
    sim.step_targets(&a);
    assert_eq!(sim.state().q_target, q0);
    // Step 2 commands b: substep 3 (delay 6 -> 3 substeps before this step) uses a.
    sim.step_targets(&b);
    assert_eq!(sim.state().q_target, a);
    // Step 3: substep 3 is 3 substeps into ... uses the target of step 2, b.
    sim.step_targets(&b);
    assert_eq!(sim.state().q_target, b);
    let err = sim.set_delay_substeps(29).unwrap_err().to_string();
    assert!(err.contains("29") && err.contains("28"), "{err}");
}

/// A robot dropped `drop` m above its standing reset, the PD holding the default pose, for
/// `steps` policy steps: its state after each step.
fn drop_trial(sim: &mut RobotSim, drop: f64, steps: usize) -> Vec<ahc_sim::RobotState> {
    let mut reset = sim.reset_state().clone();
    reset.base_pos[2] += drop;
    sim.reset(&reset);
    (0..steps)
        .map(|_| {
            sim.step(&[0.0; NUM_JOINTS]);
            sim.state().clone()
        })
        .collect()
}

#[test]
fn restitution_over_a_zero_threshold_is_the_damping_ratio_on_every_ground_contact() {
    // The sim's per-contact restitution (stiffness at the episode's damping ratio on the rows
    // MuJoCo made) must move the robot exactly as a model whose geoms carry that ratio.
    let cfg = SimConfig {
        bounce_threshold: 0.0,
        ..SimConfig::default()
    };
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let e = 0.3;
    let zeta = physics::damping_ratio(e);
    let mut by_model = RobotSim::new(&g1, &cfg, [0.0; 3]);
    let mut m = (*g1.model).clone();
    for s in m.geom_solref_mut() {
        s[1] = zeta;
    }
    by_model.set_model(Arc::new(m));
    let mut by_contacts = RobotSim::new(&g1, &cfg, [0.0; 3]);
    by_contacts.set_restitution(e).unwrap();
    let a = drop_trial(&mut by_model, 0.2, 40);
    let b = drop_trial(&mut by_contacts, 0.2, 40);
    let nominal = drop_trial(&mut RobotSim::new(&g1, &cfg, [0.0; 3]), 0.2, 40);
    let dz = |x: &[ahc_sim::RobotState], y: &[ahc_sim::RobotState]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p.base_pos[2] - q.base_pos[2]).abs())
            .fold(0.0, f64::max)
    };
    assert!(
        dz(&a, &b) < 1e-6,
        "the contacts' restitution and the model's damping ratio differ by {} m",
        dz(&a, &b)
    );
    assert!(
        dz(&a, &nominal) > 1e-3,
        "restitution 0.3 moves the base like the nominal contact (within {} m)",
        dz(&a, &nominal)
    );
    assert!(by_contacts.set_restitution(1.5).is_err());
}

#[test]
fn restitution_acts_on_impacts_above_the_bounce_threshold_only() {
    let cfg = SimConfig::default();
    assert_eq!(
        cfg.bounce_threshold, 0.5,
        "legged_gym's PhysX bounce threshold"
    );
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let bouncy = || {
        let mut s = RobotSim::new(&g1, &cfg, [0.0; 3]);
        s.set_restitution(1.0).unwrap();
        s
    };
    // Standing (the first 0.8 s: on the default pose's PD alone the robot topples at about
    // 1.4 s): every contact slower than the threshold, so the trial is the nominal one to the
    // last bit.
    let stand = drop_trial(&mut bouncy(), 0.0, 40);
    let stand_nominal = drop_trial(&mut RobotSim::new(&g1, &cfg, [0.0; 3]), 0.0, 40);
    assert_eq!(
        stand.last().unwrap().base_pos,
        stand_nominal.last().unwrap().base_pos,
        "a standing robot feels the restitution"
    );
    let every = SimConfig {
        bounce_threshold: 0.0,
        ..cfg.clone()
    };
    let mut all_contacts = RobotSim::new(&g1, &every, [0.0; 3]);
    all_contacts.set_restitution(1.0).unwrap();
    assert_ne!(
        drop_trial(&mut all_contacts, 0.0, 40)
            .last()
            .unwrap()
            .base_pos,
        stand_nominal.last().unwrap().base_pos,
        "with no threshold the standing robot's contacts are underdamped"
    );
    // A drop of 0.3 m lands at about 2.4 m/s: on the bouncy contact the soles leave the ground
    // again within the next policy step (a bounce); on the nominal one they stay on it.
    let on_ground = |s: &ahc_sim::RobotState| s.feet_force[0][2] + s.feet_force[1][2] > 1.0;
    let after_landing = |t: &[ahc_sim::RobotState]| {
        let land = t.iter().position(on_ground).expect("the drop lands");
        on_ground(&t[land + 1])
    };
    assert!(
        !after_landing(&drop_trial(&mut bouncy(), 0.3, 20)),
        "restitution 1: the soles stay on the ground after landing"
    );
    assert!(
        after_landing(&drop_trial(
            &mut RobotSim::new(&g1, &cfg, [0.0; 3]),
            0.3,
            20
        )),
        "nominal contact: the soles bounce off"
    );
}

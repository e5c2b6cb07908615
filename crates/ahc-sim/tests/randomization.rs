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

//! Both tasks end to end on the real simulator (issue 3): random-action rollouts give finite,
//! well-shaped outputs with resets and fresh histories; the recovery start lies supine or prone
//! and is limp for its unactuated period; randomization stays in range; bad configs are named.

use ahc_env::obs::{PRIVILEGED_DIM, PROPRIO_DIM};
use ahc_env::{EnvConfig, TaskKind, VecEnv};
use ahc_sim::ResetState;
use ahc_sim::rng::stream;
use rand::Rng;

fn rollout(cfg: EnvConfig, envs: usize, steps: usize) -> (VecEnv, usize) {
    let mut env = VecEnv::new(cfg, envs, 2, 7).unwrap();
    let mut rng = stream(7, 0, "test-actions");
    let mut resets = 0;
    let h = env.history_len();
    for _ in 0..steps {
        let actions: Vec<f32> = (0..envs * 20)
            .map(|_| rng.random_range(-1.0f32..=1.0))
            .collect();
        env.step(&actions).unwrap();
        assert_eq!(env.obs.len(), envs * PROPRIO_DIM);
        assert_eq!(env.history.len(), envs * h * PROPRIO_DIM);
        assert_eq!(env.privileged.len(), envs * PRIVILEGED_DIM);
        assert_eq!(env.rewards.len(), envs * env.num_groups());
        assert!(
            env.obs
                .iter()
                .chain(&env.privileged)
                .chain(&env.rewards)
                .all(|v| v.is_finite())
        );
        for i in 0..envs {
            let hist = &env.history[i * h * PROPRIO_DIM..(i + 1) * h * PROPRIO_DIM];
            let obs = &env.obs[i * PROPRIO_DIM..(i + 1) * PROPRIO_DIM];
            assert_eq!(
                &hist[(h - 1) * PROPRIO_DIM..],
                obs,
                "the newest history entry is the observation"
            );
            if env.terminated[i] || env.truncated[i] {
                resets += 1;
                assert!(
                    !(env.terminated[i] && env.truncated[i]),
                    "terminated and truncated are exclusive"
                );
                // A reset env's history holds only its first observation.
                for k in 0..h {
                    assert_eq!(
                        &hist[k * PROPRIO_DIM..(k + 1) * PROPRIO_DIM],
                        obs,
                        "env {i} history slot {k} after reset"
                    );
                }
            }
        }
    }
    (env, resets)
}

#[test]
fn walk_random_actions_1000_steps() {
    let (mut env, resets) = rollout(EnvConfig::walk(), 6, 1000);
    assert_eq!(env.num_groups(), 1);
    // Random actions cannot keep the robot up: every env falls more than once in 20 s.
    assert!(resets >= 12, "{resets} resets");
    let st = env.drain_episodes();
    assert_eq!(st.count, resets);
    assert!(st.failures > 0 && st.divergences == 0, "{st:?}");
    assert!(st.term_means.values().all(|v| v.is_finite()));
}

#[test]
fn recover_random_actions_1000_steps() {
    let (mut env, resets) = rollout(EnvConfig::recover(), 6, 1000);
    assert_eq!(
        env.group_names(),
        ["task", "style", "regularization", "post_task"]
    );
    // 1000 steps = 20 s: every env times out at 10 s at least once.
    assert!(resets >= 6, "{resets} resets");
    let st = env.drain_episodes();
    assert!(st.time_outs > 0, "{st:?}");
}

#[test]
fn recovery_starts_supine_or_prone_and_limp() {
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    let mut env = VecEnv::new(cfg, 16, 1, 3).unwrap();
    let mut supine = 0;
    for s in env.slots() {
        let g = s.sim.state().gravity;
        // Supine: gravity along -x of the base frame; prone: +x (whatever the yaw).
        assert!(
            (g[0].abs() - 1.0).abs() < 1e-9 && g[1].abs() < 1e-9,
            "{g:?}"
        );
        supine += usize::from(g[0] < 0.0);
    }
    assert!(
        (2..=14).contains(&supine),
        "both postures drawn: {supine} supine of 16"
    );
    let unactuated = (0.6f64 / 0.02).round() as usize; // 0.6 s at 50 Hz = 30 steps
    let actions = vec![0.5f32; 16 * 20];
    for step in 0..unactuated + 2 {
        env.step(&actions).unwrap();
        let any_torque = env
            .slots()
            .iter()
            .any(|s| s.sim.state().tau.iter().any(|t| *t != 0.0));
        if step + 1 < unactuated {
            assert!(
                !any_torque,
                "no torque during the unactuated period (step {step})"
            );
        }
        if step >= unactuated {
            assert!(any_torque, "torque once actuated (step {step})");
        }
    }
}

#[test]
fn the_recovery_statistics_split_the_fallen_starts_by_orientation() {
    // `EpisodeStats::prone_starts` and the recovered shares per orientation count each fallen
    // start as it lay at its reset (supine: gravity along the base's -x), and leave the
    // standing starts out; an orientation none of the episodes had reads None.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.standing_start_share = 0.25;
    cfg.recover.episode_length = 0.4; // 20 steps
    cfg.recover.unactuated = 0.2;
    let n = 32;
    for prone_share in [0.5, 1.0, 0.0] {
        cfg.recover.prone_share = prone_share;
        let mut env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
        let g: Vec<[f64; 3]> = env.slots().iter().map(|s| s.sim.state().gravity).collect();
        let standing = g.iter().filter(|g| -g[2] > 0.99).count();
        let prone = g.iter().filter(|g| g[0] > 0.99).count();
        assert_eq!(
            standing + prone + g.iter().filter(|g| g[0] < -0.99).count(),
            n
        );
        for _ in 0..20 {
            env.step(&vec![0.0f32; n * 20]).unwrap();
        }
        let st = env.drain_episodes();
        assert_eq!((st.standing_starts, st.count), (standing, n - standing));
        assert_eq!(st.prone_starts, prone, "prone_share {prone_share}");
        // Nobody stands up in 0.2 s of actuation: 0 where an orientation was drawn.
        let share = |k: usize| (k > 0).then_some(0.0);
        assert_eq!(st.prone_recovered_share, share(prone), "{prone_share}");
        assert_eq!(
            st.supine_recovered_share,
            share(n - standing - prone),
            "{prone_share}"
        );
        if prone_share == 0.5 {
            assert!(prone > 2 && n - standing - prone > 2, "both drawn: {prone}");
        }
    }
}

#[test]
fn randomization_stays_in_range_for_many_seeds() {
    let cfg = EnvConfig::walk();
    let g1 = ahc_sim::build_g1(&cfg.sim, ahc_sim::Ground::Plane).unwrap();
    let r = &cfg.randomization;
    let within = |x: f64, u: &ahc_env::randomization::Uniform| x >= u.range[0] && x <= u.range[1];
    for seed in 0..200 {
        let mut rng = stream(seed, 0, "randomization");
        let e = r.sample(&mut rng, &g1.layout, 0.6, cfg.sim.dt, 1.0);
        assert!(
            within(e.physics.friction, &r.friction)
                && within(e.physics.restitution, &r.restitution)
        );
        assert!(within(e.physics.payload, &r.payload));
        assert!(
            e.physics
                .com_offset
                .iter()
                .all(|c| within(*c, &r.com_offset))
        );
        assert!(
            e.physics.link_mass_scale[1..]
                .iter()
                .all(|s| within(*s, &r.link_mass))
        );
        for i in 0..20 {
            assert!(within(e.kp_scale[i], &r.kp) && within(e.kd_scale[i], &r.kd));
            assert!(
                within(e.strength[i], &r.motor_strength)
                    && within(e.offset[i], &r.actuation_offset)
            );
            assert!(
                within(e.init_scale[i], &r.init_joint_scale)
                    && within(e.init_offset[i], &r.init_joint_offset)
            );
        }
        // 0-100 ms at dt 5 ms: 0..=20 substeps.
        assert!(e.delay_substeps <= 20);
    }
}

#[test]
fn a_fixed_delay_lands_in_the_simulator() {
    let mut cfg = EnvConfig::walk();
    cfg.randomization.action_delay_ms.range = [40.0, 40.0];
    let env = VecEnv::new(cfg, 2, 1, 0).unwrap();
    // 40 ms / 5 ms = 8 substeps.
    assert!(
        env.slots()
            .iter()
            .all(|s| s.randomization.as_ref().unwrap().delay_substeps == 8)
    );
}

#[test]
fn config_errors_name_the_problem() {
    let mut cfg = EnvConfig::walk();
    cfg.walk.scales.insert("track_lin_velocity".into(), 1.0);
    let err = VecEnv::new(cfg, 1, 1, 0).err().unwrap().to_string();
    assert!(
        err.contains("track_lin_velocity")
            && err.contains("walk.scales")
            && err.contains("track_lin_vel"),
        "{err}"
    );

    let mut cfg = EnvConfig::walk();
    cfg.randomization.friction.range = [0.5, 0.1];
    let err = VecEnv::new(cfg, 1, 1, 0).err().unwrap().to_string();
    assert!(err.contains("randomization.friction.range"), "{err}");

    let mut cfg = EnvConfig::walk();
    cfg.randomization.kp.range = [-1.0, 1.0];
    assert!(
        cfg.validate()
            .unwrap_err()
            .to_string()
            .contains("randomization.kp.range")
    );

    let err = toml::from_str::<EnvConfig>("history_len = \"ten\"")
        .unwrap_err()
        .to_string();
    assert!(err.contains("history_len"), "{err}");
    let err = toml::from_str::<EnvConfig>("[walk]\nepisode_lenght = 3.0")
        .unwrap_err()
        .to_string();
    assert!(err.contains("episode_lenght"), "{err}");
}

#[test]
fn same_seed_same_rollout_any_thread_count() {
    let run = |threads: usize| {
        let mut env = VecEnv::new(EnvConfig::walk(), 4, threads, 11).unwrap();
        let mut rng = stream(11, 0, "actions");
        for _ in 0..60 {
            let a: Vec<f32> = (0..80).map(|_| rng.random_range(-1.0f32..=1.0)).collect();
            env.step(&a).unwrap();
        }
        (env.obs.clone(), env.rewards.clone())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn task_kinds_select_their_presets() {
    assert_eq!(
        EnvConfig::for_task(TaskKind::Recover).episode_length(),
        10.0
    );
    assert_eq!(EnvConfig::for_task(TaskKind::Walk).episode_length(), 20.0);
}

#[test]
fn force_curriculum_lifts_only_rising_robots_and_decays() {
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.unactuated = 0.0;
    let env = VecEnv::new(cfg.clone(), 2, 1, 0).unwrap();
    let mass: f64 = env.slots()[0].sim.model().body_mass().iter().sum();
    // 60 % of the weight: 0.6 * 33.34 kg * 9.81 m/s^2 = 196 N.
    assert!((env.lift_force() - 0.6 * mass * 9.81).abs() < 1e-9);
    let mut env = VecEnv::new(cfg.clone(), 2, 1, 0).unwrap();
    env.step(&[0.0; 40]).unwrap();
    let pelvis = 1;
    for s in env.slots() {
        // Lying (uprightness ~0 < 0.5): no lift.
        assert_eq!(s.sim.data().xfrc_applied()[pelvis][2], 0.0);
    }
    // Always lift, short episodes, and a head-height threshold every reset passes: each round of
    // resets lowers the force by 20 N.
    cfg.recover.force_curriculum.min_uprightness = -2.0;
    cfg.recover.force_curriculum.head_height = -10.0;
    cfg.recover.episode_length = 0.1;
    let mut env = VecEnv::new(cfg, 2, 1, 0).unwrap();
    let f0 = env.lift_force();
    env.step(&[0.0; 40]).unwrap();
    assert_eq!(env.slots()[0].sim.data().xfrc_applied()[pelvis][2], f0);
    for _ in 0..4 {
        env.step(&[0.0; 40]).unwrap();
    }
    assert!(
        env.truncated.iter().all(|t| *t),
        "0.1 s = 5 steps: time-out"
    );
    assert!(
        (env.lift_force() - (f0 - 20.0)).abs() < 1e-9,
        "{} vs {}",
        env.lift_force(),
        f0 - 20.0
    );
    let st = env.drain_episodes();
    assert_eq!((st.count, st.unassisted), (2, 0), "both ran with the force");
    assert_eq!(st.unassisted_stood_share, None);

    // Forces are per env (HoST): a restored state with one env at zero lifts only the other;
    // a file from before per-env forces (one scalar) gives every env that force.
    let mut state = env.curriculum_state();
    assert_eq!(state.lift_forces.len(), 2);
    state.lift_forces = vec![f0, 0.0];
    env.restore_curriculum(state).unwrap();
    assert!((env.lift_force() - f0 / 2.0).abs() < 1e-9);
    env.step(&[0.0; 40]).unwrap();
    assert_eq!(env.slots()[0].sim.data().xfrc_applied()[pelvis][2], f0);
    assert_eq!(env.slots()[1].sim.data().xfrc_applied()[pelvis][2], 0.0);
    for _ in 0..4 {
        env.step(&[0.0; 40]).unwrap();
    }
    let st = env.drain_episodes();
    assert_eq!((st.count, st.unassisted), (2, 1), "env 1 ran at 0 N");
    assert_eq!(
        st.unassisted_stood_share,
        Some(0.0),
        "lying, 0.1 s: not stood"
    );
    let old: ahc_env::vec_env::CurriculumState =
        toml::from_str("randomization_level = 0.0\nlift_force = 55.0").unwrap();
    env.restore_curriculum(old).unwrap();
    assert!(env.slots().iter().all(|s| s.lift_force == 55.0));
}

#[test]
fn pushes_kick_the_base() {
    let mut base = EnvConfig::walk();
    base.randomization = ahc_env::randomization::RandomizationConfig::off();
    base.obs_noise.enabled = false;
    let mut pushed = base.clone();
    pushed.randomization.push.enabled = true;
    pushed.randomization.push.interval = 0.02;
    pushed.randomization.push.max_speed = 1.0;
    let speed = |cfg: EnvConfig| {
        let mut env = VecEnv::new(cfg, 1, 1, 5).unwrap();
        env.step(&[0.0; 20]).unwrap();
        let v = env.slots()[0].sim.state().base_lin_vel_world;
        (v[0] * v[0] + v[1] * v[1]).sqrt()
    };
    let (calm, kicked) = (speed(base), speed(pushed));
    assert!(
        calm < 0.05 && kicked > 0.05,
        "calm {calm} m/s, pushed {kicked} m/s"
    );
}

#[test]
fn grid_scene_places_envs_on_the_terrain_and_moves_levels() {
    let mut cfg = EnvConfig::walk();
    cfg.scene = ahc_env::SceneKind::Grid;
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.walk.episode_length = 0.2;
    let mut env = VecEnv::new(cfg, 4, 2, 9).unwrap();
    for s in env.slots() {
        let start = s.sim.reset_state().base_pos;
        assert!(
            (start[2] - s.origin[2] - 0.76).abs() < 1e-9,
            "standing 0.76 m above its patch origin"
        );
    }
    let before: Vec<[f64; 3]> = env.slots().iter().map(|s| s.origin).collect();
    for _ in 0..10 {
        env.step(&[0.0; 80]).unwrap();
    }
    // After two 0.2 s episodes the robots covered well under half their commanded distance or
    // stood still: the curriculum moved them (down, or to a random level past the top).
    let after: Vec<[f64; 3]> = env.slots().iter().map(|s| s.origin).collect();
    assert!(env.mean_level().is_some());
    assert_ne!(before, after, "origins moved with the curriculum");
}

#[test]
fn a_perturbation_pushes_its_body_on_top_of_the_lift() {
    // The viewer's mouse drag (`Slot::perturbation`): a wrench on the pelvis moves the robot,
    // and the force curriculum's lift still applies beside it.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.min_uprightness = -2.0;
    cfg.recover.unactuated = 0.0;
    let mut plain = VecEnv::new(cfg.clone(), 1, 1, 0).unwrap();
    let mut pushed = VecEnv::new(cfg, 1, 1, 0).unwrap();
    let pelvis = 1;
    let nbody = pushed.slots()[0].sim.data().xfrc_applied().len();
    let mut wrench = vec![[0.0; 6]; nbody];
    wrench[pelvis] = [300.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    pushed.slot_mut(0).unwrap().perturbation = wrench;
    for _ in 0..5 {
        plain.step(&[0.0; 20]).unwrap();
        pushed.step(&[0.0; 20]).unwrap();
    }
    let lift = pushed.lift_force();
    assert_eq!(
        pushed.slots()[0].sim.data().xfrc_applied()[pelvis],
        [300.0, 0.0, lift, 0.0, 0.0, 0.0]
    );
    let vx = |e: &VecEnv| e.slots()[0].sim.state().base_lin_vel_world[0];
    assert!(
        vx(&pushed) > vx(&plain) + 0.5,
        "pushed {} vs {} m/s",
        vx(&pushed),
        vx(&plain)
    );
}

#[test]
fn a_fall_after_standing_ends_the_episode_only_when_asked() {
    // `recover.terminate_fall_after_standing`: a robot whose head has been up at 1 m and whose
    // base then drops below 0.5 m has failed (the evaluation's rule); lying from the start has
    // not (its head never reached 1 m), and without the flag neither ends the episode.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.unactuated = 0.0;
    let run = |terminate: bool, stand_first: bool| -> (bool, usize) {
        let mut cfg = cfg.clone();
        cfg.recover.terminate_fall_after_standing = terminate;
        let mut env = VecEnv::new(cfg, 1, 1, 0).unwrap();
        let q = env.slots()[0].sim.reset_state().q;
        if stand_first {
            env.place(0, &ResetState::standing([0.0, 0.0, 0.0], 0.76, q))
                .unwrap();
        }
        env.step(&[0.0; 20]).unwrap();
        assert!(!env.terminated[0]);
        assert_eq!(env.head_heights()[0] >= 1.0, stand_first, "head up or not");
        // Down: the base at 0.3 m, lying on its back.
        let mut lying = ResetState::standing([0.0, 0.0, 0.0], 0.3, q);
        lying.base_quat = [0.7071068, 0.0, -0.7071068, 0.0];
        env.place(0, &lying).unwrap();
        env.step(&[0.0; 20]).unwrap();
        let st = env.drain_episodes();
        let fell = st.failures_by_reason.get("fell_after_standing").copied();
        (env.terminated[0], fell.unwrap_or(0))
    };
    assert_eq!(run(true, true), (true, 1), "stood, then fell: failure");
    // Without the termination, the project term `post_fall_after_standing` pays its scale on
    // the step of each fall from standing, and the rule re-arms when the head is up again.
    let mut cfg = cfg.clone();
    cfg.recover
        .scales
        .insert("post_fall_after_standing".into(), -250.0);
    let mut env = VecEnv::new(cfg, 1, 1, 0).unwrap();
    let k = env
        .terms()
        .iter()
        .position(|(name, ..)| *name == "post_fall_after_standing")
        .unwrap();
    let q = env.slots()[0].sim.reset_state().q;
    let mut lying = ResetState::standing([0.0, 0.0, 0.0], 0.3, q);
    lying.base_quat = [0.7071068, 0.0, -0.7071068, 0.0];
    let mut paid = Vec::new();
    for _ in 0..2 {
        env.place(0, &ResetState::standing([0.0, 0.0, 0.0], 0.76, q))
            .unwrap();
        env.step(&[0.0; 20]).unwrap();
        paid.push(env.slots()[0].term_values[k]);
        env.place(0, &lying).unwrap();
        env.step(&[0.0; 20]).unwrap();
        paid.push(env.slots()[0].term_values[k]);
        env.step(&[0.0; 20]).unwrap();
        paid.push(env.slots()[0].term_values[k]);
    }
    // -250 x the policy step (0.02 s) on each fall, nothing while up or still lying.
    assert_eq!(paid, [0.0, -5.0, 0.0, 0.0, -5.0, 0.0]);
    assert!(!env.terminated[0]);
    assert_eq!(run(true, false), (false, 0), "never stood: goes on");
    assert_eq!(run(false, true), (false, 0), "off: goes on");
    let mut bad = EnvConfig::recover();
    bad.recover.fall_base_height = 1.5;
    let e = VecEnv::new(bad, 1, 1, 0).err().unwrap().to_string();
    assert!(e.contains("recover.fall_base_height"), "{e}");
}

/// Three recovery episodes of 0.1 s (5 steps) under `rule`, from forces set 40 N below the
/// start and action scales (0.99, 0.26, 0.9): env 0 up, down, up again (one fall, head up at
/// the end); env 1 held up throughout (recovered); env 2 left lying (never stood). Returns the
/// env after the time-out and the initial force [N].
fn three_force_episodes(rule: ahc_env::config::ForceRule) -> (VecEnv, f64) {
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.unactuated = 0.0;
    cfg.recover.episode_length = 0.1;
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.rule = rule;
    // HoST's action bound moves with the force: 0.02 per change, within [0.25, 1].
    cfg.sim.action_scale = 1.0;
    cfg.recover.force_curriculum.action_scale_step = 0.02;
    let mut env = VecEnv::new(cfg, 3, 1, 0).unwrap();
    let f0 = env.lift_force();
    assert_eq!(
        env.action_scales(),
        vec![1.0; 3],
        "the bound starts at sim.action_scale"
    );
    let mut state = env.curriculum_state();
    state.lift_forces = vec![f0 - 40.0, f0 - 40.0, f0 - 40.0];
    state.action_scales = vec![0.99, 0.26, 0.9];
    let mut short = state.clone();
    short.action_scales.pop();
    let err = env.restore_curriculum(short).unwrap_err().to_string();
    assert!(err.contains("action_scales has 2 values"), "{err}");
    env.restore_curriculum(state).unwrap();
    let q = env.slots()[0].sim.reset_state().q;
    let standing = ResetState::standing([0.0, 0.0, 0.0], 0.76, q);
    let mut lying = ResetState::standing([0.0, 0.0, 0.0], 0.3, q);
    lying.base_quat = [0.7071068, 0.0, -0.7071068, 0.0];
    for k in 0..5 {
        match k {
            0 | 2 | 4 => env.place(0, &standing).unwrap(),
            _ => env.place(0, &lying).unwrap(),
        }
        env.place(1, &standing).unwrap();
        env.place(2, &lying).unwrap();
        env.step(&[0.0; 60]).unwrap();
    }
    assert!(env.truncated.iter().all(|t| *t), "time-out after 5 steps");
    (env, f0)
}

#[test]
fn the_recovered_force_rule_follows_each_envs_own_episodes() {
    // `ForceRule::Recovered`: an env whose episode fell from standing gets `step` more force
    // (up to the initial force), one that recovered gets `step` less, one that never stood
    // keeps its force; and the episode statistics count the falls and the recoveries.
    let (mut env, f0) = three_force_episodes(ahc_env::config::ForceRule::Recovered);
    let forces = env.curriculum_state().lift_forces;
    assert!(
        (forces[0] - (f0 - 20.0)).abs() < 1e-9,
        "fell: +20 N, {forces:?}"
    );
    assert!(
        (forces[1] - (f0 - 60.0)).abs() < 1e-9,
        "recovered: -20 N, {forces:?}"
    );
    assert!(
        (forces[2] - (f0 - 40.0)).abs() < 1e-9,
        "never stood: kept, {forces:?}"
    );
    let scales = env.action_scales();
    let want = [1.0, 0.25, 0.9]; // fell: capped at the start; recovered: floored at the min
    assert!(
        scales.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{scales:?}"
    );
    let mean = env.curriculum_state().action_scale.unwrap();
    assert!((mean - 2.15 / 3.0).abs() < 1e-12, "{mean}");
    let st = env.drain_episodes();
    assert_eq!(st.count, 3);
    assert!((st.recovered_share - 1.0 / 3.0).abs() < 1e-12, "{st:?}");
    assert!(
        (st.mean_falls_after_standing - 2.0 / 3.0).abs() < 1e-12,
        "{st:?}"
    );
    assert!(
        (st.stood_share - 2.0 / 3.0).abs() < 1e-12,
        "env 0 stood at the end too"
    );
}

#[test]
fn the_reached_force_rule_helps_as_needed() {
    // `ForceRule::Reached`: an env whose episode stood at some point gets `step` less force,
    // fall or not; one that never stood gets `step` more, up to the initial force.
    let (env, f0) = three_force_episodes(ahc_env::config::ForceRule::Reached);
    let forces = env.curriculum_state().lift_forces;
    let want = [f0 - 60.0, f0 - 60.0, f0 - 20.0];
    assert!(
        forces.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9),
        "stood: -20 N, stood: -20 N, never stood: +20 N; {forces:?} vs {want:?}"
    );
    let scales = env.action_scales();
    let want = [0.97, 0.25, 0.92]; // the bound with the force; floored at the min
    assert!(
        scales.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{scales:?}"
    );
}

#[test]
fn a_supine_only_lift_acts_on_and_is_judged_by_the_supine_starts_alone() {
    // `force_curriculum.supine_only`: the lift acts on the fallen starts that lie supine, and
    // the force rule moves only the forces of envs whose episode lay supine.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.random_initial_episode_length = false; // every first episode judged
    cfg.recover.episode_length = 0.2; // 10 steps
    cfg.recover.unactuated = 0.1;
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.rule = ahc_env::config::ForceRule::Reached;
    cfg.recover.force_curriculum.min_uprightness = -2.0; // lift whatever the posture
    cfg.recover.force_curriculum.supine_only = true;
    let n = 32;
    let mut env = VecEnv::new(cfg, n, 1, 4).unwrap();
    let f0 = env.lift_force();
    let mut state = env.curriculum_state();
    state.lift_forces = vec![f0 / 2.0; n];
    env.restore_curriculum(state).unwrap();
    let supine: Vec<bool> = env
        .slots()
        .iter()
        .map(|s| s.sim.state().gravity[0] < -0.99)
        .collect();
    let k = supine.iter().filter(|s| **s).count();
    assert!(
        (4..=28).contains(&k),
        "both postures drawn: {k} supine of {n}"
    );
    env.step(&vec![0.0f32; n * 20]).unwrap();
    for (s, &sup) in env.slots().iter().zip(&supine) {
        let lifted = s.sim.data().xfrc_applied().iter().any(|w| w[2] != 0.0);
        assert_eq!(lifted, sup, "only the supine starts are lifted");
    }
    for _ in 1..10 {
        env.step(&vec![0.0f32; n * 20]).unwrap();
    }
    assert_eq!(env.drain_episodes().count, n, "all timed out");
    // Nobody stood: each supine episode raises its env's force by `step`, prone ones keep it.
    let forces = env.curriculum_state().lift_forces;
    for (f, &sup) in forces.iter().zip(&supine) {
        let want = f0 / 2.0 + if sup { 20.0 } else { 0.0 };
        assert!(
            (f - want).abs() < 1e-9,
            "supine {sup}: {f} N, want {want} N"
        );
    }
}

#[test]
fn the_clip_starts_draw_their_own_prone_share() {
    // `recover.clip_prone_share`: the clip starts lie prone at their own share, the fallen
    // starts at `prone_share`; unset, the clip starts follow `prone_share` too.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.prone_share = 1.0;
    cfg.recover.clip_start_share = 0.5;
    cfg.recover.clip_start_phase = [0.0, 0.0]; // lying, as the fallen starts do
    let n = 32;
    let supine = |cfg: &EnvConfig| {
        let env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
        let g: Vec<[f64; 3]> = env.slots().iter().map(|s| s.sim.state().gravity).collect();
        assert!(
            g.iter().all(|g| g[0].abs() > 0.9),
            "every start lies face up or down: {g:?}"
        );
        g.iter().filter(|g| g[0] < -0.9).count()
    };
    assert_eq!(supine(&cfg), 0, "unset: the clips follow prone_share 1");
    cfg.recover.clip_prone_share = Some(0.0);
    let k = supine(&cfg);
    assert!(
        (4..=28).contains(&k),
        "about half (the clip starts) supine: {k} of {n}"
    );
    cfg.recover.clip_prone_share = Some(1.5);
    let err = VecEnv::new(cfg, n, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.clip_prone_share"), "{err}");
}

#[test]
fn standing_starts_are_actuated_unassisted_and_kept_out_of_the_recovery_statistics() {
    // `recover.standing_start_share`: that share of the episodes starts upright in the default
    // pose, actuated from the first step and without the lift; the rest start fallen and limp.
    // Standing starts move no curriculum and are reported apart from the recovery statistics.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.standing_start_share = 0.5;
    cfg.recover.episode_length = 0.8; // 40 steps; fallen starts are limp for the first 30
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.rule = ahc_env::config::ForceRule::Recovered;
    cfg.recover.force_curriculum.min_uprightness = -2.0; // lift whatever the posture
    let n = 32;
    let mut env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    let f0 = env.lift_force();
    let up: Vec<bool> = env
        .slots()
        .iter()
        .map(|s| -s.sim.state().gravity[2] > 0.99)
        .collect();
    let standing = up.iter().filter(|u| **u).count();
    assert!(
        (6..=26).contains(&standing),
        "about half start standing: {standing} of {n}"
    );
    for (s, &u) in env.slots().iter().zip(&up) {
        let g = s.sim.state().gravity;
        assert!(
            u || (g[0].abs() - 1.0).abs() < 1e-9,
            "fallen otherwise: {g:?}"
        );
    }
    env.step(&vec![0.0f32; n * 20]).unwrap();
    for (s, &u) in env.slots().iter().zip(&up) {
        let torque = s.sim.state().tau.iter().any(|t| *t != 0.0);
        assert_eq!(torque, u, "standing starts are actuated, fallen ones limp");
        let lifted = s.sim.data().xfrc_applied().iter().any(|w| w[2] != 0.0);
        assert_eq!(lifted, !u, "only fallen starts get the lift");
    }
    for _ in 1..40 {
        env.step(&vec![0.0f32; n * 20]).unwrap();
    }
    let st = env.drain_episodes();
    assert_eq!(st.standing_starts, standing);
    assert_eq!(
        st.count,
        n - standing,
        "the statistics hold the fallen starts only"
    );
    assert_eq!(st.stood_share, 0.0, "no fallen start got up in 0.8 s");
    assert_eq!(
        st.standing_start_kept_share,
        Some(1.0),
        "the PD holds the default pose for 0.8 s"
    );
    let up = st.standing_start_seconds_up.unwrap();
    assert!((up - 0.8).abs() < 1e-9, "up the whole episode: {up} s");
    // No fallen start recovered or fell from standing, and the standing ones count for
    // nothing: every force is where it started.
    let forces = env.curriculum_state().lift_forces;
    assert!(
        forces.iter().all(|f| (f - f0).abs() < 1e-9),
        "{f0}: {forces:?}"
    );
    cfg.recover.standing_start_share = 1.5;
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.standing_start_share"), "{err}");
}

#[test]
fn crouched_standing_starts_keep_the_feet_on_the_ground_and_the_pelvis_upright() {
    // `recover.standing_start_crouch`: standing starts crouch by a depth drawn in [0, max]
    // toward `CROUCH_POSE`, the base lowered so the feet stand where a default start's do.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.standing_start_share = 1.0;
    let n = 16;
    let plain = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    cfg.recover.standing_start_crouch = 1.0;
    let env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    let knee = ahc_sim::robot::joint_index("left_knee_joint").unwrap();
    let default_knee = plain.slots()[0].sim.state().q[knee];
    let feet_z = |s: &ahc_sim::RobotState| s.feet_pos[0][2].min(s.feet_pos[1][2]);
    let ground = feet_z(plain.slots()[0].sim.state());
    let (mut deep, mut lowest_base) = (0, f64::INFINITY);
    for s in env.slots() {
        let st = s.sim.state();
        assert!(
            (default_knee - 1e-9..=1.87 + 1e-9).contains(&st.q[knee]),
            "knee {} between the default pose and the crouch",
            st.q[knee]
        );
        assert!(
            (feet_z(st) - ground).abs() < 2e-3,
            "feet at {} where a default start's are at {ground}",
            feet_z(st)
        );
        assert!(-st.gravity[2] > 0.99, "pelvis upright: {:?}", st.gravity);
        deep += usize::from(st.q[knee] > 1.4);
        lowest_base = lowest_base.min(st.base_pos[2]);
    }
    assert!(deep >= 2, "some starts crouch deep: {deep} of {n}");
    let stand = plain.slots()[0].sim.state().base_pos[2];
    assert!(
        lowest_base < stand - 0.15,
        "a deep crouch sits lower: {lowest_base} against {stand} m"
    );
    cfg.recover.standing_start_crouch = -0.1;
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.standing_start_crouch"), "{err}");
}

#[test]
fn clip_starts_take_the_stand_up_poses_at_rest_and_are_kept_out_of_the_recovery_statistics() {
    // `recover.clip_start_share`: episodes start at rest in a pose of the supine or the prone
    // stand-up clip, at a phase in `clip_start_phase`, nowhere below the ground, actuated from
    // the first step and without the lift, and reported apart from the recovery statistics.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.clip_start_share = 1.0;
    cfg.recover.clip_start_phase = [0.4, 0.8];
    cfg.recover.episode_length = 0.4; // 20 steps
    cfg.recover.unactuated = 0.2;
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.min_uprightness = -2.0; // lift whatever the posture
    let n = 16;
    let mut env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    let clips = [ahc_motion::Posture::Supine, ahc_motion::Posture::Prone]
        .map(|p| ahc_motion::stand_up(p, 50.0));
    let mut seen = [0usize; 2];
    let mut lowered = Vec::new();
    let f0 = env.curriculum_state().lift_forces;
    for s in env.slots() {
        let st = s.sim.state();
        // The clip and phase whose joints these are (a 1 ms grid over both clips).
        let (mut best, mut at) = (f64::INFINITY, (0, 0.0));
        for (c, clip) in clips.iter().enumerate() {
            let d = clip.duration();
            for k in 0..=(d * 1000.0) as usize {
                let t = k as f64 / 1000.0;
                let q = clip.joints_at(t);
                let e = (0..20).map(|j| (q[j] - st.q[j]).abs()).fold(0.0, f64::max);
                if e < best {
                    (best, at) = (e, (c, t / d));
                }
            }
        }
        assert!(best < 0.01, "joints of a clip frame: {best} rad off");
        assert!(
            (0.4 - 1e-3..=0.8 + 1e-3).contains(&at.1),
            "phase {} in the range",
            at.1
        );
        seen[at.0] += 1;
        assert!(st.qd.iter().all(|v| *v == 0.0), "at rest");
        // The pelvis pitched as the clip's (the heading is random, gravity's z is not).
        let t = at.1 * clips[at.0].duration();
        let [qx, qy, _, _] = clips[at.0].root_quat_at(t);
        let clip_up = 1.0 - 2.0 * (qx * qx + qy * qy); // z of the pelvis's z axis
        assert!(
            (-st.gravity[2] - clip_up).abs() < 0.02,
            "uprightness {} where the clip's is {clip_up}",
            -st.gravity[2]
        );
        // Nowhere into the ground, and the lowest point 5 mm above it: 6 mm lower touches.
        assert_eq!(s.sim.ground_penetration(), 0.0, "nowhere into the ground");
        let mut touch = s.sim.reset_state().clone();
        touch.base_pos[2] -= 0.006;
        lowered.push(touch);
    }
    let g1 = ahc_sim::build_g1(&cfg.sim, ahc_sim::Ground::Plane).unwrap();
    let mut sim = ahc_sim::RobotSim::new(&g1, &cfg.sim, [0.0; 3]);
    for touch in &lowered {
        sim.reset(touch);
        let pen = sim.ground_penetration();
        assert!(
            (-0.0015..0.0).contains(&pen),
            "6 mm lower reaches {pen} m in"
        );
    }
    assert!(seen[0] > 0 && seen[1] > 0, "both clips: {seen:?}");
    env.step(&vec![0.0f32; n * 20]).unwrap();
    for s in env.slots() {
        assert!(s.sim.state().tau.iter().any(|t| *t != 0.0), "actuated");
        let lifted = s.sim.data().xfrc_applied().iter().any(|w| w[2] != 0.0);
        assert!(!lifted, "no lift for clip starts");
    }
    for _ in 1..20 {
        env.step(&vec![0.0f32; n * 20]).unwrap();
    }
    let st = env.drain_episodes();
    assert_eq!(
        env.curriculum_state().lift_forces,
        f0,
        "clip starts move no force"
    );
    assert_eq!(st.clip_starts, n);
    assert_eq!(
        st.count, 0,
        "the recovery statistics hold fallen starts only"
    );
    assert!(st.clip_start_recovered_share.is_some());
    let mut bad = cfg.clone();
    bad.recover.standing_start_share = 0.6;
    bad.recover.clip_start_share = 0.6;
    let err = VecEnv::new(bad, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.clip_start_share"), "{err}");
    cfg.recover.clip_start_phase = [0.9, 0.5];
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.clip_start_phase"), "{err}");
}

#[test]
fn clip_starts_begin_with_a_share_of_the_clips_velocities() {
    // `recover.clip_start_velocity`: a clip start at one phase carries k times the clip's
    // joint and base angular velocities there (the base frame's, which the random heading
    // does not change) and its linear velocity turned by the heading (same speed, same
    // vertical part); 0 is at rest (the test above); out of [0, 2] is refused by name.
    let clips = [ahc_motion::Posture::Supine, ahc_motion::Posture::Prone]
        .map(|p| ahc_motion::stand_up(p, 50.0));
    let phase = 0.5;
    for k in [1.0, 0.5] {
        let mut cfg = EnvConfig::recover();
        cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
        cfg.recover.clip_start_share = 1.0;
        cfg.recover.clip_start_phase = [phase, phase];
        cfg.recover.clip_start_velocity = k;
        let n = 8;
        let env = VecEnv::new(cfg, n, 1, 4).unwrap();
        let mut seen = [0usize; 2];
        for s in env.slots() {
            let r = s.sim.reset_state();
            let c = (0..2)
                .min_by(|&a, &b| {
                    let e = |c: usize| {
                        let q = clips[c].joints_at(phase * clips[c].duration());
                        (0..20).map(|j| (q[j] - r.q[j]).abs()).fold(0.0, f64::max)
                    };
                    e(a).total_cmp(&e(b))
                })
                .unwrap();
            seen[c] += 1;
            let t = phase * clips[c].duration();
            let qd = clips[c].joint_vel_at(t);
            assert!(
                qd.iter().any(|v| v.abs() > 0.05),
                "the clip moves at {phase}"
            );
            for j in 0..20 {
                assert!(
                    (r.qd[j] - k * qd[j]).abs() < 1e-9,
                    "joint {j}: {} vs {}",
                    r.qd[j],
                    k * qd[j]
                );
            }
            let w = clips[c].root_ang_vel_at(t);
            for i in 0..3 {
                assert!((r.base_vel[3 + i] - k * w[i]).abs() < 1e-9, "angular {i}");
            }
            let v = clips[c].root_lin_vel_at(t);
            let speed = |a: &[f64]| (a[0] * a[0] + a[1] * a[1]).sqrt();
            assert!(
                (speed(&r.base_vel[..3]) - k * speed(&v)).abs() < 1e-9,
                "horizontal speed"
            );
            assert!((r.base_vel[2] - k * v[2]).abs() < 1e-9, "vertical");
            // What the simulator starts from: every joint velocity.
            let st = s.sim.state();
            for j in 0..20 {
                assert!((st.qd[j] - r.qd[j]).abs() < 1e-9, "simulated joint {j}");
            }
        }
        assert!(seen[0] > 0 && seen[1] > 0, "both clips: {seen:?}");
    }
    let mut bad = EnvConfig::recover();
    bad.recover.clip_start_share = 1.0;
    bad.recover.clip_start_velocity = 2.5;
    let err = VecEnv::new(bad, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.clip_start_velocity"), "{err}");
}

#[test]
fn the_harness_acts_with_the_lift_on_the_pelvis() {
    // `recover.force_curriculum.harness`: beside the lift, a righting torque and a force
    // toward the feet on the pelvis, at the whole gains while the env has its whole force.
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.min_uprightness = -2.0; // lift whatever the posture
    let h = ahc_env::config::Harness {
        tilt_stiffness: 150.0,
        tilt_damping: 30.0,
        center_stiffness: 400.0,
        center_damping: 60.0,
        vertical_damping: 60.0,
    };
    cfg.recover.force_curriculum.harness = Some(h);
    let n = 2;
    let mut env = VecEnv::new(cfg, n, 1, 4).unwrap();
    env.step(&vec![0.0f32; n * 20]).unwrap();
    let st = env.slots()[0].sim.state().clone();
    // Set before this step from the state after it; step once more and compare.
    env.step(&vec![0.0f32; n * 20]).unwrap();
    let want = h.wrench(
        st.base_pos,
        st.base_quat,
        st.base_lin_vel_world,
        st.base_ang_vel,
        st.feet_pos,
    );
    let pelvis = env.slots()[0]
        .sim
        .data()
        .xfrc_applied()
        .iter()
        .copied()
        .max_by(|a, b| a[2].total_cmp(&b[2]))
        .unwrap();
    let force = env.lift_force();
    assert!(force > 100.0, "{force}");
    assert!(
        (pelvis[2] - force - want[2]).abs() < 1e-9,
        "the lift: {pelvis:?}"
    );
    for k in [0, 1, 3, 4] {
        assert!(
            (pelvis[k] - want[k]).abs() < 1e-9,
            "{k}: {pelvis:?} vs {want:?}"
        );
    }
    assert!(
        want[3].abs() + want[4].abs() > 1.0,
        "a fallen start is tilted: {want:?}"
    );
}

#[test]
fn the_lift_fades_over_its_head_band() {
    // `recover.force_curriculum.head_band = [lo, hi]`: the whole force with the head at lo or
    // below, none at hi or above, linear between (fallen starts, which lie with the head low).
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.min_uprightness = -2.0; // lift whatever the posture
    let n = 4;
    let lift_after_one_step = |band: Option<[f64; 2]>| {
        let mut c = cfg.clone();
        c.recover.force_curriculum.head_band = band;
        let mut env = VecEnv::new(c, n, 1, 4).unwrap();
        let head = env.slots()[0].sim.state().head_height;
        let force = env.lift_force();
        env.step(&vec![0.0f32; n * 20]).unwrap();
        let lifted = env.slots()[0]
            .sim
            .data()
            .xfrc_applied()
            .iter()
            .map(|w| w[2])
            .fold(0.0, f64::max);
        (head, force, lifted)
    };
    let (head, force, full) = lift_after_one_step(None);
    assert!(
        force > 100.0 && (full - force).abs() < 1e-9,
        "{full} of {force} N"
    );
    assert!(head < 0.5, "a fallen start's head is low: {head} m");
    let (_, _, below) = lift_after_one_step(Some([head + 0.1, head + 0.5]));
    assert!((below - force).abs() < 1e-9, "below the band: all {below}");
    let (_, _, above) = lift_after_one_step(Some([head - 0.5, head - 0.1]));
    assert_eq!(above, 0.0, "above the band: none");
    let (_, _, mid) = lift_after_one_step(Some([head - 0.1, head + 0.3]));
    assert!(
        (mid - 0.75 * force).abs() < 1e-6,
        "a quarter into the band: {mid} of {force} N"
    );
    cfg.recover.force_curriculum.head_band = Some([1.0, 0.8]);
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("head_band"), "{err}");
}

/// The replay-start tests' recovery task: no randomization, 20-step episodes of which 5
/// limp, half the episodes replay starts, the lift on whatever the posture.
fn replay_config() -> EnvConfig {
    let mut cfg = EnvConfig::recover();
    cfg.randomization = ahc_env::randomization::RandomizationConfig::off();
    cfg.recover.episode_length = 0.4;
    cfg.recover.unactuated = 0.1;
    cfg.recover.replay_start_share = 0.5;
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.force_curriculum.min_uprightness = -2.0;
    cfg
}

#[test]
fn recovered_replay_starts_draw_from_a_pool_of_recovered_episodes_states() {
    // `recover.replay_start_source = "recovered"`: each episode's reservoir pick joins the
    // VecEnv's pool only when the episode recovered (here: fallen starts carried up by a lift
    // of three body weights; the unlifted replay starts fall), the pool keeps the newest
    // `replay_pool_size`, and every replay start begins in a pooled state.
    use ahc_env::slot::Start;
    let mut cfg = replay_config();
    // Up to 1 m: the last step of a recovered episode (head above 1 m) is never picked, so
    // every pick is a state the test saw after a step.
    cfg.recover.replay_start_head_band = [0.0, 1.0];
    cfg.recover.replay_start_source = ahc_env::config::ReplaySource::Recovered;
    cfg.recover.replay_pool_size = 3;
    cfg.recover.force_curriculum.initial_share = 3.0;
    let n = 6;
    let mut env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    let mut rng = stream(5, 0, "test-actions");
    // Every joint angle vector each env's sim passed through in its current episode.
    let mut seen: Vec<Vec<[f64; 20]>> = vec![Vec::new(); n];
    let (mut replays, mut pooled, mut recovered) = (0, 0, 0);
    for _ in 0..200 {
        let before = env.replay_pool().to_vec();
        let actions: Vec<f32> = (0..n * 20)
            .map(|_| rng.random_range(-1.0f32..=1.0))
            .collect();
        env.step(&actions).unwrap();
        let st = env.drain_episodes();
        let ups = (st.recovered_share * st.count as f64).round() as usize
            + st.replay_start_recovered_share
                .map_or(0, |r| (r * st.replay_starts as f64).round() as usize);
        recovered += ups;
        let pool = env.replay_pool().to_vec();
        assert!(pool.len() <= 3, "the pool keeps at most replay_pool_size");
        assert_eq!(st.replay_pool, pool.len());
        let new: Vec<_> = pool.iter().filter(|p| !before.contains(p)).collect();
        assert!(
            new.len() <= ups,
            "{} states joined from {ups} recovered episodes",
            new.len()
        );
        for state in &new {
            pooled += 1;
            assert!(
                (0..n).any(|i| seen[i].contains(&state.q)),
                "a pooled state is one an env passed through in the episode that recovered"
            );
        }
        for (i, s) in env.slots().iter().enumerate() {
            if env.terminated[i] || env.truncated[i] {
                seen[i].clear();
                if s.start() == Start::Replay {
                    replays += 1;
                    let r = s.replay_state().expect("a replay start has a state");
                    assert!(
                        pool.contains(r),
                        "env {i}: a replay start draws from the pool"
                    );
                    assert_eq!(s.sim.reset_state().q, r.q);
                }
            } else {
                seen[i].push(s.sim.state().q);
            }
        }
    }
    assert!(
        recovered > 0 && pooled > 3,
        "{recovered} recovered, {pooled} states pooled"
    );
    assert!(replays > 2, "{replays} replay starts");
    // The pool travels with the env's snapshot.
    let snap = env.snapshot().unwrap();
    let mut back = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    back.restore(snap).unwrap();
    assert_eq!(back.replay_pool(), env.replay_pool());
    cfg.recover.replay_pool_size = 0;
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.replay_pool_size"), "{err}");
}

#[test]
fn replay_starts_begin_in_a_state_of_the_envs_own_last_fallen_episode() {
    // `recover.replay_start_share`: a fallen-start episode offers each actuated step with the
    // head in the band to a one-state reservoir (its velocities included, the base relative
    // to the env's origin); a replay start begins exactly there, actuated, without the lift,
    // and is reported apart from the recovery statistics.
    use ahc_env::slot::Start;
    let mut cfg = replay_config();
    cfg.recover.replay_start_head_band = [0.0, 2.0];
    let n = 8;
    let mut env = VecEnv::new(cfg.clone(), n, 1, 4).unwrap();
    let mut rng = stream(3, 0, "test-actions");
    let (mut recorded, mut replays) = (0, 0);
    let mut step_in_episode = vec![0usize; n];
    for _ in 0..100 {
        let before: Vec<_> = env
            .slots()
            .iter()
            .map(|s| s.replay_state().cloned())
            .collect();
        let actions: Vec<f32> = (0..n * 20)
            .map(|_| rng.random_range(-1.0f32..=1.0))
            .collect();
        env.step(&actions).unwrap();
        for (i, s) in env.slots().iter().enumerate() {
            step_in_episode[i] += 1;
            let done = env.terminated[i] || env.truncated[i];
            let now = s.replay_state().cloned();
            if done {
                step_in_episode[i] = 0;
                if s.start() == Start::Replay {
                    replays += 1;
                    // The start state is the recorded one, at the env's origin.
                    let r = now.as_ref().expect("a replay start has a state");
                    let st = s.sim.reset_state();
                    assert_eq!(st.q, r.q);
                    assert_eq!(st.qd, r.qd);
                    assert_eq!(st.base_vel, r.base_vel);
                    for k in 0..3 {
                        assert!((st.base_pos[k] - (r.base_pos[k] + s.origin[k])).abs() < 1e-12);
                    }
                    assert!(r.qd.iter().any(|v| *v != 0.0), "recorded in motion");
                }
                continue;
            }
            if now != before[i] {
                // Recorded this step: by a fallen start, once actuated, as the sim is now.
                recorded += 1;
                assert_eq!(s.start(), Start::Fallen, "env {i}");
                assert!(step_in_episode[i] > 5, "env {i}: recorded while limp");
                let r = now.unwrap();
                let st = s.sim.state();
                assert_eq!(r.q, st.q);
                assert_eq!(r.qd, st.qd);
                assert_eq!(r.base_quat, st.base_quat);
                for k in 0..3 {
                    assert!((r.base_pos[k] + s.origin[k] - st.base_pos[k]).abs() < 1e-12);
                }
            }
            if s.start() == Start::Replay && step_in_episode[i] == 1 {
                assert!(
                    s.sim.state().tau.iter().any(|t| *t != 0.0),
                    "actuated at once"
                );
                let lifted = s.sim.data().xfrc_applied().iter().any(|w| w[2] != 0.0);
                assert!(!lifted, "no lift for replay starts");
            }
        }
    }
    assert!(recorded > 10, "{recorded} states recorded");
    assert!(replays > 2, "{replays} replay starts");
    let st = env.drain_episodes();
    assert!(st.replay_starts > 0 && st.replay_start_recovered_share.is_some());
    assert!(
        st.count > 0,
        "fallen starts are still the recovery statistics"
    );
    // Off by default: nothing is recorded.
    let mut off = cfg.clone();
    off.recover.replay_start_share = 0.0;
    let (env, _) = rollout(off, 4, 60);
    assert!(env.slots().iter().all(|s| s.replay_state().is_none()));
    let mut bad = cfg.clone();
    bad.recover.clip_start_share = 0.6;
    let err = VecEnv::new(bad, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.replay_start_share"), "{err}");
    cfg.recover.replay_start_head_band = [0.9, 0.5];
    let err = VecEnv::new(cfg, 2, 1, 4).err().unwrap().to_string();
    assert!(err.contains("recover.replay_start_head_band"), "{err}");
}

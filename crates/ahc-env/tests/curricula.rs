//! The training-time schedules of the env (issue 13): random initial episode lengths, the
//! randomization curriculum, the clip starts' phase curriculum, their state for checkpoints,
//! and the group weights' one source.

use ahc_env::randomization::{RandomizationConfig, RandomizationCurriculum, Uniform};
use ahc_env::vec_env::CurriculumState;
use ahc_env::{EnvConfig, TaskKind, VecEnv};
use ahc_sim::NUM_JOINTS;

/// A walk env whose episodes are `seconds` long and whose robot stands on the PD alone: with
/// zero actions it stays up far longer than 0.2 s, so every full episode times out.
fn short_walk(seconds: f64) -> EnvConfig {
    let mut cfg = EnvConfig::for_task(TaskKind::Walk);
    cfg.walk.episode_length = seconds;
    cfg.obs_noise.enabled = false;
    cfg.command = ahc_env::command::CommandConfig::zero();
    cfg
}

#[test]
fn first_episodes_end_at_random_steps_and_stay_out_of_the_statistics() {
    let mut cfg = short_walk(0.4); // 20 policy steps
    cfg.randomization.set_all(false);
    cfg.random_initial_episode_length = true;
    let n = 32;
    let mut env = VecEnv::new(cfg, n, 1, 5).unwrap();
    let budgets: Vec<usize> = env.slots().iter().map(|s| s.step_budget).collect();
    assert!(budgets.iter().all(|b| (1..=20).contains(b)), "{budgets:?}");
    let distinct: std::collections::BTreeSet<_> = budgets.iter().collect();
    assert!(distinct.len() >= 8, "32 envs drew only {distinct:?}");
    let actions = vec![0.0f32; n * NUM_JOINTS];
    for _ in 0..20 {
        env.step(&actions).unwrap();
    }
    // Every env ended its shortened first episode by step 20: all truncations, none counted.
    let first = env.drain_episodes();
    assert_eq!(first.count, 0, "shortened episodes were counted");
    assert_eq!(first.shortened, n);
    assert!(env.slots().iter().all(|s| s.step_budget == 20));
    for _ in 0..20 {
        env.step(&actions).unwrap();
    }
    // The second episodes are full length and counted: a standing robot times out.
    let second = env.drain_episodes();
    assert!(second.count > 0 && second.shortened == 0);
    assert_eq!(second.time_outs, second.count);
    assert!((second.mean_length - 20.0).abs() < 1e-9);
}

#[test]
fn without_the_flag_every_episode_is_full_length() {
    let mut cfg = short_walk(0.4);
    cfg.randomization.set_all(false);
    let env = VecEnv::new(cfg, 8, 1, 5).unwrap();
    assert!(env.slots().iter().all(|s| s.step_budget == 20));
}

#[test]
fn a_level_narrows_every_range_towards_the_nominal_value() {
    let u = Uniform {
        enabled: true,
        range: [0.0, 100.0],
    };
    let mut rng = ahc_sim::rng::stream(1, 0, "test");
    assert_eq!(u.sample(&mut rng, 0.0, 0.0), 0.0);
    for _ in 0..200 {
        let x = u.sample(&mut rng, 0.0, 0.3);
        assert!((0.0..=30.0).contains(&x), "{x} outside 30 % of the range");
    }
    // A nominal value inside the range (friction): level 0.5 keeps half of each side.
    let f = Uniform {
        enabled: true,
        range: [0.1, 1.0],
    };
    for _ in 0..200 {
        let x = f.sample(&mut rng, 0.8, 0.5);
        assert!((0.45..=0.9).contains(&x), "{x}");
    }
    let c = RandomizationCurriculum {
        enabled: true,
        ..RandomizationCurriculum::default()
    };
    assert_eq!(c.start_level(), 0.0);
    assert!((c.next_level(0.0, 0.9) - 0.1).abs() < 1e-12);
    assert_eq!(c.next_level(0.95, 0.9), 1.0);
    assert_eq!(c.next_level(0.3, 0.6), 0.3);
    assert!((c.next_level(0.3, 0.2) - 0.2).abs() < 1e-12);
    assert_eq!(c.next_level(0.0, 0.0), 0.0);
    assert_eq!(RandomizationCurriculum::default().start_level(), 1.0);
    let mut bad = RandomizationConfig::default();
    bad.curriculum.up_share = 1.5;
    let e = bad.validate(100.0).unwrap_err().to_string();
    assert!(e.contains("randomization.curriculum.up_share"), "{e}");
}

#[test]
fn the_level_rises_while_episodes_succeed_and_the_ranges_follow_it() {
    // Only the delay randomized (0-100 ms at level 1), so the drawn delay shows the level.
    let mut cfg = short_walk(0.2); // 10 policy steps
    cfg.randomization.set_all(false);
    cfg.randomization.action_delay_ms.enabled = true;
    cfg.randomization.curriculum.enabled = true;
    let n = 16;
    let mut env = VecEnv::new(cfg, n, 1, 9).unwrap();
    assert_eq!(env.curriculum_state().randomization_level, 0.0);
    assert!(
        env.slots()
            .iter()
            .all(|s| s.randomization.as_ref().unwrap().delay_substeps == 0)
    );
    let actions = vec![0.0f32; n * NUM_JOINTS];
    // Each 10-step window ends n episodes, all time-outs: the level goes up 0.1 per window.
    for _ in 0..30 {
        env.step(&actions).unwrap();
    }
    let level = env.curriculum_state().randomization_level;
    assert!((level - 0.3).abs() < 1e-9, "level {level} after 3 windows");
    let delays: Vec<usize> = env
        .slots()
        .iter()
        .map(|s| s.randomization.as_ref().unwrap().delay_substeps)
        .collect();
    // Drawn at level 0.3 (the level moves before the window's resets): at most 30 ms = 6
    // substeps of 5 ms, and not all zero.
    assert!(delays.iter().all(|d| *d <= 6), "{delays:?}");
    assert!(delays.iter().any(|d| *d > 0), "{delays:?}");

    // A checkpoint's state comes back, and the next resets draw from it.
    let mut fresh = VecEnv::new(env.config().clone(), n, 1, 9).unwrap();
    fresh.restore_curriculum(env.curriculum_state()).unwrap();
    assert_eq!(fresh.curriculum_state(), env.curriculum_state());
    assert!(
        fresh
            .restore_curriculum(CurriculumState {
                randomization_level: 2.0,
                lift_force: 0.0,
                lift_forces: vec![],
                action_scale: None,
                action_scales: vec![],
                clip_phase_level: None,
            })
            .is_err()
    );
    let err = fresh
        .restore_curriculum(CurriculumState {
            randomization_level: 0.5,
            lift_force: 10.0,
            lift_forces: vec![10.0; n + 1],
            action_scale: None,
            action_scales: vec![],
            clip_phase_level: None,
        })
        .unwrap_err()
        .to_string();
    assert!(err.contains("lift_forces has"), "{err}");
}

#[test]
fn the_recovery_group_weights_come_from_the_env_config() {
    let mut cfg = EnvConfig::for_task(TaskKind::Recover);
    cfg.recover.group_weights.insert("task".into(), 4.0);
    let env = VecEnv::new(cfg, 1, 1, 0).unwrap();
    let names = env.group_names();
    let w = env.group_weights();
    let task = names.iter().position(|g| *g == "task").unwrap();
    let reg = names.iter().position(|g| *g == "regularization").unwrap();
    assert_eq!(w[task], 4.0);
    assert!((w[reg] - 0.1).abs() < 1e-6);
    let walk = VecEnv::new(EnvConfig::for_task(TaskKind::Walk), 1, 1, 0).unwrap();
    assert_eq!(walk.group_weights(), vec![1.0]);
}

/// A recovery env of clip starts only, from the lower half of the clips (no robot is up
/// 0.2 s later), episodes of 0.2 s, the clip curriculum on at level 0.5.
fn clip_starts(up_share: f64, down_share: f64) -> EnvConfig {
    let mut cfg = EnvConfig::for_task(TaskKind::Recover);
    cfg.recover.episode_length = 0.2; // 10 policy steps
    cfg.recover.unactuated = 0.0;
    cfg.randomization.set_all(false);
    cfg.obs_noise.enabled = false;
    cfg.recover.force_curriculum.enabled = false;
    cfg.recover.clip_start_share = 1.0;
    cfg.recover.clip_start_phase = [0.0, 0.5];
    let c = &mut cfg.recover.clip_curriculum;
    (c.enabled, c.initial_level, c.step) = (true, 0.5, 0.1);
    (c.up_share, c.down_share) = (up_share, down_share);
    cfg
}

#[test]
fn the_clip_starts_reach_down_the_clips_as_they_succeed_and_back_up_as_they_fail() {
    let n = 8;
    let actions = vec![0.0f32; n * NUM_JOINTS];
    let level = |env: &VecEnv| env.curriculum_state().clip_phase_level.unwrap();
    // No robot recovers in 0.2 s: with down_share 1 each window (n clip starts) narrows the
    // starts toward the top of the range; with up_share 0 each one widens them.
    for (up, down, after) in [(1.0, 1.0, 0.3), (0.0, 0.0, 0.7)] {
        let mut env = VecEnv::new(clip_starts(up, down), n, 1, 4).unwrap();
        assert_eq!(level(&env), 0.5);
        for _ in 0..19 {
            env.step(&actions).unwrap();
        }
        // Only one window has ended (n episodes at step 10, the next at step 20).
        assert!((level(&env) - (0.5 + (after - 0.5) / 2.0)).abs() < 1e-9);
        env.step(&actions).unwrap();
        let ep = env.drain_episodes();
        assert_eq!(
            (ep.clip_starts, ep.count),
            (2 * n, 0),
            "clip starts are not judged"
        );
        assert!(
            (level(&env) - after).abs() < 1e-9,
            "{} != {after}",
            level(&env)
        );
        // The level comes back with a checkpoint: the snapshot and the curriculum state.
        let mut fresh = VecEnv::new(env.config().clone(), n, 1, 4).unwrap();
        fresh.restore(env.snapshot().unwrap()).unwrap();
        assert_eq!(fresh.curriculum_state(), env.curriculum_state());
        let mut again = VecEnv::new(env.config().clone(), n, 1, 4).unwrap();
        again.restore_curriculum(env.curriculum_state()).unwrap();
        assert!((level(&again) - after).abs() < 1e-9);
    }
}

#[test]
fn a_resume_that_turns_the_clip_curriculum_on_starts_it_at_its_initial_level() {
    // A run with the curriculum off draws from the whole configured range (level 1); its
    // saved episodes, resumed with the curriculum on, must not carry that level over.
    let n = 4;
    let mut off = clip_starts(0.35, 0.15);
    off.recover.clip_curriculum.enabled = false;
    let mut env = VecEnv::new(off, n, 1, 4).unwrap();
    env.step(&vec![0.0f32; n * NUM_JOINTS]).unwrap();
    let snapshot = env.snapshot().unwrap();
    let on = clip_starts(0.35, 0.15);
    let mut resumed = VecEnv::new(on.clone(), n, 1, 4).unwrap();
    resumed.restore(snapshot).unwrap();
    let level = resumed.curriculum_state().clip_phase_level;
    assert_eq!(level, Some(on.recover.clip_curriculum.initial_level));
}

#[test]
fn the_clip_phase_range_is_the_top_of_the_configured_one() {
    let mut cfg = clip_starts(0.35, 0.15);
    assert_eq!(cfg.recover.clip_phase_range(1.0), [0.0, 0.5]);
    assert_eq!(cfg.recover.clip_phase_range(0.0), [0.5, 0.5]);
    assert_eq!(cfg.recover.clip_phase_range(0.4), [0.3, 0.5]);
    // Off: the configured range, and no level in the saved state.
    cfg.recover.clip_curriculum.enabled = false;
    assert_eq!(cfg.recover.clip_curriculum.start_level(), 1.0);
    let env = VecEnv::new(cfg.clone(), 1, 1, 0).unwrap();
    assert_eq!(env.curriculum_state().clip_phase_level, None);
    // On without clip starts, or with a bad share: refused, naming the field.
    cfg.recover.clip_curriculum.enabled = true;
    cfg.recover.clip_start_share = 0.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("recover.clip_curriculum.enabled"), "{e}");
    let mut bad = clip_starts(0.2, 0.4);
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("recover.clip_curriculum.down_share"), "{e}");
    bad.recover.clip_curriculum.down_share = 0.1;
    bad.recover.clip_curriculum.initial_level = -0.1;
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("recover.clip_curriculum.initial_level"), "{e}");
}

/// `recover.randomization_judge`: an episode that ended standing after a fall from standing
/// is a success for `stood` (the default) and not for `recovered` (the evaluation's rule); a
/// clean one is for both; the walk task ignores the judge.
#[test]
fn the_randomization_judge_decides_whether_a_fall_after_standing_counts() {
    use ahc_env::config::RandomizationJudge::{Recovered, Stood};
    use ahc_env::slot::{EpisodeEnd, FinishedEpisode, Start};
    let episode = |falls: usize, head: f64| FinishedEpisode {
        term_sums: Vec::new(),
        group_sums: Vec::new(),
        length: 500,
        end: EpisodeEnd::TimeOut,
        failure: None,
        final_head_height: head,
        distance: 0.0,
        divergence: None,
        shortened: false,
        lift_force: 0.0,
        falls_after_standing: falls,
        start: Start::Fallen,
        prone: Some(true),
        first_fall_step: (falls > 0).then_some(100),
    };
    let judged = |ep: &FinishedEpisode, task| {
        (
            ep.randomization_success(task, Stood),
            ep.randomization_success(task, Recovered),
        )
    };
    assert_eq!(judged(&episode(1, 1.2), TaskKind::Recover), (true, false));
    assert_eq!(judged(&episode(0, 1.2), TaskKind::Recover), (true, true));
    assert_eq!(judged(&episode(0, 0.6), TaskKind::Recover), (false, false));
    assert_eq!(judged(&episode(1, 0.0), TaskKind::Walk), (true, true));
    assert_eq!(
        EnvConfig::for_task(TaskKind::Recover)
            .recover
            .randomization_judge,
        Stood
    );
}

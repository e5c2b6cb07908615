//! Learning regression checks (issue 13): the teachers the project ships still do what they
//! learned in today's simulator and env. A change to the physics, the PD law, the action
//! decoding, the observation layout or scales, the normalizers, the network or the checkpoint
//! loading that breaks what a policy learned makes it fall, and these fail.
//!
//! Budget: 32 envs x 1000 policy steps (20 s) of the deterministic (mean) policy on the run's
//! own config, about 3e4 env steps each. An untrained policy (or a zero action) falls within
//! 1.4 s.

use std::path::PathBuf;

use ahc_env::VecEnv;
use ahc_train::teacher_env::write_actor_rows;
use ahc_train::teacher_policy::TeacherPolicy;

/// How many of `n` envs of the shipped run `name` stay up for 20 s.
fn survivors(name: &str, n: usize) -> usize {
    let run = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../policies")
        .join(name);
    let policy = TeacherPolicy::load(&run).unwrap();
    let mut cfg = policy.cfg.env.clone();
    cfg.random_initial_episode_length = false; // every env gets the full 20 s
    let mut env = VecEnv::new(cfg, n, 0, 1).unwrap();
    let mut rows = Vec::new();
    let mut fell = vec![false; n];
    for _ in 0..1000 {
        write_actor_rows(&env.history, &env.obs, &env.privileged, n, &mut rows);
        let actions = policy.mean_for_env(&rows, &env.config().sim).unwrap();
        env.step(&actions).unwrap();
        for (i, f) in fell.iter_mut().enumerate() {
            *f |= env.terminated[i];
        }
    }
    fell.iter().filter(|f| !**f).count()
}

/// `policies/stand-probe` (zero command, no randomization; 99 % time-outs at the end of
/// training): at least 28 of 32 envs (87.5 %) stand for 20 s.
#[test]
fn the_shipped_standing_teacher_still_stands_for_20_s() {
    let stood = survivors("stand-probe", 32);
    assert!(
        stood >= 28,
        "only {stood} of 32 envs stood for 20 s with the shipped standing teacher"
    );
}

/// `policies/walk-teacher` (velocity commands, the cpu preset's curriculum at level 0.4 when
/// shipped): on its own config (the curriculum's start, the nominal robot, random commands),
/// at least 28 of 32 envs (87.5 %) walk the whole 20 s. Measured when shipped: checkpoints 980
/// and 1630, 32 of 32; checkpoint 2260 (2026-12-22, session 16), 30 of 32.
#[test]
fn the_shipped_walking_teacher_still_walks_for_20_s() {
    const WALK_MIN: usize = 28;
    let up = survivors("walk-teacher", 32);
    eprintln!("walk-teacher: {up} of 32 envs up for 20 s");
    assert!(
        up >= WALK_MIN,
        "only {up} of 32 envs stayed up for 20 s with the shipped walking teacher"
    );
}

/// `policies/recover-balance-probe` (the recovery task with 90 % standing starts at action
/// scale 0.25; 78 % of its standing starts kept up for 10 s at the end of training): every
/// episode started standing, no lift, its own config otherwise, 32 envs x 500 policy steps
/// (10 s, 1.6e4 env steps); at least 28 of 32 (87.5 %) are still up at the time-out without a
/// fall. Measured when shipped (checkpoint 240): 32 of 32. Its run's policy at iterations 40-59
/// stayed up 1.2 s on average.
#[test]
fn the_shipped_balance_probe_still_keeps_standing_starts_up_for_10_s() {
    let run =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../policies/recover-balance-probe");
    let policy = TeacherPolicy::load(&run).unwrap();
    let mut cfg = policy.cfg.env.clone();
    cfg.random_initial_episode_length = false;
    cfg.recover.standing_start_share = 1.0;
    let n = 32;
    let mut env = VecEnv::new(cfg, n, 0, 1).unwrap();
    let mut rows = Vec::new();
    for _ in 0..500 {
        write_actor_rows(&env.history, &env.obs, &env.privileged, n, &mut rows);
        let actions = policy.mean_for_env(&rows, &env.config().sim).unwrap();
        env.step(&actions).unwrap();
    }
    let st = env.drain_episodes();
    assert_eq!(st.standing_starts, n, "one full episode per env");
    let kept = (st.standing_start_kept_share.unwrap() * n as f64).round() as usize;
    eprintln!("recover-balance-probe: {kept} of {n} standing starts kept up for 10 s");
    assert!(
        kept >= 28,
        "only {kept} of {n} standing starts stayed up for 10 s"
    );
}

/// `policies/recover-angvel-probe` trained on the nominal robot only (randomization level 0), so
/// its running normalizer saw the Kd scales constant at 1. With the normalizer's std floored at
/// the Kd range's (`TeacherAc::floor_privileged`), Kd 5 % up on every joint moves its mean
/// action by little (0.29 at most over 16 envs x 50 steps, measured); divided by the
/// normalizer's epsilon instead, the same change reads as 5 standard units on 20 inputs and
/// moves an action by 4.5 (measured), and the policy's stand-up went from 0.31 to 0.08 under
/// Kd x 0.94-1.075 (docs/results, session 24).
#[test]
fn a_gain_the_recovery_teacher_never_saw_vary_moves_its_actions_little() {
    let run = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../policies/recover-angvel-probe");
    let policy = TeacherPolicy::load(&run).unwrap();
    let mut cfg = policy.cfg.env.clone();
    cfg.randomization.set_all(false);
    let n = 16;
    let mut env = VecEnv::new(cfg, n, 0, 1).unwrap();
    let mut rows = Vec::new();
    let mut worst: f32 = 0.0;
    for _ in 0..50 {
        write_actor_rows(&env.history, &env.obs, &env.privileged, n, &mut rows);
        let a = policy.mean(&rows);
        // The Kd scales: the privileged observation's values 21..41, at the end of each row.
        let w = rows.len() / n;
        let kd = w - ahc_env::obs::PRIVILEGED_DIM + 21;
        let mut bumped = rows.clone();
        for i in 0..n {
            for v in &mut bumped[i * w + kd..i * w + kd + 20] {
                *v *= 1.05;
            }
        }
        let b = policy.mean(&bumped);
        worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(worst, f32::max);
        env.step(&a).unwrap();
    }
    eprintln!("largest change of a mean action under Kd x 1.05: {worst}");
    assert!(worst < 0.5, "Kd x 1.05 moved a mean action by {worst}");
}

//! A VecEnv restored from a snapshot continues bit for bit (issue 17: kill + resume gives the
//! run an uninterrupted one would have given).

use ahc_env::{EnvConfig, SceneKind, TaskKind, VecEnv};
use ahc_sim::NUM_JOINTS;
use rand::{Rng, SeedableRng};

/// Deterministic pseudo-random actions for step `t` (the same for both envs compared).
fn actions(n: usize, t: usize) -> Vec<f32> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(t as u64);
    (0..n * NUM_JOINTS)
        .map(|_| rng.random_range(-1.0f32..1.0))
        .collect()
}

/// Every output of one step, as bits.
fn outputs(env: &VecEnv) -> Vec<u64> {
    let f32s = env.obs.iter().chain(&env.history).chain(&env.privileged);
    f32s.chain(&env.rewards)
        .map(|x| u64::from(x.to_bits()))
        .chain(env.terminated.iter().map(|b| u64::from(*b)))
        .chain(env.truncated.iter().map(|b| u64::from(*b)))
        .collect()
}

/// Runs `cfg` for `before` steps, snapshots, and checks that a fresh VecEnv restored from the
/// snapshot (through a CBOR round trip, as a checkpoint stores it) then matches the original
/// for `after` steps, episode ends, resets and curricula included.
fn continues_bit_for_bit(cfg: EnvConfig, n: usize, before: usize, after: usize) {
    let mut a = VecEnv::new(cfg.clone(), n, 2, 11).unwrap();
    for t in 0..before {
        a.step(&actions(n, t)).unwrap();
    }
    a.drain_episodes();
    let snap = a.snapshot().unwrap();
    let mut bytes = Vec::new();
    ciborium::into_writer(&snap, &mut bytes).unwrap();
    let snap: ahc_env::vec_env::EnvSnapshot = ciborium::from_reader(bytes.as_slice()).unwrap();
    // Another seed and thread count: everything that matters comes from the snapshot.
    let mut b = VecEnv::new(cfg, n, 1, 99).unwrap();
    b.restore(snap).unwrap();
    assert_eq!(outputs(&a), outputs(&b), "right after the restore");
    let mut ended = 0;
    for t in before..before + after {
        a.step(&actions(n, t)).unwrap();
        b.step(&actions(n, t)).unwrap();
        assert_eq!(outputs(&a), outputs(&b), "step {t}");
        ended += a
            .terminated
            .iter()
            .chain(&a.truncated)
            .filter(|d| **d)
            .count();
    }
    assert!(
        ended > 0,
        "no episode ended: the test does not cover resets"
    );
    assert_eq!(a.drain_episodes(), b.drain_episodes());
    assert_eq!(a.curriculum_state(), b.curriculum_state());
    assert_eq!(a.snapshot().unwrap(), b.snapshot().unwrap());
}

#[test]
fn a_restored_recovery_env_continues_bit_for_bit() {
    let mut cfg = EnvConfig::for_task(TaskKind::Recover);
    cfg.recover.force_curriculum.enabled = true;
    cfg.recover.episode_length = 1.0;
    cfg.recover.unactuated = 0.1;
    cfg.random_initial_episode_length = true;
    cfg.randomization.curriculum.enabled = true;
    cfg.randomization.curriculum.initial_level = 0.5;
    // Replay starts from the second episode on: the recorded states travel in the snapshot.
    cfg.recover.replay_start_share = 0.5;
    cfg.recover.replay_start_head_band = [0.0, 2.0];
    continues_bit_for_bit(cfg, 6, 37, 60);
}

#[test]
fn a_restored_walk_env_on_the_terrain_grid_continues_bit_for_bit() {
    let mut cfg = EnvConfig::for_task(TaskKind::Walk);
    cfg.scene = SceneKind::Grid;
    cfg.walk.episode_length = 0.5;
    cfg.random_initial_episode_length = true;
    continues_bit_for_bit(cfg, 4, 23, 60);
}

#[test]
fn a_snapshot_does_not_fit_another_env_count() {
    let cfg = EnvConfig::for_task(TaskKind::Walk);
    let a = VecEnv::new(cfg.clone(), 2, 1, 0).unwrap();
    let mut b = VecEnv::new(cfg, 3, 1, 0).unwrap();
    let err = b.restore(a.snapshot().unwrap()).unwrap_err().to_string();
    assert!(err.contains("2 envs for 3"), "{err}");
}

#[test]
fn a_snapshot_of_another_config_is_refused_before_anything_changes() {
    // A history of another length stands for any config edited since the checkpoint (a
    // reward term added changes the term widths the same way).
    let cfg = EnvConfig::for_task(TaskKind::Recover);
    let mut other = cfg.clone();
    other.history_len = cfg.history_len - 1;
    let mut a = VecEnv::new(other, 2, 1, 0).unwrap();
    a.step(&actions(2, 0)).unwrap();
    let mut b = VecEnv::new(cfg, 2, 1, 5).unwrap();
    b.step(&actions(2, 1)).unwrap();
    let before = b.snapshot().unwrap();
    let err = b.restore(a.snapshot().unwrap()).unwrap_err().to_string();
    assert!(err.contains("env 0") && err.contains("history of"), "{err}");
    assert_eq!(b.snapshot().unwrap(), before, "the env is as it was");
}

//! The batched simulator: injected divergences are detected and reset while the other envs go
//! on untouched; trajectories do not depend on the thread count (issue 2).

use ahc_sim::rng::stream;
use ahc_sim::{BatchSim, DivergenceReason, Ground, NUM_JOINTS, SimConfig, build_g1};
use rand::Rng;

const ENVS: usize = 6;

fn batch(threads: usize) -> BatchSim {
    let cfg = SimConfig::default();
    let g1 = build_g1(&cfg, Ground::Plane).unwrap();
    let origins: Vec<[f64; 3]> = (0..ENVS).map(|i| [2.0 * i as f64, 0.0, 0.0]).collect();
    BatchSim::new(g1, cfg, ENVS, &origins, threads).unwrap()
}

/// Random actions in [-1, 1] from each env's own stream.
fn random_actions(rngs: &mut [ahc_sim::rng::Rng]) -> Vec<f32> {
    rngs.iter_mut()
        .flat_map(|r| {
            (0..NUM_JOINTS)
                .map(|_| r.random_range(-1.0f32..1.0))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn rollout(threads: usize, steps: usize) -> Vec<Vec<f64>> {
    let mut sim = batch(threads);
    let mut rngs: Vec<_> = (0..ENVS).map(|i| stream(42, i, "actions")).collect();
    for _ in 0..steps {
        sim.step(&random_actions(&mut rngs)).unwrap();
    }
    sim.states()
        .map(|s| {
            s.base_pos
                .iter()
                .chain(&s.base_quat)
                .chain(&s.q)
                .chain(&s.qd)
                .copied()
                .collect()
        })
        .collect()
}

#[test]
fn same_trajectories_for_one_and_two_threads_and_repeated_runs() {
    let one = rollout(1, 60);
    let two = rollout(2, 60);
    let again = rollout(2, 60);
    assert_eq!(one, two, "bit-identical across thread counts");
    assert_eq!(two, again, "bit-identical across runs");
    assert_ne!(one[0], one[1], "envs got different random actions");
}

#[test]
fn nan_action_resets_only_that_env() {
    let mut sim = batch(2);
    let mut reference = batch(2);
    let zero = vec![0.0f32; ENVS * NUM_JOINTS];
    for _ in 0..10 {
        sim.step(&zero).unwrap();
        reference.step(&zero).unwrap();
    }
    let mut actions = zero.clone();
    actions[2 * NUM_JOINTS + 5] = f32::NAN;
    sim.step(&actions).unwrap();
    reference.step(&zero).unwrap();

    let events = sim.divergences();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].env, 2);
    assert_eq!(
        events[0].reason,
        DivergenceReason::NonFiniteAction { joint: 5 }
    );
    // Env 2 is back at its reset state; the others are exactly where the reference is.
    assert_eq!(sim.state(2).time, 0.0);
    assert_eq!(sim.state(2).base_pos, sim.env(2).reset_state().base_pos);
    for i in (0..ENVS).filter(|&i| i != 2) {
        assert_eq!(sim.state(i).q, reference.state(i).q, "env {i} untouched");
        assert!(sim.state(i).time > 0.2);
    }
    // Next step: env 2 runs again and nothing new is reported.
    sim.step(&zero).unwrap();
    assert!(sim.divergences().is_empty());
    assert_eq!(sim.total_divergences(), 1);
}

#[test]
fn absurd_torque_is_detected_and_reset() {
    let mut sim = batch(2);
    let zero = vec![0.0f32; ENVS * NUM_JOINTS];
    sim.step(&zero).unwrap();
    // 1e12 N m on env 4's left knee: no motor can do this; the state explodes within a substep.
    let dof = sim.model().layout.dof_adr[3];
    sim.env_mut(4).data_mut().qfrc_applied_mut()[dof] = 1e12;
    sim.step(&zero).unwrap();
    let events = sim.divergences();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].env, 4);
    assert!(
        matches!(
            events[0].reason,
            DivergenceReason::MujocoWarning { .. } | DivergenceReason::JointSpeed { .. }
        ),
        "{:?}",
        events[0].reason
    );
    // The reset clears applied forces: the env keeps running from its reset state.
    for _ in 0..5 {
        sim.step(&zero).unwrap();
        assert!(sim.divergences().is_empty());
    }
    assert!(sim.states().all(|s| s.q.iter().all(|q| q.is_finite())));
}

#[test]
fn wrong_action_length_is_an_error() {
    let mut sim = batch(1);
    let err = sim.step(&[0.0; 7]).unwrap_err().to_string();
    assert!(err.contains("num_envs * 20"), "{err}");
}

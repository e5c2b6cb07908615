//! The walk env's wiring end to end (issue 13, step 0): an action on joint i (paper order) moves
//! MuJoCo's joint named `JOINTS[i].name` and the observation's joint-position slot i, and
//! nothing else; the observation of a known state (upright, at rest, zero command) is what
//! `obs.rs` documents. The base is welded so the pose is held without balance.

use ahc_env::obs::PROPRIO_DIM;
use ahc_env::{EnvConfig, TaskKind, VecEnv};
use ahc_sim::mujoco_rs::prelude::*;
use ahc_sim::{JOINTS, NUM_JOINTS};

/// Walk task, base welded in the air, no randomization, no noise, zero command.
fn still_env(envs: usize) -> VecEnv {
    let mut cfg = EnvConfig::for_task(TaskKind::Walk);
    cfg.sim.fixed_base = true;
    cfg.randomization.set_all(false);
    cfg.obs_noise.enabled = false;
    cfg.command = ahc_env::command::CommandConfig::zero();
    VecEnv::new(cfg, envs, 1, 3).unwrap()
}

#[test]
fn an_action_on_joint_i_moves_joint_i_in_mujoco_and_in_the_observation() {
    // Env i gets action +1 on joint i (target q_default + 0.25 rad), env 20 gets -1 on joint 0
    // (the sign), env 21 gets nothing (the reference: gravity sag of the hanging limbs).
    let n = NUM_JOINTS + 2;
    let mut env = still_env(n);
    let mut actions = vec![0.0f32; n * NUM_JOINTS];
    for i in 0..NUM_JOINTS {
        actions[i * NUM_JOINTS + i] = 1.0;
    }
    actions[NUM_JOINTS * NUM_JOINTS] = -1.0;
    for _ in 0..100 {
        // 2 s: the PD settles.
        env.step(&actions).unwrap();
    }
    let pos = |e: usize, j: usize| f64::from(env.obs[e * PROPRIO_DIM + 9 + j]);
    let reference = NUM_JOINTS + 1;
    for i in 0..NUM_JOINTS {
        for j in 0..NUM_JOINTS {
            let moved = pos(i, j) - pos(reference, j);
            if i == j {
                // 0.25 rad asked; the limbs hang under gravity (Kp 40..200), so accept 0.15..0.3.
                assert!(
                    (0.15..0.3).contains(&moved),
                    "action on joint {i} ({}) moved it {moved:+.3} rad in the observation",
                    JOINTS[i].name
                );
            } else {
                assert!(
                    moved.abs() < 0.05,
                    "action on joint {i} ({}) moved joint {j} ({}) {moved:+.3} rad",
                    JOINTS[i].name,
                    JOINTS[j].name
                );
            }
        }
        // MuJoCo's own joint of that name, its qpos address looked up in the compiled model.
        let slot = &env.slots()[i];
        let model = slot.sim.model();
        let id = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, JOINTS[i].name)
            .unwrap();
        let adr = model.jnt_qposadr()[id] as usize;
        let q_mj = slot.sim.data().qpos()[adr];
        let q_ref = env.slots()[reference].sim.data().qpos()[adr];
        assert!(
            (0.15..0.3).contains(&(q_mj - q_ref)),
            "MuJoCo's {} moved {:+.3} rad",
            JOINTS[i].name,
            q_mj - q_ref
        );
    }
    assert!(
        pos(NUM_JOINTS, 0) - pos(reference, 0) < -0.15,
        "a negative action moves the joint the other way"
    );
    // The last action is observed as sent.
    for i in 0..NUM_JOINTS {
        assert_eq!(env.obs[i * PROPRIO_DIM + 49 + i], 1.0);
    }
}

#[test]
fn observation_of_an_upright_robot_at_rest() {
    let mut env = still_env(1);
    let zero = vec![0.0f32; NUM_JOINTS];
    for _ in 0..150 {
        env.step(&zero).unwrap();
    }
    let o = &env.obs[..PROPRIO_DIM];
    // Welded upright: no base rotation, gravity straight down in the base frame.
    for (k, v) in o[0..3].iter().enumerate() {
        assert!(v.abs() < 1e-6, "base angular velocity [{k}] = {v}");
    }
    assert!((o[5] + 1.0).abs() < 1e-6 && o[3].abs() < 1e-6 && o[4].abs() < 1e-6);
    assert_eq!(&o[6..9], &[0.0; 3], "zero command");
    // At rest near the default pose (the hanging limbs sag a little), no joint velocity.
    for j in 0..NUM_JOINTS {
        assert!(o[9 + j].abs() < 0.05, "joint {j} offset {}", o[9 + j]);
        assert!(o[29 + j].abs() < 1e-3, "joint {j} velocity {}", o[29 + j]);
        assert_eq!(o[49 + j], 0.0);
    }
}

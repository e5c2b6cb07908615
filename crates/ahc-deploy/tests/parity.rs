//! Train/deploy parity: the training env (`ahc_env::VecEnv`, walk and recover presets, noise
//! off, randomization as configured) is driven by a seeded random student on its own input
//! rows; the robot's raw state and command at every step are replayed through a
//! `PolicyRuntime` loaded from an exported bundle. Input rows and actions must be equal bit
//! for bit (same f32 code on the same machine: nothing is approximated), and the runtime's
//! targets must be the ones the simulator's PD tracked.

mod common;

use ahc_deploy::{Bundle, PolicyRuntime, RawState, export_bundle};
use ahc_env::{EnvConfig, VecEnv};
use ahc_sim::NUM_JOINTS;
use common::{random_student, temp_dir};

const ENVS: usize = 2;
const STEPS: usize = 150;

/// What the env saw and did at one step of one env.
struct Record {
    /// The step starts a new episode (the runtime resets).
    fresh: bool,
    raw: RawState,
    command: [f64; 3],
    row: Vec<f32>,
    action: Vec<f32>,
    /// Action delay of the episode [physics substeps].
    delay: usize,
    /// The PD target of the step's last substep, when the episode went on.
    q_target: Option<[f64; NUM_JOINTS]>,
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Runs the env for `STEPS` steps with the bundle's network and records every env's steps.
fn record(cfg: &EnvConfig, bundle: &Bundle, seed: u64) -> (Vec<Vec<Record>>, usize) {
    let mut env = VecEnv::new(cfg.clone(), ENVS, 1, seed).expect("env");
    let h = cfg.history_len * env.obs_dim();
    let d = env.obs_dim();
    let mut records: Vec<Vec<Record>> = (0..ENVS).map(|_| Vec::new()).collect();
    let mut fresh = [true; ENVS];
    let mut resets = 0;
    for _ in 0..STEPS {
        let mut actions = Vec::with_capacity(ENVS * NUM_JOINTS);
        for i in 0..ENVS {
            let mut row = env.history[i * h..(i + 1) * h].to_vec();
            row.extend_from_slice(&env.obs[i * d..(i + 1) * d]);
            let action = bundle.spec.forward(&row);
            actions.extend_from_slice(&action);
            let slot = &env.slots()[i];
            records[i].push(Record {
                fresh: fresh[i],
                raw: RawState::from_robot_state(slot.sim.state()),
                command: slot.command,
                row,
                action,
                delay: slot.randomization.as_ref().expect("sampled").delay_substeps,
                q_target: None,
            });
        }
        env.step(&actions).expect("step");
        for i in 0..ENVS {
            fresh[i] = env.terminated[i] || env.truncated[i];
            if fresh[i] {
                resets += 1;
            } else if let Some(r) = records[i].last_mut() {
                r.q_target = Some(env.slots()[i].sim.state().q_target);
            }
        }
    }
    (records, resets)
}

/// Replays one env's records; returns how many targets were checked against the simulator.
fn replay(bundle: &Bundle, records: &[Record], decimation: usize, env: usize) -> usize {
    let mut rt = PolicyRuntime::new(bundle);
    let mut episode_targets: Vec<[f64; NUM_JOINTS]> = Vec::new();
    let mut checked = 0;
    for (t, r) in records.iter().enumerate() {
        if r.fresh {
            rt.reset();
            episode_targets.clear();
        }
        let targets = *rt.step(&r.raw, r.command).expect("valid state");
        assert_eq!(
            bits(rt.input_row()),
            bits(&r.row),
            "env {env} step {t}: input row differs"
        );
        assert_eq!(
            bits(rt.action()),
            bits(&r.action),
            "env {env} step {t}: action differs"
        );
        episode_targets.push(targets);
        // The simulator's last substep tracks the target of `back` policy steps ago.
        let last = decimation - 1;
        let back = if r.delay > last {
            (r.delay - last).div_ceil(decimation)
        } else {
            0
        };
        if let Some(q_target) = r.q_target
            && back < episode_targets.len()
        {
            let want = episode_targets[episode_targets.len() - 1 - back];
            assert_eq!(
                q_target, want,
                "env {env} step {t}: simulator PD target vs runtime (delay {} substeps)",
                r.delay
            );
            checked += 1;
        }
    }
    checked
}

/// Checks one task's parity; returns the episode resets and the steps that started with the
/// pelvis tilted more than 25 degrees (uprightness below 0.9).
fn check_task(mut cfg: EnvConfig, seed: u64, tag: &str) -> (usize, usize) {
    cfg.obs_noise.enabled = false;
    let spec = random_student(seed);
    let dir = temp_dir(tag);
    let bundle = export_bundle(spec.clone(), &cfg, &dir).expect("export");
    assert_eq!(bundle.spec, spec, "policy.json round-trips exactly");
    let (records, resets) = record(&cfg, &bundle, seed);
    let mut checked = 0;
    for (i, r) in records.iter().enumerate() {
        checked += replay(&bundle, r, cfg.sim.decimation, i);
    }
    let max_action = records
        .iter()
        .flatten()
        .flat_map(|r| r.action.iter())
        .fold(0.0f32, |m, a| m.max(a.abs()));
    println!(
        "{tag}: {} steps x {ENVS} envs bit-identical, {resets} episode resets, {checked} PD \
         targets checked, max |action| {max_action:.3}",
        STEPS
    );
    assert!(max_action > 0.3, "actions too small to mean anything");
    assert!(
        checked >= STEPS / 2,
        "only {checked} targets checked against the simulator"
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
    let tilted = records
        .iter()
        .flatten()
        .filter(|r| {
            -ahc_sim::math::quat_rotate_inverse(&r.raw.base_quat, &[0.0, 0.0, -1.0])[2] < 0.9
        })
        .count();
    (resets, tilted)
}

#[test]
fn walk_env_and_runtime_agree_bit_for_bit() {
    let (resets, _) = check_task(EnvConfig::walk(), 7, "parity-walk");
    // A random student falls: the replay crosses episode boundaries.
    assert!(
        resets >= 1,
        "no episode ended: the reset path is not exercised"
    );
}

#[test]
fn recover_env_and_runtime_agree_bit_for_bit() {
    check_task(EnvConfig::recover(), 8, "parity-recover");
}

#[test]
fn pd_500hz_env_and_runtime_agree_bit_for_bit() {
    let mut cfg = EnvConfig::walk();
    cfg.sim = ahc_sim::SimConfig::pd_500hz();
    check_task(cfg, 9, "parity-500hz");
}

/// `sim.upright_action_scale` (with the shin band): the runtime takes the scale of the
/// posture from the IMU's gravity and the joint encoders as the simulator does (a random student falls from standing, so its steps
/// cross the band).
#[test]
fn posture_dependent_action_scale_env_and_runtime_agree_bit_for_bit() {
    let mut cfg = EnvConfig::walk();
    cfg.sim.action_scale = 1.0;
    cfg.sim.upright_action_scale = Some(0.25);
    cfg.sim.upright_shin_band = Some([0.3, 0.6]);
    let (resets, tilted) = check_task(cfg, 10, "parity-upright");
    assert!(
        resets >= 1 && tilted >= 10,
        "{resets} resets, {tilted} tilted steps"
    );
}

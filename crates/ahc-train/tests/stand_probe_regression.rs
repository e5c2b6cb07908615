//! Learning regression check (issue 13): the shipped standing teacher (`policies/stand-probe`,
//! trained to 99 % time-outs) still stands in today's simulator and env. A change to the
//! physics, the PD law, the observation layout or scales, the normalizers, the network or the
//! checkpoint loading that breaks what the policy learned makes it fall, and this fails.
//!
//! Budget: 32 envs x 1000 policy steps (20 s) of the deterministic (mean) policy on the run's
//! own config, about 3e4 env steps. Threshold: at least 28 of the 32 envs (87.5 %) stay up for
//! the whole 20 s; at training's end the stochastic policy timed out in 99 % of episodes, and
//! an untrained policy (or a zero action) falls within 1.4 s.

use std::path::PathBuf;

use ahc_env::VecEnv;
use ahc_rl::teacher_env::write_actor_rows;
use ahc_train::teacher_policy::TeacherPolicy;

#[test]
fn the_shipped_standing_teacher_still_stands_for_20_s() {
    let run = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../policies/stand-probe");
    let policy = TeacherPolicy::load(&run).unwrap();
    let n = 32;
    let mut env = VecEnv::new(policy.cfg.env.clone(), n, 0, 1).unwrap();
    let mut rows = Vec::new();
    let mut fell = vec![false; n];
    for _ in 0..1000 {
        write_actor_rows(&env.history, &env.obs, &env.privileged, n, &mut rows);
        let actions = policy.mean(&rows);
        env.step(&actions).unwrap();
        for (i, f) in fell.iter_mut().enumerate() {
            *f |= env.terminated[i];
        }
    }
    let stood = fell.iter().filter(|f| !**f).count();
    assert!(
        stood >= 28,
        "only {stood} of {n} envs stood for 20 s with the shipped standing teacher"
    );
}

//! PPO with the burn teacher network (history encoder, actor, critic, running normalizers, Adam
//! with gradient clipping, the shared PPO loss) learns the point-mass reaching task of
//! `ahc-rl/examples/point_mass` within a stated budget. The linear-policy test in ahc-rl checks
//! the PPO driver alone; this one checks the network side of the teacher.
//!
//! The actor sees a 2-step history (the previous two observations, through the encoder) and
//! the current observation; the critic sees the observation and the distance to the target.
//!
//! Budget: 64 envs x 32 steps x 60 iterations = 122,880 steps; encoder 32 -> 8, actor and
//! critic 64-64 (ELU).
//! Threshold: the mean distance over the last 20 steps of a 100-step rollout of the mean
//! policy drops below 0.1 m and under half of the untrained policy's (about 0.5 m).

#[path = "../../ahc-rl/examples/point_mass/env.rs"]
mod env;

use ahc_nn::NetConfig;
use ahc_rl::env::VecEnvironment;
use ahc_rl::ppo::{ActorCritic, Ppo, PpoConfig};
use ahc_train::teacher_ac::{TeacherAc, teacher};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

const D: usize = 4;
const HISTORY: usize = 2;

/// The point mass with a short observation history for the teacher's encoder.
struct WithHistory {
    inner: env::PointMass,
    /// `[N, HISTORY * D]`, oldest first.
    history: Vec<f32>,
    actor: Vec<f32>,
    critic: Vec<f32>,
}

impl WithHistory {
    fn new(n: usize, seed: u64) -> Self {
        let mut e = Self {
            inner: env::PointMass::new(n, seed),
            history: vec![0.0; n * HISTORY * D],
            actor: Vec::new(),
            critic: Vec::new(),
        };
        e.rebuild();
        e
    }

    fn rebuild(&mut self) {
        let n = self.inner.num_envs();
        let obs = self.inner.actor_obs();
        self.actor.clear();
        self.critic.clear();
        for i in 0..n {
            self.actor
                .extend_from_slice(&self.history[i * HISTORY * D..(i + 1) * HISTORY * D]);
            let x = &obs[i * D..(i + 1) * D];
            self.actor.extend_from_slice(x);
            self.critic.extend_from_slice(x);
            self.critic.push(x[0].hypot(x[1]));
        }
    }
}

impl VecEnvironment for WithHistory {
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    fn actor_obs_dim(&self) -> usize {
        (HISTORY + 1) * D
    }
    fn critic_obs_dim(&self) -> usize {
        D + 1
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn group_names(&self) -> Vec<String> {
        self.inner.group_names()
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.history.fill(0.0);
        self.rebuild();
    }
    fn step(&mut self, actions: &[f32]) -> Result<(), String> {
        let n = self.inner.num_envs();
        let before = self.inner.actor_obs().to_vec();
        self.inner.step(actions)?;
        for i in 0..n {
            let h = &mut self.history[i * HISTORY * D..(i + 1) * HISTORY * D];
            if self.inner.truncated()[i] {
                h.fill(0.0); // a new episode starts with an empty history
            } else {
                h.copy_within(D.., 0);
                h[(HISTORY - 1) * D..].copy_from_slice(&before[i * D..(i + 1) * D]);
            }
        }
        self.rebuild();
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        &self.actor
    }
    fn critic_obs(&self) -> &[f32] {
        &self.critic
    }
    fn rewards(&self) -> &[f32] {
        self.inner.rewards()
    }
    fn terminated(&self) -> &[bool] {
        self.inner.terminated()
    }
    fn truncated(&self) -> &[bool] {
        self.inner.truncated()
    }
}

/// Mean distance over the last 20 of 100 steps of the mean policy, 64 fresh envs.
fn evaluate(ac: &mut TeacherAc, seed: u64) -> f64 {
    let mut env = WithHistory::new(64, seed);
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    let mut sum = 0.0;
    for step in 0..99 {
        let (a, c) = (env.actor_obs().to_vec(), env.critic_obs().to_vec());
        let out = ac.act(&a, &c, &mut rng);
        env.step(&out.mean).unwrap();
        if step >= 79 {
            sum += env.inner.mean_distance();
        }
    }
    sum / 20.0
}

#[test]
fn ppo_with_the_burn_teacher_learns_point_mass_reaching() {
    let mut env = WithHistory::new(64, 1);
    // Small layers: the task is easy and the test should take seconds, not minutes.
    let net = NetConfig {
        encoder_hidden: vec![32],
        latent_dim: 8,
        actor_hidden: vec![64, 64],
        critic_hidden: vec![64, 64],
        ..NetConfig::cpu()
    };
    let cfg = PpoConfig {
        entropy_coef: 0.0,
        ..PpoConfig::default()
    };
    let mut ac = teacher(
        &net,
        HISTORY * D,
        D,
        env.critic_obs_dim(),
        2,
        1,
        cfg.max_grad_norm,
        0,
    );
    let before = evaluate(&mut ac, 99);
    let mut ppo = Ppo::new(cfg, &env);
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for _ in 0..60 {
        let st = ppo.iteration(&mut env, &mut ac, &mut rng).unwrap();
        assert!(st.kl.is_finite() && st.value_loss[0].is_finite());
    }
    let after = evaluate(&mut ac, 99);
    eprintln!("mean final distance: {before:.3} m -> {after:.3} m");
    assert!(
        after < 0.1 && after < 0.5 * before,
        "mean final distance {after:.3} m (before training {before:.3} m)"
    );
}

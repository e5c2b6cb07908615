//! PPO learns the point-mass reaching task (examples/point_mass) within a stated budget.
//!
//! The actor-critic here is linear with hand-written gradients (the optimal policy of the task
//! is a linear PD law, so a linear policy can represent it): it exercises the PPO driver (rollout
//! storage, GAE, advantage normalization, shuffled minibatches, clipped surrogate, adaptive
//! learning rate) without a neural-network library in the loop.
//!
//! Budget: 64 envs x 32 steps x 40 iterations = 81,920 steps (about 2 s). Threshold: the mean
//! distance to the target over the last 20 steps of a 100-step rollout of the mean policy drops
//! below 0.05 m (about 0.5 m for the initial zero-mean policy; measured after training: 0.003 m).
//! The critic sees the distance as a feature besides the observation: the return is about
//! proportional to it, and a critic linear in the observation alone leaves PPO too noisy a
//! baseline to learn from in this budget (tried: it does not get below 0.3 m).

#[path = "../examples/point_mass/env.rs"]
mod env;

use ahc_rl::env::VecEnvironment;
use ahc_rl::ppo::{ActOut, ActorCritic, Minibatch, Ppo, PpoConfig, UpdateStats};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

const D: usize = 4;
const A: usize = 2;

/// mean = W x + b, log std per action; V = u . [x, |error|] + c. Parameters flattened for Adam.
struct LinearAc {
    p: Vec<f64>, // W [A*D], b [A], log_std [A], u [D + 1], c [1]
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

const W: usize = 0;
const B: usize = A * D;
const LS: usize = B + A;
const U: usize = LS + A;
const C: usize = U + D + 1;
const NP: usize = C + 1;

impl LinearAc {
    fn new() -> Self {
        let mut p = vec![0.0; NP];
        for a in 0..A {
            p[LS + a] = (0.5f64).ln();
        }
        Self {
            p,
            m: vec![0.0; NP],
            v: vec![0.0; NP],
            t: 0,
        }
    }
    fn mean(&self, x: &[f32]) -> [f64; A] {
        std::array::from_fn(|a| {
            self.p[B + a]
                + (0..D)
                    .map(|d| self.p[W + a * D + d] * f64::from(x[d]))
                    .sum::<f64>()
        })
    }
    /// Critic features: the observation and the distance to the target (the return is about
    /// proportional to it, which a linear function of the observation alone cannot express).
    fn features(x: &[f32]) -> [f64; D + 1] {
        std::array::from_fn(|d| {
            if d < D {
                f64::from(x[d])
            } else {
                f64::from(x[0]).hypot(f64::from(x[1]))
            }
        })
    }
    fn value(&self, x: &[f32]) -> f64 {
        let f = Self::features(x);
        self.p[C] + (0..=D).map(|d| self.p[U + d] * f[d]).sum::<f64>()
    }
    fn log_prob(&self, mean: &[f64; A], a: &[f32]) -> f64 {
        (0..A)
            .map(|k| {
                let ls = self.p[LS + k];
                let z = (f64::from(a[k]) - mean[k]) / ls.exp();
                -0.5 * z * z - ls - 0.5 * (2.0 * std::f64::consts::PI).ln()
            })
            .sum()
    }
    fn adam(&mut self, g: &[f64], lr: f64) {
        self.t += 1;
        let (b1, b2) = (0.9f64, 0.999f64);
        for i in 0..NP {
            self.m[i] = b1 * self.m[i] + (1.0 - b1) * g[i];
            self.v[i] = b2 * self.v[i] + (1.0 - b2) * g[i] * g[i];
            let mh = self.m[i] / (1.0 - b1.powi(self.t));
            let vh = self.v[i] / (1.0 - b2.powi(self.t));
            self.p[i] -= lr * mh / (vh.sqrt() + 1e-8);
        }
    }
}

impl ActorCritic for LinearAc {
    type Error = String;
    fn act(&mut self, obs: &[f32], _critic: &[f32], rng: &mut dyn rand::RngCore) -> ActOut {
        let n = obs.len() / D;
        let mut out = ActOut {
            actions: vec![],
            mean: vec![],
            log_prob: vec![],
            values: vec![],
        };
        for i in 0..n {
            let x = &obs[i * D..(i + 1) * D];
            let mean = self.mean(x);
            let a: Vec<f32> = (0..A)
                .map(|k| {
                    // Box-Muller
                    let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-12), rng.random());
                    let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                    (mean[k] + self.p[LS + k].exp() * z) as f32
                })
                .collect();
            out.log_prob.push(self.log_prob(&mean, &a) as f32);
            out.mean.extend(mean.iter().map(|m| *m as f32));
            out.actions.extend(a);
            out.values.push(self.value(x) as f32);
        }
        out
    }
    fn values(&mut self, critic: &[f32]) -> Vec<f32> {
        critic.chunks(D).map(|x| self.value(x) as f32).collect()
    }
    fn update(&mut self, mb: &Minibatch, cfg: &PpoConfig, lr: f64) -> Result<UpdateStats, String> {
        let m = mb.advantages.len();
        let mut g = vec![0.0; NP];
        let (mut surr, mut vloss, mut kl) = (0.0, 0.0, 0.0);
        for i in 0..m {
            let x = &mb.actor_obs[i * D..(i + 1) * D];
            let a = &mb.actions[i * A..(i + 1) * A];
            let mean = self.mean(x);
            let lp = self.log_prob(&mean, a);
            let ratio = (lp - f64::from(mb.old_log_prob[i])).exp();
            let adv = f64::from(mb.advantages[i]);
            let clipped = ratio.clamp(1.0 - f64::from(cfg.clip), 1.0 + f64::from(cfg.clip));
            surr += -(ratio * adv).min(clipped * adv);
            let active = !((adv > 0.0 && ratio > 1.0 + f64::from(cfg.clip))
                || (adv < 0.0 && ratio < 1.0 - f64::from(cfg.clip)));
            if active {
                for k in 0..A {
                    let s2 = (2.0 * self.p[LS + k]).exp();
                    let diff = f64::from(a[k]) - mean[k];
                    let dmean = -ratio * adv * diff / s2 / m as f64;
                    g[B + k] += dmean;
                    for d in 0..D {
                        g[W + k * D + d] += dmean * f64::from(x[d]);
                    }
                    g[LS + k] += -ratio * adv * (diff * diff / s2 - 1.0) / m as f64;
                }
            }
            // KL(old || new) of diagonal Gaussians with shared std: sum (mu_old - mu)^2 / (2 s^2).
            for k in 0..A {
                let s2 = (2.0 * self.p[LS + k]).exp();
                kl += (f64::from(mb.old_mean[i * A + k]) - mean[k]).powi(2) / (2.0 * s2) / m as f64;
            }
            let v = self.value(x);
            let err = v - f64::from(mb.returns[i]);
            vloss += err * err / m as f64;
            let gv = 2.0 * f64::from(cfg.value_coef) * err / m as f64;
            g[C] += gv;
            let f = Self::features(x);
            for d in 0..=D {
                g[U + d] += gv * f[d];
            }
        }
        for k in 0..A {
            g[LS + k] -= f64::from(cfg.entropy_coef);
        }
        self.adam(&g, lr);
        Ok(UpdateStats {
            surrogate_loss: surr / m as f64,
            value_loss: vec![vloss],
            entropy: 0.0,
            kl,
            undone: false,
        })
    }
}

/// Mean distance to the target after one episode (100 steps) of the mean policy.
fn evaluate(ac: &LinearAc, seed: u64) -> f64 {
    let mut env = env::PointMass::new(64, seed);
    let mut sum = 0.0;
    for step in 0..99 {
        let obs = env.actor_obs().to_vec();
        let actions: Vec<f32> = obs
            .chunks(D)
            .flat_map(|x| ac.mean(x).map(|m| m as f32))
            .collect();
        env.step(&actions).unwrap();
        if step >= 79 {
            sum += env.mean_distance();
        }
    }
    sum / 20.0
}

#[test]
fn ppo_learns_point_mass_reaching_within_budget() {
    let mut env = env::PointMass::new(64, 1);
    let mut ac = LinearAc::new();
    let before = evaluate(&ac, 99);
    // The paper's PPO settings (adaptive lr from 1e-3, 5 epochs x 4 minibatches), no entropy bonus.
    let cfg = PpoConfig {
        entropy_coef: 0.0,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, &env);
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for _ in 0..40 {
        let st = ppo.iteration(&mut env, &mut ac, &mut rng).unwrap();
        assert!(st.kl.is_finite() && st.value_loss[0].is_finite());
    }
    let after = evaluate(&ac, 99);
    assert!(
        after < 0.05,
        "mean final distance {after:.3} m (before training {before:.3} m)"
    );
    assert!(after < 0.5 * before, "{after} vs {before}");
}

#[test]
fn positive_advantage_raises_the_probability_of_the_action() {
    // One sample: obs (1, 0, 0, 0), action (1, 0) taken with positive advantage: the update
    // must raise the mean of action 0 for this obs, i.e. W[0] and b[0] go up.
    let mut ac = LinearAc::new();
    let x = [1.0f32, 0.0, 0.0, 0.0];
    let mean = ac.mean(&x);
    let a = [1.0f32, 0.0];
    let lp = ac.log_prob(&mean, &a) as f32;
    let mb = Minibatch {
        actor_obs: x.to_vec(),
        critic_obs: x.to_vec(),
        actions: a.to_vec(),
        old_log_prob: vec![lp],
        old_mean: vec![0.0, 0.0],
        advantages: vec![1.0],
        returns: vec![0.0],
        old_values: vec![0.0],
        kl_weight: Vec::new(),
    };
    ac.update(&mb, &PpoConfig::default(), 1e-2).unwrap();
    assert!(ac.p[0] > 0.0 && ac.p[8] > 0.0);
}

struct Bandit {
    obs: Vec<f32>,
    rewards: Vec<f32>,
    t: Vec<bool>,
    u: Vec<bool>,
    k: usize,
}
impl Bandit {
    /// 16 contexts, nothing collected yet.
    fn new() -> Self {
        Self {
            obs: vec![0.0; 16 * D],
            rewards: vec![0.0; 16],
            t: vec![false; 16],
            u: vec![false; 16],
            k: 0,
        }
    }
}
impl VecEnvironment for Bandit {
    fn num_envs(&self) -> usize {
        16
    }
    fn actor_obs_dim(&self) -> usize {
        D
    }
    fn critic_obs_dim(&self) -> usize {
        D
    }
    fn action_dim(&self) -> usize {
        A
    }
    fn group_names(&self) -> Vec<String> {
        vec!["r".into()]
    }
    fn reset(&mut self) {}
    fn step(&mut self, a: &[f32]) -> Result<(), String> {
        self.k += 1;
        for i in 0..16 {
            let x = self.obs[i * D];
            self.rewards[i] = -((a[2 * i] - 0.5 - x).powi(2) + (a[2 * i + 1] + 0.3).powi(2));
            self.u[i] = self.k.is_multiple_of(10);
            self.obs[i * D] = (((self.k * 7919 + i * 104729) % 1000) as f32 / 500.0) - 1.0;
        }
        Ok(())
    }
    fn actor_obs(&self) -> &[f32] {
        &self.obs
    }
    fn critic_obs(&self) -> &[f32] {
        &self.obs
    }
    fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    fn terminated(&self) -> &[bool] {
        &self.t
    }
    fn truncated(&self) -> &[bool] {
        &self.u
    }
}

/// A contextual bandit: reward -(a0 - 0.5 - x)^2 - (a1 + 0.3)^2 for a context x in [-1, 1]; the
/// optimum is b = (0.5, -0.3) and W[0][0] = 1.
#[test]
fn ppo_solves_a_contextual_bandit() {
    let mut env = Bandit::new();
    let mut ac = LinearAc::new();
    let mut ppo = Ppo::new(
        PpoConfig {
            entropy_coef: 0.0,
            ..PpoConfig::default()
        },
        &env,
    );
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for _ in 0..30 {
        ppo.iteration(&mut env, &mut ac, &mut rng).unwrap();
    }
    assert!(
        (ac.p[8] - 0.5).abs() < 0.1 && (ac.p[9] + 0.3).abs() < 0.1 && (ac.p[0] - 1.0).abs() < 0.2
    );
}

/// `ppo.symmetry` on an env without mirror maps is an error that names the key, at the first
/// iteration, before anything is collected.
#[test]
fn symmetry_without_mirror_maps_is_an_error() {
    let mut env = Bandit::new();
    let mut ac = LinearAc::new();
    let before = ac.p.clone();
    let cfg = PpoConfig {
        symmetry: true,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, &env);
    let e = ppo
        .iteration(&mut env, &mut ac, &mut Pcg64Mcg::seed_from_u64(5))
        .err()
        .expect("an error");
    assert!(
        e.contains("ppo.symmetry") && e.contains("no mirror maps"),
        "{e}"
    );
    assert_eq!(ac.p, before, "nothing was learned");
    assert_eq!(env.k, 0, "nothing was collected");
}

/// `max_kl` (issue 13): with a rate far too high every minibatch step moves the policy a lot;
/// without the early stop all 20 steps run and the KL grows past the bound, with it the
/// iteration ends at the first minibatch whose KL exceeds the bound.
#[test]
fn max_kl_stops_an_iteration_that_moves_the_policy_too_far() {
    let run = |max_kl: f64| {
        let mut env = env::PointMass::new(64, 1);
        let mut ac = LinearAc::new();
        let cfg = PpoConfig {
            entropy_coef: 0.0,
            adaptive_lr: false,
            learning_rate: 0.5,
            max_kl,
            ..PpoConfig::default()
        };
        let mut ppo = Ppo::new(cfg, &env);
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        ppo.iteration(&mut env, &mut ac, &mut rng).unwrap()
    };
    let free = run(0.0);
    assert_eq!(free.updates, 20);
    assert!(
        free.max_kl > 0.05,
        "the rate did not move the policy: {}",
        free.max_kl
    );
    let bounded = run(0.05);
    assert!(
        bounded.updates < 20,
        "no early stop at KL {}",
        bounded.max_kl
    );
    assert!(bounded.max_kl > 0.05);
}

/// `LinearAc` whose `update` reports "taken back" on the calls listed.
struct Undoing {
    ac: LinearAc,
    calls: usize,
    undo_at: Vec<usize>,
}
impl ActorCritic for Undoing {
    type Error = String;
    fn act(&mut self, obs: &[f32], critic: &[f32], rng: &mut dyn rand::RngCore) -> ActOut {
        self.ac.act(obs, critic, rng)
    }
    fn values(&mut self, critic: &[f32]) -> Vec<f32> {
        self.ac.values(critic)
    }
    fn update(&mut self, mb: &Minibatch, cfg: &PpoConfig, lr: f64) -> Result<UpdateStats, String> {
        self.calls += 1;
        let mut u = self.ac.update(mb, cfg, lr)?;
        u.undone = self.undo_at.contains(&self.calls);
        Ok(u)
    }
}

/// The back-off of `max_kl` at a fixed rate: an iteration whose step was taken back halves the
/// rate for the next one (without it the next iteration retries the same step from the same
/// state), and clean iterations grow it back by 1.5 up to the configured rate.
#[test]
fn a_step_taken_back_halves_the_fixed_rate_until_clean_iterations_restore_it() {
    let mut env = env::PointMass::new(64, 1);
    let cfg = PpoConfig {
        adaptive_lr: false,
        learning_rate: 1e-3,
        max_kl: 1e9,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, &env);
    // Iteration 1: 20 steps, iteration 2 stops at its 2nd call (21 + 1), 3 at its first (23).
    let mut ac = Undoing {
        ac: LinearAc::new(),
        calls: 0,
        undo_at: vec![22, 23],
    };
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    let mut rates = Vec::new();
    for _ in 0..6 {
        let st = ppo.iteration(&mut env, &mut ac, &mut rng).unwrap();
        rates.push(st.learning_rate);
    }
    let want = [1e-3, 1e-3, 5e-4, 2.5e-4, 3.75e-4, 5.625e-4];
    assert!(
        rates.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{rates:?}"
    );
    assert_eq!(ac.calls, 20 + 2 + 1 + 3 * 20);
    assert!((ppo.learning_rate - 5.625e-4 * 1.5).abs() < 1e-12);
}

/// `learning_rate_schedule`: at each pair's iteration the fixed rate becomes the pair's and
/// stays so; a step taken back halves it and clean iterations grow it back to the rate in
/// force, not to `learning_rate`.
#[test]
fn a_rate_schedule_steps_the_fixed_rate_at_its_iterations() {
    let cfg = PpoConfig {
        adaptive_lr: false,
        learning_rate: 1e-3,
        learning_rate_schedule: vec![(2, 2.5e-4), (4, 5e-4)],
        max_kl: 1e9,
        ..PpoConfig::default()
    };
    cfg.validate().unwrap();
    let at: Vec<f64> = (0..6).map(|i| cfg.learning_rate_at(i)).collect();
    assert_eq!(at, [1e-3, 1e-3, 2.5e-4, 2.5e-4, 5e-4, 5e-4]);
    let mut env = env::PointMass::new(64, 1);
    let mut ppo = Ppo::new(cfg, &env);
    // Iterations 0-3 take 20 steps each; iteration 4's first step (call 81) is taken back.
    let mut ac = Undoing {
        ac: LinearAc::new(),
        calls: 0,
        undo_at: vec![81],
    };
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    let mut rates = Vec::new();
    for it in 0..8 {
        ppo.schedule(it);
        rates.push(
            ppo.iteration(&mut env, &mut ac, &mut rng)
                .unwrap()
                .learning_rate,
        );
    }
    let want = [1e-3, 1e-3, 2.5e-4, 2.5e-4, 5e-4, 2.5e-4, 3.75e-4, 5e-4];
    assert!(
        rates.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{rates:?}"
    );
}

/// A schedule with iterations out of order, a rate of 0, or beside the KL rule is refused,
/// naming the key.
#[test]
fn a_bad_rate_schedule_is_refused() {
    let with = |schedule: Vec<(u64, f64)>, adaptive_lr: bool| PpoConfig {
        adaptive_lr,
        learning_rate_schedule: schedule,
        ..PpoConfig::default()
    };
    for (cfg, says) in [
        (
            with(vec![(5, 1e-4), (5, 2e-4)], false),
            "iterations increasing",
        ),
        (with(vec![(5, 0.0)], false), "each rate > 0"),
        (with(vec![(5, f64::NAN)], false), "each rate > 0"),
        (with(vec![(5, 1e-4)], true), "adaptive_lr = false"),
    ] {
        let e = cfg.validate().expect_err("refused");
        assert!(
            e.contains("ppo.learning_rate_schedule") && e.contains(says),
            "{e}"
        );
    }
    with(vec![(0, 1e-4), (10, 5e-5)], false).validate().unwrap();
}

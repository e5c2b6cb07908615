//! What every PPO actor-critic of ahc shares, whatever its networks: sampling actions from the
//! diagonal Gaussian with the run's seeded generator, and the loss of one minibatch.
//!
//! # Loss (per minibatch, `M` samples, `G` critics)
//! `ratio = exp(log pi(a) - log pi_old(a))`,
//! `L = -mean(min(ratio A, clip(ratio, 1 -+ eps) A)) + c_v sum_g mean(max((V_g - R_g)^2,
//! (V_old + clip(V_g - V_old, -+eps) - R_g)^2)) - c_e H(pi)`; the reported KL is the mean
//! over the rows of weight 1 in `Minibatch::kl_weight` (all rows when it is empty).

use ahc_nn::gaussian;
use ahc_rl::ppo::{Minibatch, PpoConfig, UpdateStats};
use burn::prelude::*;
use rand::Rng;

use crate::tensors::{t1, t2, vals};

/// A standard normal sample (Box-Muller) from the run's generator.
pub fn standard_normal(rng: &mut (impl Rng + ?Sized)) -> f32 {
    let u1: f64 = rng.random::<f64>().max(1e-12);
    let u2: f64 = rng.random();
    ((-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()) as f32
}

/// Actions `mean + exp(log_std) z` `[N, A]` and their log-probabilities `[N]`.
pub fn sample_actions(
    mean: &[f32],
    log_std: &[f32],
    rng: &mut dyn rand::RngCore,
) -> (Vec<f32>, Vec<f32>) {
    let a = log_std.len();
    let n = mean.len() / a;
    let mut actions = vec![0.0f32; n * a];
    let mut log_prob = vec![0.0f32; n];
    for i in 0..n {
        let mut lp = 0.0f32;
        for k in 0..a {
            let z = standard_normal(rng);
            actions[i * a + k] = mean[i * a + k] + log_std[k].exp() * z;
            lp += -0.5 * z * z - log_std[k] - gaussian::HALF_LN_2PI;
        }
        log_prob[i] = lp;
    }
    (actions, log_prob)
}

/// The minibatch loss `[1]` (to backpropagate) and its parts for the log.
///
/// `mean [M, A]` and `log_std [A]` come from the actor, `values [M, G]` from the critics, all on
/// the autodiff device; `rollout_log_std` is the actor's log std during the rollout (for the KL).
pub fn ppo_loss(
    mean: Tensor<2>,
    log_std: Tensor<1>,
    values: Tensor<2>,
    mb: &Minibatch,
    cfg: &PpoConfig,
    rollout_log_std: &[f32],
) -> (Tensor<1>, UpdateStats) {
    let dev = mean.device();
    let [m, a] = mean.dims();
    let [_, groups] = values.dims();
    let lp = gaussian::log_prob(mean.clone(), log_std.clone(), t2(&mb.actions, m, a, &dev));
    let ratio = (lp - t1(&mb.old_log_prob, &dev)).exp(); // [M]
    let adv = t1(&mb.advantages, &dev); // [M]
    let s1 = ratio.clone() * adv.clone();
    let s2 = ratio.clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
    let surrogate = -s1.min_pair(s2).mean(); // [1]

    let returns = t2(&mb.returns, m, groups, &dev);
    let old_v = t2(&mb.old_values, m, groups, &dev);
    let err = (values.clone() - returns.clone()).square(); // [M, G]
    let per_group = if cfg.clipped_value_loss {
        let clipped = old_v.clone() + (values - old_v).clamp(-cfg.clip, cfg.clip);
        err.max_pair((clipped - returns).square()).mean_dim(0) // [1, G]
    } else {
        err.mean_dim(0)
    };
    let value_loss = per_group.clone().sum(); // [1]
    let entropy = gaussian::entropy(log_std.clone()); // [1]
    let loss = surrogate.clone() + value_loss.mul_scalar(cfg.value_coef)
        - entropy.clone().mul_scalar(cfg.entropy_coef);

    let kl_rows = gaussian::kl(
        t2(&mb.old_mean, m, a, &dev),
        t1(rollout_log_std, &dev),
        mean.detach(),
        log_std.detach(),
    ); // [M]
    let kl = if mb.kl_weight.is_empty() {
        kl_rows.mean()
    } else {
        let w = t1(&mb.kl_weight, &dev);
        let total = mb.kl_weight.iter().sum::<f32>().max(f32::MIN_POSITIVE);
        (kl_rows * w).sum().div_scalar(total)
    };
    let stats = UpdateStats {
        surrogate_loss: f64::from(vals(surrogate)[0]),
        value_loss: vals(per_group).into_iter().map(f64::from).collect(),
        entropy: f64::from(vals(entropy)[0]),
        kl: f64::from(vals(kl)[0]),
        undone: false,
    };
    (loss, stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two rows, one action: row 0's rollout mean equals the current mean (KL 0), row 1's is 1
    /// away at std 1 (KL 0.5). All rows weigh in without `kl_weight`; with `[1, 0]` only row 0.
    #[test]
    fn the_kl_is_the_mean_over_the_rows_of_weight_one() {
        let dev = ahc_nn::device();
        let mut mb = Minibatch {
            actor_obs: vec![0.0; 2],
            critic_obs: vec![0.0; 2],
            actions: vec![0.0, 0.0],
            old_log_prob: vec![0.0, 0.0],
            old_mean: vec![0.0, 1.0],
            advantages: vec![1.0, 1.0],
            returns: vec![0.0, 0.0],
            old_values: vec![0.0, 0.0],
            kl_weight: Vec::new(),
        };
        let kl = |mb: &Minibatch| {
            let (_, stats) = ppo_loss(
                t2(&[0.0, 0.0], 2, 1, &dev),
                t1(&[0.0], &dev),
                t2(&[0.0, 0.0], 2, 1, &dev),
                mb,
                &PpoConfig::default(),
                &[0.0],
            );
            stats.kl
        };
        assert!((kl(&mb) - 0.25).abs() < 1e-6, "{}", kl(&mb));
        mb.kl_weight = vec![1.0, 0.0];
        assert!(kl(&mb).abs() < 1e-6, "{}", kl(&mb));
    }
}

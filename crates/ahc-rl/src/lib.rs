//! ahc-rl: the learning algorithms of AHC that are plain arithmetic over rollouts and gradient
//! vectors (no neural-network library and no simulator inside, so each is tested against
//! hand-worked numbers; the G1 tasks implement [`env::VecEnvironment`] in ahc-train).
//!
//! - [`env`]: the [`env::VecEnvironment`] trait trainers program against.
//! - [`storage`]: the rollout buffer of one PPO iteration, `[T, N, ...]`.
//! - [`gae`]: generalized advantage estimation per reward group, time-outs bootstrapped.
//! - [`advantage`]: the multi-critic advantage `A = sum_i w_i (A_i - mean_i) / std_i`.
//! - [`mirror`]: symmetry augmentation: each minibatch with its left-right mirror image.
//! - [`ppo`]: the PPO driver over any [`ppo::ActorCritic`] (rollout, GAE, minibatches, adaptive lr).
//! - [`pcgrad`]: gradient surgery between the walk and recovery gradients (Yu et al. 2020; the
//!   paper's one-sided random variant and the symmetric one).

pub mod advantage;
pub mod env;
pub mod gae;
pub mod mirror;
pub mod pcgrad;
pub mod ppo;
pub mod storage;

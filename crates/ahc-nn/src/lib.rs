//! # ahc-nn: the neural networks of AHC on burn 0.22 (flex CPU backend by default)
//!
//! Crate map (shapes: `B` batch, `A` actions, `K` experts, `N` critics):
//!
//! - [`backend`]: devices. burn 0.22 has no backend type parameter: the device carries the
//!   backend. [`device()`] is `flex` (CPU), [`autodiff_device()`] the same for training;
//!   [`device_named`] opens `"cuda:N"` with the `cuda` feature.
//! - [`config`]: [`NetConfig`] hidden sizes, [`NetConfig::paper`] and [`NetConfig::cpu`].
//! - [`activation`]: [`Activation`] (ELU, LeakyReLU, tanh) with derivatives.
//! - [`mlp`]: [`Mlp`], `[B, in] -> [B, out]`, and its hand-written input VJP.
//! - [`actor`]: [`TeacherActor`], `(history [B, H*D], obs [B, D_in]) -> mean [B, A]`, `log_std [A]`.
//! - [`gaussian`]: [`log_prob`] `[B]`, [`entropy`] `[1]`, [`kl`] `[B]`, [`sample`] `[B, A]`.
//! - [`critic`]: [`Critic`] `[B, in] -> [B, 1]`, [`Critics`] `[B, in] -> [B, N]`.
//! - [`moe`]: [`MoeActor`], `obs [B, D] -> (mean [B, A], gate [B, K])`.
//! - [`discriminator`]: [`Discriminator`] `[B, in] -> [B, 1]`, its input gradient `[B, in]`
//!   and gradient penalty `[1]` without double backward; [`lsgan_loss`], [`style_reward`].
//! - [`normalizer`]: [`RunningNorm`], f64 running mean / variance with clip.
//! - [`checkpoint`]: [`save`] / [`load`] any module as safetensors, atomically, with errors
//!   naming the tensor and shapes.
//! - [`flat`]: parameters and gradients as one flat vector (exchange, PCGrad, broadcast).
//! - [`error`]: the error enum, [`NnError`].
//!
//! Training (burn 0.22): build the module on [`autodiff_device()`], compute a loss `[1]`,
//! `let grads = GradientsParams::from_grads(loss.backward(), &module);` then
//! `module = optim.step(lr, module, grads);` with `optim = AdamConfig::new().init()`
//! (`burn::optim`). Rollouts use `module.valid()` (same type, autodiff off).

pub mod activation;
pub mod actor;
pub mod backend;
pub mod checkpoint;
pub mod config;
pub mod critic;
pub mod discriminator;
pub mod error;
pub mod flat;
pub mod gaussian;
pub mod mlp;
pub mod moe;
pub mod normalizer;
pub mod optim_state;

#[cfg(test)]
mod tests;

pub use activation::Activation;
pub use actor::TeacherActor;
pub use backend::{autodiff_device, device, device_named};
pub use checkpoint::{load, save};
pub use config::NetConfig;
pub use critic::{Critic, Critics};
pub use discriminator::{Discriminator, lsgan_loss, style_reward, style_reward_one};
pub use error::{NnError, Result};
pub use gaussian::{entropy, kl, log_prob, sample};
pub use mlp::Mlp;
pub use moe::MoeActor;
pub use normalizer::RunningNorm;

/// Re-export of the burn version this crate is built on, so callers use the same types.
pub use burn;

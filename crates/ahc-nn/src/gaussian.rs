//! Diagonal Gaussian policy helpers, with a state-independent `log_std [A]` shared by the batch.
//!
//! - [`log_prob`]: `mean [B, A]`, `log_std [A]`, `action [B, A]` -> `[B]`
//! - [`entropy`]: `log_std [A]` -> `[1]`
//! - [`kl`]: `KL(p || q)` of two diagonal Gaussians -> `[B]`
//! - [`sample`]: `mean + exp(log_std) * eps`, `eps ~ N(0, 1)` -> `[B, A]`

use burn::prelude::*;
use burn::tensor::Distribution;

/// `0.5 * ln(2 pi)`.
pub const HALF_LN_2PI: f32 = 0.918_938_5;

/// Log density of `action` under `N(mean, diag(exp(log_std))^2)`, summed over actions.
///
/// `log p = sum_a [ -0.5 ((x_a - mu_a) / sigma_a)^2 - ln sigma_a - 0.5 ln(2 pi) ]`.
pub fn log_prob(mean: Tensor<2>, log_std: Tensor<1>, action: Tensor<2>) -> Tensor<1> {
    let ls = log_std.unsqueeze::<2>(); // [1, A]
    let z = (action - mean) / ls.clone().exp(); // [B, A]
    let per_dim = z.square().mul_scalar(-0.5) - ls - HALF_LN_2PI; // [B, A]
    per_dim.sum_dim(1).squeeze_dim::<1>(1) // [B]
}

/// Entropy of the diagonal Gaussian: `sum_a [ ln sigma_a + 0.5 (1 + ln(2 pi)) ]`, shape `[1]`.
pub fn entropy(log_std: Tensor<1>) -> Tensor<1> {
    let [a] = log_std.dims();
    log_std.sum().add_scalar(a as f32 * (0.5 + HALF_LN_2PI)) // [1]
}

/// `KL(p || q)` per row, summed over actions:
///
/// `sum_a [ ln(sigma_q / sigma_p) + (sigma_p^2 + (mu_p - mu_q)^2) / (2 sigma_q^2) - 0.5 ]`.
pub fn kl(
    mean_p: Tensor<2>,
    log_std_p: Tensor<1>,
    mean_q: Tensor<2>,
    log_std_q: Tensor<1>,
) -> Tensor<1> {
    let lsp = log_std_p.unsqueeze::<2>(); // [1, A]
    let lsq = log_std_q.unsqueeze::<2>(); // [1, A]
    let var_p = lsp.clone().mul_scalar(2.0).exp(); // [1, A]
    let var_q = lsq.clone().mul_scalar(2.0).exp(); // [1, A]
    let diff2 = (mean_p - mean_q).square(); // [B, A]
    let ratio = (diff2 + var_p) / var_q.mul_scalar(2.0); // [B, A]
    let per_dim = ratio + (lsq - lsp) - 0.5; // [B, A]
    per_dim.sum_dim(1).squeeze_dim::<1>(1) // [B]
}

/// A sample `mean + exp(log_std) * eps` with `eps ~ N(0, 1)` drawn on `mean`'s device.
pub fn sample(mean: Tensor<2>, log_std: Tensor<1>) -> Tensor<2> {
    let eps = Tensor::<2>::random(mean.shape(), Distribution::Normal(0.0, 1.0), &mean.device());
    mean + eps * log_std.exp().unsqueeze::<2>() // [B, A]
}

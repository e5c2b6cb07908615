//! The distillation loss of the paper: `mse_coef * MSE(mu_s, mu_t) + kl_coef * KL(pi_s || pi_t)`
//! per sample, between the student's Gaussian `N(mu_s, sigma_s)` (`sigma_s` shared over rows)
//! and the labelling teacher's `N(mu_t, sigma_t)` (`sigma_t` per row: two teachers).
//!
//! Shapes: means `[M, A]`, student log std `[A]`, teacher log std `[M, A]`; per-sample losses
//! `[M]`. MSE is the mean over actions; KL the sum over actions:
//! `sum_a [ln sigma_t - ln sigma_s + (sigma_s^2 + (mu_s - mu_t)^2) / (2 sigma_t^2) - 1/2]`.

use burn::prelude::*;

/// Per-sample `(mse [M], kl [M])`.
pub fn mse_and_kl(
    mean_s: Tensor<2>,
    log_std_s: Tensor<1>,
    mean_t: Tensor<2>,
    log_std_t: Tensor<2>,
) -> (Tensor<1>, Tensor<1>) {
    let diff2 = (mean_s - mean_t).square(); // [M, A]
    let mse = diff2.clone().mean_dim(1).squeeze_dim::<1>(1); // [M]
    let lss = log_std_s.unsqueeze::<2>(); // [1, A]
    let var_s = lss.clone().mul_scalar(2.0).exp(); // [1, A]
    let var_t = log_std_t.clone().mul_scalar(2.0).exp(); // [M, A]
    let per_dim = (log_std_t - lss) + (diff2 + var_s) / var_t.mul_scalar(2.0) - 0.5; // [M, A]
    (mse, per_dim.sum_dim(1).squeeze_dim::<1>(1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensors::{t1, t2, vals};

    /// KL of two 1-D Gaussians by hand: ln(s_t/s_s) + (s_s^2 + (m_s - m_t)^2) / (2 s_t^2) - 1/2.
    fn kl1(ms: f64, ss: f64, mt: f64, st: f64) -> f64 {
        (st / ss).ln() + (ss * ss + (ms - mt) * (ms - mt)) / (2.0 * st * st) - 0.5
    }

    #[test]
    fn matches_hand_computed_gaussian_kl_and_mse() {
        let dev = ahc_nn::device();
        // Two rows, two actions; student sigma (0.5, 1.0); teacher sigmas differ per row.
        let ms = [0.1f32, -0.3, 1.0, 0.0];
        let mt = [0.4f32, -0.3, 0.0, 2.0];
        let ls_s = [0.5f32.ln(), 0.0];
        let st = [[0.8f64, 0.5], [1.0, 2.0]];
        let ls_t: Vec<f32> = st.iter().flatten().map(|s| (*s as f32).ln()).collect();
        let (mse, kl) = mse_and_kl(
            t2(&ms, 2, 2, &dev),
            t1(&ls_s, &dev),
            t2(&mt, 2, 2, &dev),
            t2(&ls_t, 2, 2, &dev),
        );
        let (mse, kl) = (vals(mse), vals(kl));
        let want_kl = [
            kl1(0.1, 0.5, 0.4, 0.8) + kl1(-0.3, 1.0, -0.3, 0.5),
            kl1(1.0, 0.5, 0.0, 1.0) + kl1(0.0, 1.0, 2.0, 2.0),
        ];
        let want_mse = [(0.09 + 0.0) / 2.0, (1.0 + 4.0) / 2.0];
        for r in 0..2 {
            assert!(
                (f64::from(kl[r]) - want_kl[r]).abs() < 1e-5,
                "kl row {r}: {kl:?}"
            );
            assert!(
                (f64::from(mse[r]) - want_mse[r]).abs() < 1e-6,
                "mse row {r}: {mse:?}"
            );
        }
        // Identical Gaussians: zero.
        let (m0, k0) = mse_and_kl(
            t2(&ms, 2, 2, &dev),
            t1(&[0.2, -0.1], &dev),
            t2(&ms, 2, 2, &dev),
            t2(&[0.2, -0.1, 0.2, -0.1], 2, 2, &dev),
        );
        assert!(
            vals(m0)
                .iter()
                .chain(vals(k0).iter())
                .all(|v| v.abs() < 1e-6)
        );
    }
}

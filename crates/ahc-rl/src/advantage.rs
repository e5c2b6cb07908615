//! The multi-critic advantage of the paper (after HoST): each reward group has its own critic
//! and GAE; the policy's advantage is `A = sum_i w_i (A_i - mean_i) / std_i`, so no group drowns
//! the others by its reward scale.

/// Combines per-group advantages `[G][M]` (M samples each) with weights `[G]` into `[M]`.
/// A group whose advantages are all equal (std 0) contributes `w_i * (A_i - mean_i) = 0`.
pub fn combine(groups: &[Vec<f32>], weights: &[f32]) -> Vec<f32> {
    assert_eq!(groups.len(), weights.len(), "one weight per group");
    let m = groups.first().map_or(0, |g| g.len());
    let mut out = vec![0.0f32; m];
    for (g, &w) in groups.iter().zip(weights) {
        assert_eq!(g.len(), m);
        let (mean, std) = mean_std(g);
        let inv = if std > 1e-8 { 1.0 / std } else { 0.0 };
        for (o, a) in out.iter_mut().zip(g) {
            *o += w * (a - mean) * inv;
        }
    }
    out
}

/// Mean and (population) standard deviation, in f64 for accuracy.
pub fn mean_std(x: &[f32]) -> (f32, f32) {
    let n = x.len().max(1) as f64;
    let mean = x.iter().map(|v| f64::from(*v)).sum::<f64>() / n;
    let var = x
        .iter()
        .map(|v| (f64::from(*v) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean as f32, var.sqrt() as f32)
}

/// Normalizes in place to zero mean and unit std (single-critic PPO).
pub fn normalize(x: &mut [f32]) {
    let (mean, std) = mean_std(x);
    let inv = 1.0 / (std + 1e-8);
    for v in x.iter_mut() {
        *v = (*v - mean) * inv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        // Group 1: [1, 3] -> mean 2, std 1 -> [-1, 1]; weight 2.5 -> [-2.5, 2.5].
        // Group 2: [10, 30] -> mean 20, std 10 -> [-1, 1]; weight 0.1 -> [-0.1, 0.1].
        // Sum: [-2.6, 2.6]: the large-scale group no longer dominates.
        let a = combine(&[vec![1.0, 3.0], vec![10.0, 30.0]], &[2.5, 0.1]);
        assert!(
            (a[0] + 2.6).abs() < 1e-6 && (a[1] - 2.6).abs() < 1e-6,
            "{a:?}"
        );
    }

    #[test]
    fn constant_group_contributes_nothing() {
        let a = combine(&[vec![5.0, 5.0, 5.0], vec![0.0, 1.0, 2.0]], &[1.0, 1.0]);
        // Group 2: mean 1, std sqrt(2/3) = 0.8165 -> [-1.2247, 0, 1.2247].
        assert!((a[0] + 1.2247).abs() < 1e-4 && a[1].abs() < 1e-6 && (a[2] - 1.2247).abs() < 1e-4);
    }
}

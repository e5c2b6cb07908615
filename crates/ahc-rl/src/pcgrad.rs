//! PCGrad (Yu et al. 2020, "Gradient Surgery for Multi-Task Learning") for two tasks, walk and
//! recovery, over flattened actor gradients.
//!
//! When the gradients conflict (`<g_w, g_r> < 0`):
//! - [`Surgery::OneRandom`] (the paper's): project one of the two, chosen at random each update,
//!   onto the normal plane of the other: `g_i <- g_i - (<g_i, g_j> / |g_j|^2) g_j`;
//! - [`Surgery::Symmetric`] (Yu et al.): project each onto the other's normal plane, both
//!   computed from the original pair.
//!
//! The update direction is the sum of the (projected) gradients, as in Yu et al.; the sum keeps
//! a lone task's step size equal to plain multi-task training, where the losses are summed.
//! Critics are behavior-specific and do not go through the surgery.

use rand::Rng;

/// Which surgery to apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surgery {
    /// No projection (the ablation).
    Off,
    /// Project one gradient, chosen at random (the paper).
    OneRandom,
    /// Project both on the original other (Yu et al.).
    Symmetric,
}

/// What an update did, for the paper's Table 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurgeryStats {
    /// Cosine similarity of the two gradients before surgery.
    pub cos_before: f64,
    /// Cosine similarity after surgery (equal to before when nothing was projected).
    pub cos_after: f64,
    /// Whether a projection happened.
    pub projected: bool,
}

fn dot(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from(*x) * f64::from(*y))
        .sum()
}

fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let d = (dot(a, a) * dot(b, b)).sqrt();
    if d > 0.0 { dot(a, b) / d } else { 0.0 }
}

fn project_out(g: &mut [f32], other: &[f32], g_dot_other: f64, other_sq: f64) {
    if other_sq <= 0.0 {
        return;
    }
    let k = (g_dot_other / other_sq) as f32;
    for (x, o) in g.iter_mut().zip(other) {
        *x -= k * o;
    }
}

/// Applies `mode` to the walk and recovery gradients in place and writes their sum into `out`.
pub fn surgery(
    g_walk: &mut [f32],
    g_recover: &mut [f32],
    mode: Surgery,
    rng: &mut impl Rng,
    out: &mut [f32],
) -> SurgeryStats {
    assert_eq!(g_walk.len(), g_recover.len());
    assert_eq!(out.len(), g_walk.len());
    let cos_before = cosine(g_walk, g_recover);
    let d = dot(g_walk, g_recover);
    let projected = mode != Surgery::Off && d < 0.0;
    if projected {
        let (ww, rr) = (dot(g_walk, g_walk), dot(g_recover, g_recover));
        match mode {
            Surgery::OneRandom => {
                if rng.random::<bool>() {
                    project_out(g_walk, g_recover, d, rr);
                } else {
                    project_out(g_recover, g_walk, d, ww);
                }
            }
            Surgery::Symmetric => {
                let original_walk = g_walk.to_vec();
                project_out(g_walk, g_recover, d, rr);
                project_out(g_recover, &original_walk, d, ww);
            }
            Surgery::Off => unreachable!(),
        }
    }
    for ((o, w), r) in out.iter_mut().zip(g_walk.iter()).zip(g_recover.iter()) {
        *o = w + r;
    }
    SurgeryStats {
        cos_before,
        cos_after: cosine(g_walk, g_recover),
        projected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    fn rng(seed: u64) -> Pcg64Mcg {
        Pcg64Mcg::seed_from_u64(seed)
    }

    #[test]
    fn worked_example() {
        // g_w = (1, 0), g_r = (-1, 1): dot -1 < 0.
        // Projecting g_w: g_w - (-1 / 2) g_r = (1, 0) + 0.5 (-1, 1) = (0.5, 0.5), orthogonal to g_r.
        // Projecting g_r: g_r - (-1 / 1) g_w = (-1, 1) + (1, 0) = (0, 1), orthogonal to g_w.
        let mut seen = [false; 2];
        for seed in 0..20 {
            let (mut w, mut r, mut out) = (vec![1.0, 0.0], vec![-1.0, 1.0], vec![0.0; 2]);
            let st = surgery(&mut w, &mut r, Surgery::OneRandom, &mut rng(seed), &mut out);
            assert!(st.projected && (st.cos_before + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6);
            if w == vec![0.5, 0.5] {
                seen[0] = true;
                assert_eq!(out, vec![-0.5, 1.5]);
            } else {
                assert_eq!(r, vec![0.0, 1.0]);
                assert_eq!(out, vec![1.0, 1.0]);
                seen[1] = true;
            }
            assert!(st.cos_after >= -1e-9, "no conflict after surgery");
        }
        assert!(seen[0] && seen[1], "both directions get chosen");
    }

    #[test]
    fn agreeing_gradients_are_untouched() {
        let (mut w, mut r, mut out) = (vec![1.0, 2.0, 0.0], vec![0.5, 0.1, 3.0], vec![0.0; 3]);
        let st = surgery(&mut w, &mut r, Surgery::OneRandom, &mut rng(1), &mut out);
        assert!(!st.projected && st.cos_before == st.cos_after);
        assert_eq!(
            (w, r, out),
            (
                vec![1.0, 2.0, 0.0],
                vec![0.5, 0.1, 3.0],
                vec![1.5, 2.1, 3.0]
            )
        );
    }

    #[test]
    fn property_no_conflict_after_surgery_random_vectors() {
        let mut g = rng(99);
        for case in 0..500 {
            let n = 1 + case % 17;
            let mut w: Vec<f32> = (0..n).map(|_| g.random_range(-1.0..1.0)).collect();
            let mut r: Vec<f32> = (0..n).map(|_| g.random_range(-1.0..1.0)).collect();
            let (w0, r0) = (w.clone(), r.clone());
            let mode = if case % 2 == 0 {
                Surgery::OneRandom
            } else {
                Surgery::Symmetric
            };
            let mut out = vec![0.0; n];
            let st = surgery(&mut w, &mut r, mode, &mut g, &mut out);
            if dot(&w0, &r0) < 0.0 {
                assert!(st.projected);
                assert!(
                    dot(&w, &r) > -1e-5,
                    "case {case}: still conflicting: {}",
                    dot(&w, &r)
                );
            } else {
                assert_eq!(
                    (w.clone(), r.clone()),
                    (w0, r0),
                    "untouched when they agree"
                );
            }
            for k in 0..n {
                assert!((out[k] - (w[k] + r[k])).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn same_seed_same_choice() {
        let run = |seed| {
            let (mut w, mut r, mut out) = (vec![1.0, 0.0], vec![-1.0, 1.0], vec![0.0; 2]);
            surgery(&mut w, &mut r, Surgery::OneRandom, &mut rng(seed), &mut out);
            out
        };
        for s in 0..10 {
            assert_eq!(run(s), run(s));
        }
    }

    #[test]
    fn off_only_sums() {
        let (mut w, mut r, mut out) = (vec![1.0, 0.0], vec![-1.0, 1.0], vec![0.0; 2]);
        let st = surgery(&mut w, &mut r, Surgery::Off, &mut rng(0), &mut out);
        assert!(!st.projected && out == vec![0.0, 1.0]);
    }
}

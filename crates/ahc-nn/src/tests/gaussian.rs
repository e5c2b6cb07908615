//! Gaussian helpers against hand-computed values.

use super::{assert_close, t1, t2, vals};
use crate::gaussian::{HALF_LN_2PI, entropy, kl, log_prob, sample};

const LN2: f32 = std::f32::consts::LN_2;

#[test]
fn log_prob_matches_hand_values() {
    let dev = crate::device();
    // mean [0, 1], log_std [0, ln 2] -> sigma [1, 2].
    let mean = t2(&[0.0, 1.0, 0.0, 1.0], 2, 2, &dev);
    let log_std = t1(&[0.0, LN2], &dev);
    // row 0: action [1, 1]
    //   dim 0: z = 1      -> -0.5 - 0 - 0.9189385            = -1.4189385
    //   dim 1: z = 0      ->  0   - ln2 - 0.9189385           = -1.6120857
    //   sum = -3.0310242
    // row 1: action [2, -1]
    //   dim 0: z = 2      -> -2   - 0 - 0.9189385             = -2.9189385
    //   dim 1: z = -2/2=-1 -> -0.5 - ln2 - 0.9189385          = -2.1120857
    //   sum = -5.0310242
    let action = t2(&[1.0, 1.0, 2.0, -1.0], 2, 2, &dev);
    let lp = vals(log_prob(mean, log_std, action));
    assert_close(&lp, &[-3.031_024_2, -5.031_024], 1e-5, "log_prob");
    assert!((HALF_LN_2PI - 0.5 * (2.0 * std::f32::consts::PI).ln()).abs() < 1e-7);
}

#[test]
fn entropy_matches_hand_value() {
    let dev = crate::device();
    // sum(log_std) + A * 0.5 * (1 + ln 2 pi) = ln 2 + 2 * 1.4189385 = 3.5310242
    let h = vals(entropy(t1(&[0.0, LN2], &dev)));
    assert_close(&h, &[3.531_024_2], 1e-5, "entropy");
}

#[test]
fn kl_matches_hand_values() {
    let dev = crate::device();
    // p: mean [0, 0], log_std [0, 0];  q: mean [1, 0], log_std [0, ln 2].
    //   dim 0: ln(1/1) + (1 + (0-1)^2) / (2 * 1) - 0.5 = 0 + 1 - 0.5       = 0.5
    //   dim 1: ln(2/1) + (1 + 0) / (2 * 4)        - 0.5 = 0.6931472 + 0.125 - 0.5 = 0.3181472
    //   KL = 0.8181472
    // row 1: p mean [0, 2], q mean [0, 0]: dim 0 -> 0; dim 1 -> ln 2 + (1 + 4)/8 - 0.5 = 0.8181472
    let mp = t2(&[0.0, 0.0, 0.0, 2.0], 2, 2, &dev);
    let mq = t2(&[1.0, 0.0, 0.0, 0.0], 2, 2, &dev);
    let lsp = t1(&[0.0, 0.0], &dev);
    let lsq = t1(&[0.0, LN2], &dev);
    let d = vals(kl(mp.clone(), lsp.clone(), mq, lsq));
    assert_close(&d, &[0.818_147_2, 0.818_147_2], 1e-5, "kl");
    // KL(p || p) = 0
    let zero = vals(kl(mp.clone(), lsp.clone(), mp, lsp));
    assert_close(&zero, &[0.0, 0.0], 1e-6, "kl(p||p)");
}

#[test]
fn samples_have_the_policy_moments() {
    let dev = crate::device();
    let n = 20_000;
    let mean = t2(&vec![0.5; n], n, 1, &dev);
    let s = vals(sample(mean, t1(&[LN2], &dev)));
    let m = s.iter().sum::<f32>() / n as f32;
    let v = s.iter().map(|x| (x - m) * (x - m)).sum::<f32>() / n as f32;
    // mean 0.5, std 2 -> var 4; with n = 20000 the standard errors are 0.014 and 0.04.
    assert!((m - 0.5).abs() < 0.07, "sample mean {m}");
    assert!((v - 4.0).abs() < 0.25, "sample var {v}");
}

//! The hand-written discriminator input gradient against finite differences and autodiff, and
//! the gradient penalty's parameter gradient against a finite difference on one weight.

use burn::module::{Module, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

use super::{assert_close, pseudo_random, t1, t2, vals};
use crate::{Activation, Discriminator, NetConfig, lsgan_loss, style_reward};

const B: usize = 4;
const IN: usize = 10;

fn small_disc(activation: Activation, dev: &Device) -> Discriminator {
    let cfg = NetConfig {
        disc_hidden: vec![16, 8],
        disc_activation: activation,
        ..NetConfig::cpu()
    };
    // Seeded, not burn's process-global RNG: the finite-difference checks below see the same
    // weights in every run (an unseeded draw failed the 1 % tolerance once in a while).
    crate::flat::seeded_init(Discriminator::new(&cfg, IN, dev), 7)
}

fn max_abs(v: &[f32]) -> f32 {
    v.iter().fold(0.0f32, |m, x| m.max(x.abs()))
}

/// Central differences of each row's score w.r.t. each input: `[B, IN]`. Row b's score depends
/// only on row b, so one perturbation of column i for all rows gives column i of the result.
fn finite_difference_input_grad(d: &Discriminator, x: &[f32], h: f32, dev: &Device) -> Vec<f32> {
    let mut out = vec![0.0; B * IN];
    for i in 0..IN {
        let shifted = |s: f32| {
            let mut v = x.to_vec();
            for b in 0..B {
                v[b * IN + i] += s;
            }
            vals(d.forward(t2(&v, B, IN, dev)))
        };
        let (plus, minus) = (shifted(h), shifted(-h));
        for b in 0..B {
            out[b * IN + i] = (plus[b] - minus[b]) / (2.0 * h);
        }
    }
    out
}

#[test]
fn input_grad_matches_finite_differences_and_autodiff() {
    let dev = crate::device();
    for act in [Activation::Elu, Activation::Tanh] {
        let d = small_disc(act, &dev);
        let x = pseudo_random(B * IN, 11);
        let g = vals(d.input_grad(t2(&x, B, IN, &dev)));
        let fd = finite_difference_input_grad(&d, &x, 1e-2, &dev);
        let err: Vec<f32> = g.iter().zip(&fd).map(|(a, b)| a - b).collect();
        let rel = max_abs(&err) / max_abs(&g);
        assert!(
            rel < 1e-3,
            "{act:?}: relative error {rel} vs finite differences"
        );

        // Against burn's own first-order autodiff of sum_b score_b.
        let ad = crate::autodiff_device();
        let d_ad = d.clone().fork(&ad).train();
        let xa = t2(&x, B, IN, &ad).require_grad();
        let grads = d_ad.forward(xa.clone()).sum().backward();
        let auto = vals(xa.grad(&grads).expect("input gradient"));
        assert_close(&g, &auto, 1e-5 * max_abs(&g), "input_grad vs autodiff");
    }
}

#[test]
fn leaky_relu_input_grad_matches_autodiff() {
    // LeakyReLU is kinked at 0, so finite differences can straddle a kink; autodiff is exact.
    let dev = crate::device();
    let d = small_disc(Activation::LeakyRelu { slope: 0.2 }, &dev);
    let x = pseudo_random(B * IN, 12);
    let g = vals(d.input_grad(t2(&x, B, IN, &dev)));
    let ad = crate::autodiff_device();
    let d_ad = d.fork(&ad).train();
    let xa = t2(&x, B, IN, &ad).require_grad();
    let grads = d_ad.forward(xa.clone()).sum().backward();
    let auto = vals(xa.grad(&grads).unwrap());
    assert_close(
        &g,
        &auto,
        1e-5 * max_abs(&g),
        "leaky input_grad vs autodiff",
    );
}

/// Gradient penalty of `d` with weight `[row, col]` of layer `layer` shifted by `h`.
fn penalty_with_shift(d: &Discriminator, layer: usize, idx: usize, h: f32, x: &[f32]) -> f32 {
    let dev = crate::device();
    let mut d = d.valid();
    let w = d.mlp.layers[layer].weight.val();
    let [rows, cols] = w.dims();
    let mut v = vals(w);
    v[idx] += h;
    d.mlp.layers[layer].weight = Param::from_tensor(t2(&v, rows, cols, &dev));
    vals(d.gradient_penalty(t2(x, B, IN, &dev)))[0]
}

#[test]
fn penalty_parameter_gradient_is_nonzero_and_matches_finite_difference() {
    let ad = crate::autodiff_device();
    let d = small_disc(Activation::Elu, &ad);
    let x = pseudo_random(B * IN, 13);
    let penalty = d.gradient_penalty(t2(&x, B, IN, &ad));
    let grads = GradientsParams::from_grads(penalty.backward(), &d);

    // Every weight matrix gets a nonzero gradient.
    for (l, layer) in d.mlp.layers.iter().enumerate() {
        let g = grads
            .get::<2>(layer.weight.id)
            .unwrap_or_else(|| panic!("no gradient for layers.{l}.weight"));
        assert!(
            max_abs(&vals(g)) > 0.0,
            "zero gradient for layers.{l}.weight"
        );
    }

    // Finite difference on the first layer's weight with the largest gradient.
    let g0 = vals(grads.get::<2>(d.mlp.layers[0].weight.id).unwrap());
    let (idx, &analytic) = g0
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap();
    let h = 1e-2;
    let fd = (penalty_with_shift(&d, 0, idx, h, &x) - penalty_with_shift(&d, 0, idx, -h, &x))
        / (2.0 * h);
    let rel = (fd - analytic).abs() / analytic.abs();
    assert!(
        rel < 1e-2,
        "penalty dP/dw: autodiff {analytic}, finite difference {fd}"
    );

    // And one weight of the head (the penalty is quadratic in it).
    let g1 = vals(grads.get::<2>(d.mlp.layers[2].weight.id).unwrap());
    let fd1 =
        (penalty_with_shift(&d, 2, 3, h, &x) - penalty_with_shift(&d, 2, 3, -h, &x)) / (2.0 * h);
    let rel1 = (fd1 - g1[3]).abs() / g1[3].abs().max(1e-6);
    assert!(
        rel1 < 1e-2,
        "head dP/dw: autodiff {}, finite difference {fd1}",
        g1[3]
    );
}

#[test]
fn lsgan_loss_and_style_reward_values() {
    let dev = crate::device();
    // 0.5 * (mean((1-1)^2, (0-1)^2) + mean((-1+1)^2, (1+1)^2)) = 0.5 * (0.5 + 2) = 1.25
    let l = lsgan_loss(t2(&[1.0, 0.0], 2, 1, &dev), t2(&[-1.0, 1.0], 2, 1, &dev));
    assert_close(&vals(l), &[1.25], 1e-6, "lsgan");
    // alpha * max(0, 1 - (d-1)^2/4): d = 1 -> 5; 0 -> 3.75; 3 -> 0; -1 -> 0; 5 -> 0 (clamped).
    let r = style_reward(&[1.0, 0.0, 3.0, -1.0, 5.0], 5.0);
    assert_close(&r, &[5.0, 3.75, 0.0, 0.0, 0.0], 1e-6, "style reward");
    let _ = t1(&[0.0], &dev);
}

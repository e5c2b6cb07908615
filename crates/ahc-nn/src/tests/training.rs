//! A tiny regression with Adam: the plumbing of autodiff device, backward, GradientsParams and
//! the optimizer step works and learns.

use burn::optim::{AdamConfig, GradientsParams};

use super::{t2, vals};
use crate::Mlp;

#[test]
fn adam_fits_sine_ten_times_better_in_300_steps() {
    let dev = crate::autodiff_device();
    let n = 128;
    let xs: Vec<f32> = (0..n)
        .map(|i| -std::f32::consts::PI + 2.0 * std::f32::consts::PI * i as f32 / (n - 1) as f32)
        .collect();
    let ys: Vec<f32> = xs.iter().map(|x| x.sin()).collect();
    let x = t2(&xs, n, 1, &dev); // [N, 1]
    let y = t2(&ys, n, 1, &dev); // [N, 1]

    let mut model = Mlp::new(1, &[32, 32], 1, &dev);
    let mut optim = AdamConfig::new().init();
    let mut first = None;
    let mut last = f32::NAN;
    for _ in 0..300 {
        let loss = (model.forward(x.clone()) - y.clone()).square().mean(); // [1]
        last = vals(loss.clone())[0];
        first.get_or_insert(last);
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(1e-2, model, grads);
    }
    let first = first.unwrap();
    // Budget: 300 Adam steps (lr 1e-2) must cut the MSE by 10x.
    assert!(last < first / 10.0, "loss {first} -> {last}");

    // The trained module works without autodiff too.
    let plain = burn::module::Module::valid(&model);
    let pred = vals(plain.forward(t2(&xs, n, 1, &crate::device())));
    let mse = pred
        .iter()
        .zip(&ys)
        .map(|(p, t)| (p - t).powi(2))
        .sum::<f32>()
        / n as f32;
    assert!(mse < first / 10.0);
}

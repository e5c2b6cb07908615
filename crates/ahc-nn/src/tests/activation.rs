//! The activations, written from burn's fast ops, against their textbook formulas: values,
//! autodiff gradients and `derivative`, at ordinary, zero and extreme inputs.

use super::{assert_close, t1, vals};
use crate::Activation;

/// Inputs with both signs, zero and magnitudes where a careless exp overflows.
const Z: [f32; 9] = [-100.0, -3.0, -0.5, -1e-3, 0.0, 1e-3, 0.7, 4.0, 100.0];

fn textbook(act: Activation, z: f32) -> (f32, f32) {
    match act {
        Activation::Elu if z > 0.0 => (z, 1.0),
        Activation::Elu => (z.exp() - 1.0, z.exp()),
        Activation::LeakyRelu { .. } if z > 0.0 => (z, 1.0),
        Activation::LeakyRelu { slope } => (slope * z, slope),
        Activation::Tanh => (z.tanh(), 1.0 - z.tanh() * z.tanh()),
    }
}

#[test]
fn activations_match_their_formulas_with_gradients_and_derivatives() {
    let dev = crate::autodiff_device();
    for act in [
        Activation::Elu,
        Activation::LeakyRelu { slope: 0.2 },
        Activation::Tanh,
    ] {
        let (want, want_grad): (Vec<f32>, Vec<f32>) = Z.iter().map(|&z| textbook(act, z)).unzip();
        let z = t1(&Z, &dev).require_grad();
        let y = act.apply(z.clone());
        assert_close(&vals(y.clone()), &want, 1e-6, &format!("{act:?} value"));
        let grads = y.sum().backward();
        let g = vals(z.grad(&grads).expect("z takes part"));
        // At exactly 0 the kinked activations may take either one-sided slope.
        let (g, wg): (Vec<f32>, Vec<f32>) = g
            .iter()
            .zip(&want_grad)
            .zip(&Z)
            .filter(|(_, z)| **z != 0.0 || act == Activation::Tanh)
            .map(|((a, b), _)| (*a, *b))
            .unzip();
        assert_close(&g, &wg, 1e-6, &format!("{act:?} autodiff gradient"));
        let d = vals(act.derivative(t1(&Z, &dev)));
        assert_close(&d, &want_grad, 1e-6, &format!("{act:?} derivative"));
        assert!(
            d.iter().all(|v| v.is_finite()),
            "{act:?}: finite derivatives"
        );
    }
}

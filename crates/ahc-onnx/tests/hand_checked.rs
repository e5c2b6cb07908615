//! Tiny networks worked out by hand: the reference forward and onnxruntime both give the
//! numbers.

mod common;

use ahc_onnx::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec, to_onnx_bytes};
use common::ort_run;

fn layer(w: [[f32; 2]; 2], b: [f32; 2]) -> Dense {
    Dense {
        in_dim: 2,
        out_dim: 2,
        weight: w.concat(),
        bias: b.to_vec(),
    }
}

/// mean [1, -1], inv_std [0.5, 2], clip 5.
fn normalizer() -> Normalizer {
    Normalizer {
        mean: vec![1.0, -1.0],
        inv_std: vec![0.5, 2.0],
        clip: 5.0,
    }
}

fn two_layers(activation: Activation) -> PolicySpec {
    let l0 = layer([[1.0, 2.0], [3.0, 4.0]], [0.5, -11.0]);
    let l1 = layer([[0.5, -1.0], [2.0, 1.0]], [0.0, 1.0]);
    PolicySpec {
        normalizer: normalizer(),
        body: Body::Mlp(MlpSpec {
            layers: vec![l0, l1],
            activation,
        }),
    }
}

fn assert_close(got: &[f32], want: &[f32], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-6, "{what}: got {got:?}, want {want:?}");
    }
}

fn check_both(spec: &PolicySpec, x: &[f32], want: &[f32], what: &str) {
    assert_close(&spec.forward(x), want, what);
    let bytes = to_onnx_bytes(spec, "hand").expect("valid");
    assert_close(
        &ort_run(&bytes, x, 2)[0].1,
        want,
        &format!("{what} (onnxruntime)"),
    );
}

#[test]
fn elu_mlp_by_hand() {
    // x [3, 0] -> z [(3-1)*0.5, (0+1)*2] = [1, 2]
    // h = z W0 + b0 = [1 + 6 + 0.5, 2 + 8 - 11] = [7.5, -1] -> Elu -> [7.5, e^-1 - 1]
    let e = (-1.0f32).exp() - 1.0;
    // y = h W1 + b1 = [7.5*0.5 + 2e, -7.5 + e + 1]
    check_both(
        &two_layers(Activation::Elu),
        &[3.0, 0.0],
        &[3.75 + 2.0 * e, -6.5 + e],
        "elu",
    );
}

#[test]
fn leaky_relu_and_tanh_by_hand() {
    // Same hidden pre-activation [7.5, -1].
    check_both(
        &two_layers(Activation::LeakyRelu { slope: 0.1 }),
        &[3.0, 0.0],
        &[3.75 - 0.2, -6.5 - 0.1],
        "leaky",
    );
    let (t0, t1) = (7.5f32.tanh(), (-1.0f32).tanh());
    check_both(
        &two_layers(Activation::Tanh),
        &[3.0, 0.0],
        &[0.5 * t0 + 2.0 * t1, -t0 + t1 + 1.0],
        "tanh",
    );
}

#[test]
fn clip_by_hand() {
    // x [21, -11] -> (x - mean) * inv_std = [10, -20] -> clipped [5, -5]
    // h = [5 - 15 + 0.5, 10 - 20 - 11] = [-9.5, -21] -> LeakyRelu 0.1 -> [-0.95, -2.1]
    // y = [-0.475 - 4.2, 0.95 - 2.1 + 1]
    let s = two_layers(Activation::LeakyRelu { slope: 0.1 });
    check_both(&s, &[21.0, -11.0], &[-4.675, -0.15], "clip");
}

#[test]
fn mixture_by_hand() {
    // z [1, 2] (x [3, 0]). Experts: single layers.
    // expert 0: z [[1, 0], [0, 1]] + [0, 0] = [1, 2];  expert 1: z [[0, 1], [1, 0]] + [1, 1] = [3, 2]
    // gate logits: z [[1, 0], [0, 0]] + [0, ln 3] = [1, ln 3] -> w = [e, 3] / (e + 3)
    let expert0 = MlpSpec {
        layers: vec![layer([[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0])],
        activation: Activation::Elu,
    };
    let expert1 = MlpSpec {
        layers: vec![layer([[0.0, 1.0], [1.0, 0.0]], [1.0, 1.0])],
        activation: Activation::Elu,
    };
    let ln3 = 3.0f32.ln();
    let gate = MlpSpec {
        layers: vec![layer([[1.0, 0.0], [0.0, 0.0]], [0.0, ln3])],
        activation: Activation::Tanh,
    };
    let spec = PolicySpec {
        normalizer: normalizer(),
        body: Body::Moe {
            experts: vec![expert0, expert1],
            gate,
        },
    };
    let (e1, e3) = (1.0f32.exp(), 3.0f32);
    let (w0, w1) = (e1 / (e1 + e3), e3 / (e1 + e3));
    let want = [w0 * 1.0 + w1 * 3.0, w0 * 2.0 + w1 * 2.0];
    let x = [3.0, 0.0];
    check_both(&spec, &x, &want, "mixture action");
    assert_close(
        &spec.gate_weights(&x).expect("a mixture"),
        &[w0, w1],
        "gate",
    );
    let bytes = to_onnx_bytes(&spec, "hand").expect("valid");
    assert_close(
        &ort_run(&bytes, &x, 2)[1].1,
        &[w0, w1],
        "gate (onnxruntime)",
    );
}

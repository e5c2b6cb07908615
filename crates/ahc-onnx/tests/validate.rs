//! `validate` rejects malformed specs with messages that name the place and the sizes.

mod common;

use ahc_onnx::{Activation, Body, PolicySpec, SpecError, to_onnx_bytes, write_onnx};
use common::*;

fn moe() -> PolicySpec {
    spec(1, Some(K), Activation::Elu, D, &HIDDEN, A)
}

fn experts(s: &mut PolicySpec) -> &mut Vec<ahc_onnx::MlpSpec> {
    match &mut s.body {
        Body::Moe { experts, .. } => experts,
        Body::Mlp(_) => unreachable!("moe() builds a mixture"),
    }
}

#[test]
fn valid_specs_pass() {
    assert_eq!(moe().validate(), Ok(()));
    assert_eq!(
        spec(2, None, Activation::Tanh, 5, &[3], 2).validate(),
        Ok(())
    );
}

#[test]
fn wrong_bias_length_names_the_layer() {
    let mut s = moe();
    experts(&mut s)[1].layers[0].bias.pop();
    let err = s.validate().expect_err("bias too short");
    assert_eq!(
        err,
        SpecError::Shape {
            at: "experts[1].layers[0].bias".into(),
            what: "length",
            found: 63,
            expected: 64,
            rule: "out_dim".into()
        }
    );
    let msg = err.to_string();
    assert_eq!(
        msg,
        "experts[1].layers[0].bias: length is 63, expected 64 (out_dim)"
    );
    // Export refuses it with the same error, and writes no file.
    assert_eq!(to_onnx_bytes(&s, "t").expect_err("invalid"), err);
    let path = std::env::temp_dir().join(format!("ahc-onnx-invalid-{}.onnx", std::process::id()));
    let e = write_onnx(&s, &path).expect_err("invalid");
    assert!(e.to_string().contains("experts[1].layers[0].bias"), "{e}");
    assert!(!path.exists());
}

#[test]
fn layers_must_chain() {
    let mut s = spec(3, None, Activation::Elu, 10, &[8, 4], 3);
    let Body::Mlp(m) = &mut s.body else {
        unreachable!()
    };
    m.layers[1] = dense(&mut rng(4), 7, 4);
    let msg = s
        .validate()
        .expect_err("in_dim 7 after out_dim 8")
        .to_string();
    assert_eq!(
        msg,
        "mlp.layers[1].in_dim: in_dim is 7, expected 8 (mlp.layers[0].out_dim)"
    );
}

#[test]
fn weight_length_and_input_width() {
    let mut s = moe();
    let Body::Moe { gate, .. } = &mut s.body else {
        unreachable!()
    };
    gate.layers[2].weight.push(0.0);
    let msg = s.validate().expect_err("weight too long").to_string();
    assert!(
        msg.starts_with("gate.layers[2].weight: length is 65, expected 64"),
        "{msg}"
    );

    let mut s = moe();
    s.normalizer.inv_std.truncate(700);
    let msg = s.validate().expect_err("inv_std short").to_string();
    assert!(
        msg.starts_with("normalizer.inv_std: length is 700, expected 759"),
        "{msg}"
    );

    let mut s = moe();
    experts(&mut s)[0].layers[0] = dense(&mut rng(5), 758, 64);
    let msg = s
        .validate()
        .expect_err("first layer too narrow")
        .to_string();
    assert!(
        msg.starts_with("experts[0].layers[0].in_dim: in_dim is 758, expected 759"),
        "{msg}"
    );
}

#[test]
fn gate_width_and_expert_widths() {
    let mut s = moe();
    experts(&mut s).push(mlp(&mut rng(6), D, &HIDDEN, A, Activation::Elu));
    let msg = s.validate().expect_err("3 experts, gate of 2").to_string();
    assert_eq!(
        msg,
        "gate.layers[2].out_dim: gate width is 2, expected 3 (the number of experts K)"
    );

    let mut s = moe();
    experts(&mut s)[1] = mlp(&mut rng(7), D, &HIDDEN, A + 1, Activation::Elu);
    let msg = s.validate().expect_err("expert 1 wider").to_string();
    assert!(
        msg.starts_with("experts[1].layers[2].out_dim: action width is 21, expected 20"),
        "{msg}"
    );

    let mut s = moe();
    experts(&mut s).clear();
    assert_eq!(
        s.validate().expect_err("no experts").to_string(),
        "experts: has no experts"
    );
}

#[test]
fn values_must_be_finite_and_clip_positive() {
    let mut s = moe();
    experts(&mut s)[0].layers[1].weight[17] = f32::NAN;
    assert_eq!(
        s.validate().expect_err("NaN").to_string(),
        "experts[0].layers[1].weight[17] is NaN, not finite"
    );
    // Shapes alone are still fine: the robot loop's per-step check does not scan values.
    assert_eq!(s.check_shapes(), Ok(()));

    let mut s = moe();
    s.normalizer.clip = 0.0;
    assert_eq!(
        s.validate().expect_err("clip 0").to_string(),
        "normalizer.clip is 0, must be finite and > 0"
    );

    let mut s = spec(
        8,
        None,
        Activation::LeakyRelu {
            slope: f32::INFINITY,
        },
        4,
        &[3],
        2,
    );
    assert!(
        s.validate()
            .expect_err("slope")
            .to_string()
            .starts_with("mlp.activation.leaky_relu.slope is inf")
    );
    s.normalizer.mean.clear();
    s.normalizer.inv_std.clear();
    assert!(
        s.validate()
            .expect_err("D = 0")
            .to_string()
            .starts_with("normalizer.mean: is empty")
    );
}

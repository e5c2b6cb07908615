//! The reference forward pass: its entry points agree, its errors, and the JSON file.

mod common;

use ahc_onnx::{Activation, Error, PolicySpec, Scratch};
use common::*;

#[test]
fn forward_into_batch_and_row_agree_bit_for_bit() {
    let s = spec(1, Some(K), Activation::Elu, D, &HIDDEN, A);
    let x = rows(2, &s, 5);
    let batch = s.forward_batch(&x);
    let mut scratch = Scratch::new(&s);
    let mut action = vec![0.0; A];
    for (r, xr) in x.chunks_exact(D).enumerate() {
        s.forward_into(xr, &mut scratch, &mut action)
            .expect("valid");
        assert_eq!(
            action,
            batch[r * A..(r + 1) * A],
            "row {r}: forward_into vs forward_batch"
        );
        assert_eq!(action, s.forward(xr), "row {r}: forward_into vs forward");
        let w = s.gate_weights(xr).expect("a mixture");
        assert_eq!(
            scratch.gate(),
            &w[..],
            "row {r}: scratch gate vs gate_weights"
        );
    }
}

#[test]
fn mixture_is_the_gate_weighted_sum_of_the_experts() {
    let s = spec(3, Some(3), Activation::Tanh, 40, &[16], 6);
    let ahc_onnx::Body::Moe { experts, .. } = &s.body else {
        unreachable!()
    };
    let x = rows(4, &s, 1);
    let w = s.gate_weights(&x).expect("a mixture");
    let mut want = vec![0.0f32; 6];
    for (k, e) in experts.iter().enumerate() {
        let single = PolicySpec {
            normalizer: s.normalizer.clone(),
            body: ahc_onnx::Body::Mlp(e.clone()),
        };
        for (y, m) in want.iter_mut().zip(single.forward(&x)) {
            *y += w[k] * m;
        }
    }
    assert_eq!(s.forward(&x), want);
}

#[test]
fn scratch_grows_for_a_bigger_spec() {
    let small = spec(5, None, Activation::Elu, 3, &[2], 1);
    let big = spec(6, Some(2), Activation::Elu, D, &HIDDEN, A);
    let mut scratch = Scratch::new(&small);
    let mut action = vec![0.0; A];
    let x = rows(7, &big, 1);
    big.forward_into(&x, &mut scratch, &mut action)
        .expect("scratch grows");
    assert_eq!(action, big.forward(&x));
}

#[test]
fn forward_into_reports_bad_lengths() {
    let s = spec(8, None, Activation::Elu, 10, &[4], 3);
    let mut scratch = Scratch::new(&s);
    let mut action = vec![0.0; 3];
    let e = s
        .forward_into(&[0.0; 9], &mut scratch, &mut action)
        .expect_err("9 values");
    assert!(matches!(e, Error::Input { found: 9, .. }), "{e}");
    assert_eq!(e.to_string(), "observation of 9 values, expected 10");
    let e = s
        .forward_into(&[0.0; 10], &mut scratch, &mut action[..2])
        .expect_err("short output");
    assert_eq!(e.to_string(), "output buffer of 2 values, expected 3");
    let mut broken = s.clone();
    broken.normalizer.inv_std.pop();
    let e = broken
        .forward_into(&[0.0; 10], &mut scratch, &mut action)
        .expect_err("invalid spec");
    assert!(
        e.to_string()
            .contains("normalizer.inv_std: length is 9, expected 10"),
        "{e}"
    );
}

#[test]
#[should_panic(expected = "a multiple of D = 10")]
fn forward_batch_panics_on_ragged_input() {
    let s = spec(9, None, Activation::Elu, 10, &[4], 3);
    let _ = s.forward_batch(&[0.0; 25]);
}

#[test]
fn plain_mlp_has_no_gate() {
    let s = spec(10, None, Activation::Elu, 10, &[4], 3);
    assert_eq!(s.gate_weights(&[0.0; 10]), None);
    assert_eq!(s.num_experts(), None);
    assert_eq!(s.num_parameters(), 10 * 4 + 4 + 4 * 3 + 3);
}

#[test]
fn json_round_trip_is_exact_and_errors_name_the_file() {
    let s = spec(
        11,
        Some(K),
        Activation::LeakyRelu { slope: 0.2 },
        30,
        &[8, 4],
        5,
    );
    let dir = std::env::temp_dir().join(format!("ahc-onnx-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("policy.json");
    s.write_json(&path).expect("write");
    assert_eq!(PolicySpec::read_json(&path).expect("read"), s);

    let mut broken = s.clone();
    broken.normalizer.clip = -1.0;
    broken.write_json(&path).expect("write");
    let msg = PolicySpec::read_json(&path)
        .expect_err("invalid")
        .to_string();
    assert!(
        msg.contains("policy.json") && msg.contains("normalizer.clip is -1"),
        "{msg}"
    );

    std::fs::write(&path, "{\"normalizer\": 3}").expect("write");
    let msg = PolicySpec::read_json(&path)
        .expect_err("not a spec")
        .to_string();
    assert!(
        msg.contains("policy.json") && msg.contains("line 1"),
        "{msg}"
    );

    let missing = dir.join("missing.json");
    let msg = PolicySpec::read_json(&missing)
        .expect_err("missing")
        .to_string();
    assert!(msg.contains("missing.json"), "{msg}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn activation_serde_form_matches_ahc_nn() {
    let leaky: Activation =
        serde_json::from_str("{\"leaky_relu\": {\"slope\": 0.2}}").expect("parse");
    assert_eq!(leaky, Activation::LeakyRelu { slope: 0.2 });
    assert_eq!(
        serde_json::to_string(&Activation::Elu).expect("json"),
        "\"elu\""
    );
}

//! The ONNX writer checked against an independent runtime: Python onnxruntime's output on the
//! exported model equals the reference forward pass. (See `common` for how it is run.)

mod common;

use ahc_onnx::graph::{ACTION, BATCH, GATE};
use ahc_onnx::{PolicySpec, to_onnx_bytes, write_onnx};
use common::*;

const TOL: f32 = 1e-5;

fn check_spec(seed: u64, spec: &PolicySpec) {
    let bytes = to_onnx_bytes(spec, "ahc-onnx tests").expect("valid spec");
    let x = rows(seed + 1000, spec, 64);
    assert!(
        clipped(spec, &x) > 64 * D / 4,
        "the rows must exercise the clip"
    );
    let report = ort_run_bytes(&bytes, &[&x], D);
    let out = &report.runs[0];
    let reference = spec.forward_batch(&x);
    assert_eq!(out[0].name, ACTION, "first output");
    assert_eq!(out[0].shape, [64, A], "action shape");
    let err = max_abs_diff(&out[0].values, &reference);
    println!(
        "seed {seed}: max |onnxruntime {} - forward| {err:e}, max |action| {:.3}",
        report.version,
        scale_of(&reference)
    );
    assert!(
        err <= TOL,
        "seed {seed}: action differs from forward by {err:e}"
    );
    let scale = scale_of(&reference);
    assert!(
        scale > 0.05,
        "outputs too small ({scale}) for the comparison to mean anything"
    );
    match spec.gate_weights(&x) {
        None => assert_eq!(out.len(), 1, "a plain MLP has only the action output"),
        Some(w) => {
            assert_eq!(out.len(), 2, "a mixture has action and gate outputs");
            assert_eq!(out[1].name, GATE, "second output");
            assert_eq!(
                out[1].shape,
                [64, spec.num_experts().unwrap_or(0)],
                "gate shape"
            );
            let err = max_abs_diff(&out[1].values, &w);
            println!("seed {seed}: max |onnxruntime gate - gate_weights| {err:e}");
            assert!(
                err <= TOL,
                "seed {seed}: gate differs from gate_weights by {err:e}"
            );
        }
    }
}

fn scale_of(v: &[f32]) -> f32 {
    v.iter().fold(0.0f32, |m, x| m.max(x.abs()))
}

#[test]
fn mlp_matches_onnxruntime_for_every_activation() {
    for (i, act) in ACTIVATIONS.into_iter().enumerate() {
        let seed = 10 + i as u64;
        check_spec(seed, &spec(seed, None, act, D, &HIDDEN, A));
    }
}

#[test]
fn moe_matches_onnxruntime_for_every_activation() {
    for (i, act) in ACTIVATIONS.into_iter().enumerate() {
        let seed = 20 + i as u64;
        check_spec(seed, &spec(seed, Some(K), act, D, &HIDDEN, A));
    }
}

#[test]
fn moe_of_three_experts_and_a_deeper_mlp_match_onnxruntime() {
    let act = ACTIVATIONS[0];
    check_spec(30, &spec(30, Some(3), act, D, &[128, 64, 32], A));
    check_spec(31, &spec(31, None, act, D, &[256, 128, 64], A));
}

#[test]
fn batch_dimension_is_symbolic() {
    let s = spec(40, Some(K), ACTIVATIONS[1], D, &HIDDEN, A);
    let bytes = to_onnx_bytes(&s, "t").expect("valid");
    let x1 = rows(42, &s, 1);
    let x7 = rows(48, &s, 7);
    let x50 = rows(50, &s, 7);
    // One session runs all three: the batch is not fixed by the first run.
    let report = ort_run_bytes(&bytes, &[&x1, &x7, &x50], D);
    assert_eq!(
        report.input_shape,
        [serde_json::json!(BATCH), serde_json::json!(D)],
        "onnxruntime reads obs as [{BATCH}, {D}]"
    );
    for (x, out) in [&x1, &x7].into_iter().zip(&report.runs) {
        let n = x.len() / D;
        assert_eq!(out[0].shape, [n, A], "action shape for batch {n}");
        assert_eq!(out[1].shape, [n, K], "gate shape for batch {n}");
        assert!(
            max_abs_diff(&out[0].values, &s.forward_batch(x)) <= TOL,
            "batch {n}"
        );
    }
    // One row through `forward` equals the first row of a batch.
    let out = &report.runs[2];
    assert!(max_abs_diff(&out[0].values[..A], &s.forward(&x50[..D])) <= TOL);
}

#[test]
fn moe_gate_rows_sum_to_one() {
    let s = spec(60, Some(K), ACTIVATIONS[2], D, &HIDDEN, A);
    let x = rows(61, &s, 64);
    let out = ort_run(&to_onnx_bytes(&s, "t").expect("valid"), &x, D);
    let mut spread = 0.0f32;
    for row in out[1].1.chunks_exact(K) {
        let sum: f32 = row.iter().sum();
        assert!((sum - 1.0).abs() < 1e-6, "gate row sums to {sum}");
        assert!(
            row.iter().all(|w| (0.0..=1.0).contains(w)),
            "gate weight outside [0, 1]: {row:?}"
        );
        spread = spread.max((row[0] - row[1]).abs());
    }
    assert!(
        spread > 1e-3,
        "the gate never departs from uniform: the test would not see a swapped weight"
    );
    let reference = s.gate_weights(&x).expect("a mixture");
    for row in reference.chunks_exact(K) {
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn written_file_loads_in_onnxruntime() {
    let s = spec(70, None, ACTIVATIONS[0], D, &HIDDEN, A);
    let dir = std::env::temp_dir().join(format!("ahc-onnx-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("policy.onnx");
    write_onnx(&s, &path).expect("write");
    let bytes = std::fs::read(&path).expect("read back");
    assert_eq!(
        bytes,
        to_onnx_bytes(&s, "ahc-onnx").expect("valid"),
        "file is the model bytes"
    );
    let x = rows(71, &s, 3);
    // The file itself, as written, is what onnxruntime opens.
    let report = ort_run_file(&path, &[&x], D);
    assert!(max_abs_diff(&report.runs[0][0].values, &s.forward_batch(&x)) <= TOL);
    std::fs::remove_dir_all(&dir).expect("clean up");
}

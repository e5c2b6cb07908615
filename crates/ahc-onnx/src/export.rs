//! ONNX export: `PolicySpec -> ModelProto` bytes (IR version 8, opset 17), and a file.
//!
//! The model has one input `obs` `[N, D]` f32 and the outputs `action` `[N, A]` and, for a
//! mixture, `gate` `[N, K]`, with `N` symbolic. The graph is in `graph.rs`.

use std::path::Path;

use crate::error::{Result, SpecError};
use crate::graph::policy_graph;
use crate::onnx_ir::Model;
use crate::spec::PolicySpec;

/// `ModelProto.ir_version` written (IR version 8, ONNX 1.10+).
pub const IR_VERSION: i64 = 8;
/// The ai.onnx operator set the graph uses.
pub const OPSET: i64 = 17;

/// The ONNX model of `spec` as bytes; `producer` goes into `producer_name`.
///
/// The spec is validated first (shapes and finite values).
pub fn to_onnx_bytes(spec: &PolicySpec, producer: &str) -> Result<Vec<u8>, SpecError> {
    spec.validate()?;
    let kind = match spec.num_experts() {
        Some(k) => format!("mixture of {k} experts; outputs action [N, A] and gate [N, K = {k}]"),
        None => "MLP; output action [N, A]".to_string(),
    };
    let model = Model {
        ir_version: IR_VERSION,
        opset: OPSET,
        producer_name: producer.into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        doc_string: format!(
            "ahc policy: obs [N, D = {}] -> normalizer -> {kind}, A = {}",
            spec.input_dim(),
            spec.action_dim()
        ),
        graph: policy_graph(spec),
    };
    Ok(model.encode())
}

/// Writes the ONNX model of `spec` to `path` atomically (temporary file, then rename), with
/// producer `ahc-onnx`. Errors name the spec's problem or the path.
pub fn write_onnx(spec: &PolicySpec, path: impl AsRef<Path>) -> Result<()> {
    let bytes = to_onnx_bytes(spec, "ahc-onnx")?;
    Ok(ahc_atomic::replace(path.as_ref(), &bytes)?)
}

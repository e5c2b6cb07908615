//! The deployable actor as plain data: a burn-free reference forward pass and an ONNX writer.
//!
//! ```text
//! PolicySpec { normalizer, body: Mlp | Moe { experts, gate } }     spec.rs (serde), validate.rs
//!   .forward(x [D]) -> action [A]                                  forward.rs (f32, no alloc
//!   .forward_into(x, &mut Scratch, &mut action)                      with a reused Scratch)
//! to_onnx_bytes(spec, producer) / write_onnx(spec, path)           export.rs, graph.rs
//!   ModelProto, IR 8, opset 17: obs [N, D] -> action [N, A] (+ gate [N, K])
//!   protobuf written by hand                                       proto.rs, onnx_ir.rs
//! PolicySpec::read_json / write_json                               json.rs
//! ```
//!
//! For the student, D = 759 (10 x 69 history ++ 69 current proprioception), A = 20, K = 2;
//! nothing here fixes those numbers.

pub mod error;
mod export;
mod forward;
pub mod graph;
mod json;
pub mod onnx_ir;
pub mod proto;
mod spec;
mod validate;

pub use error::{Error, Result, SpecError};
pub use export::{IR_VERSION, OPSET, to_onnx_bytes, write_onnx};
pub use forward::Scratch;
pub use spec::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec};

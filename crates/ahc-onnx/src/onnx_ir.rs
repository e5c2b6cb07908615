//! The subset of ONNX's protobuf messages this crate writes, and their encoding.
//!
//! Field numbers are those of `onnx.proto` (IR version 8):
//!
//! ```text
//! ModelProto         ir_version 1, producer_name 2, producer_version 3, doc_string 6,
//!                    graph 7, opset_import 8
//! OperatorSetIdProto domain 1, version 2
//! GraphProto         node 1, name 2, initializer 5, input 11, output 12
//! NodeProto          input 1, output 2, name 3, op_type 4, attribute 5
//! AttributeProto     name 1, f 2, i 3, ints 8, type 20 (FLOAT 1, INT 2, INTS 7)
//! TensorProto        dims 1, data_type 2 (FLOAT 1, INT64 7), name 8, raw_data 9
//! ValueInfoProto     name 1, type 2
//! TypeProto          tensor_type 1;  TypeProto.Tensor: elem_type 1, shape 2
//! TensorShapeProto   dim 1;  Dimension: dim_value 1, dim_param 2
//! ```
//!
//! Tensor data go in `raw_data`, little-endian, row-major.

use crate::proto::Writer;

/// ONNX element types used here (`TensorProto.DataType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum DataType {
    /// 32-bit float.
    Float = 1,
    /// 64-bit signed integer.
    Int64 = 7,
}

/// A model: one graph and the default-domain opset it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// `ModelProto.ir_version`.
    pub ir_version: i64,
    /// Version of the default ("ai.onnx") operator set.
    pub opset: i64,
    /// Who wrote it.
    pub producer_name: String,
    /// The writer's version.
    pub producer_version: String,
    /// Free text.
    pub doc_string: String,
    /// The graph.
    pub graph: Graph,
}

/// A graph: nodes in topological order, initializers, inputs and outputs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Graph {
    /// Graph name.
    pub name: String,
    /// Nodes, each after the nodes producing its inputs.
    pub nodes: Vec<Node>,
    /// Constant tensors (weights).
    pub initializers: Vec<Tensor>,
    /// Graph inputs (not the initializers).
    pub inputs: Vec<ValueInfo>,
    /// Graph outputs.
    pub outputs: Vec<ValueInfo>,
}

/// One operator application.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Unique node name.
    pub name: String,
    /// Operator, e.g. `MatMul`.
    pub op_type: String,
    /// Input value names (`""` for an omitted optional input).
    pub inputs: Vec<String>,
    /// Output value names.
    pub outputs: Vec<String>,
    /// Attributes.
    pub attributes: Vec<Attribute>,
}

/// A node attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    /// Attribute name, e.g. `axis`.
    pub name: String,
    /// Its value.
    pub value: AttrValue,
}

/// Attribute values used here.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// `FLOAT`.
    Float(f32),
    /// `INT`.
    Int(i64),
    /// `INTS`.
    Ints(Vec<i64>),
}

/// A constant tensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor {
    /// Value name.
    pub name: String,
    /// Shape (empty for a scalar).
    pub dims: Vec<i64>,
    /// Row-major data; its length is the product of `dims`.
    pub data: TensorData,
}

/// Tensor contents.
#[derive(Debug, Clone, PartialEq)]
pub enum TensorData {
    /// Float elements.
    F32(Vec<f32>),
    /// Int64 elements.
    I64(Vec<i64>),
}

/// A typed graph input or output.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueInfo {
    /// Value name.
    pub name: String,
    /// Element type.
    pub elem_type: DataType,
    /// Shape.
    pub dims: Vec<Dim>,
}

/// One dimension of a value's shape.
#[derive(Debug, Clone, PartialEq)]
pub enum Dim {
    /// A known size.
    Fixed(i64),
    /// A named, run-time size (e.g. the batch `N`).
    Symbolic(String),
}

impl Model {
    /// The `ModelProto` bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        w.int64(1, self.ir_version);
        w.string(2, &self.producer_name);
        w.string(3, &self.producer_version);
        if !self.doc_string.is_empty() {
            w.string(6, &self.doc_string);
        }
        w.message(7, |g| self.graph.encode(g));
        w.message(8, |op| {
            op.string(1, "");
            op.int64(2, self.opset);
        });
        w.into_bytes()
    }
}

impl Graph {
    fn encode(&self, w: &mut Writer) {
        for node in &self.nodes {
            w.message(1, |n| node.encode(n));
        }
        w.string(2, &self.name);
        for t in &self.initializers {
            w.message(5, |m| t.encode(m));
        }
        for v in &self.inputs {
            w.message(11, |m| v.encode(m));
        }
        for v in &self.outputs {
            w.message(12, |m| v.encode(m));
        }
    }
}

impl Node {
    fn encode(&self, w: &mut Writer) {
        for i in &self.inputs {
            w.string(1, i);
        }
        for o in &self.outputs {
            w.string(2, o);
        }
        w.string(3, &self.name);
        w.string(4, &self.op_type);
        for a in &self.attributes {
            w.message(5, |m| a.encode(m));
        }
    }
}

impl Attribute {
    fn encode(&self, w: &mut Writer) {
        w.string(1, &self.name);
        match &self.value {
            AttrValue::Float(f) => {
                w.float(2, *f);
                w.int32(20, 1);
            }
            AttrValue::Int(i) => {
                w.int64(3, *i);
                w.int32(20, 2);
            }
            AttrValue::Ints(v) => {
                for i in v {
                    w.int64(8, *i);
                }
                w.int32(20, 7);
            }
        }
    }
}

impl Tensor {
    fn encode(&self, w: &mut Writer) {
        for d in &self.dims {
            w.int64(1, *d);
        }
        let (elem, raw) = match &self.data {
            TensorData::F32(v) => (
                DataType::Float,
                v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ),
            TensorData::I64(v) => (
                DataType::Int64,
                v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>(),
            ),
        };
        w.int32(2, elem as i32);
        w.string(8, &self.name);
        w.bytes(9, &raw);
    }
}

impl ValueInfo {
    fn encode(&self, w: &mut Writer) {
        w.string(1, &self.name);
        w.message(2, |ty| {
            ty.message(1, |tensor| {
                tensor.int32(1, self.elem_type as i32);
                tensor.message(2, |shape| {
                    for d in &self.dims {
                        shape.message(1, |dim| match d {
                            Dim::Fixed(n) => dim.int64(1, *n),
                            Dim::Symbolic(s) => dim.string(2, s),
                        });
                    }
                });
            });
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_float_initializer_bytes() {
        let t = Tensor {
            name: "c".into(),
            dims: vec![],
            data: TensorData::F32(vec![1.0]),
        };
        let mut w = Writer::new();
        t.encode(&mut w);
        // data_type FLOAT, name "c", raw_data 00 00 80 3f; no dims for a scalar.
        assert_eq!(
            w.into_bytes(),
            [
                0x10, 0x01, 0x42, 0x01, b'c', 0x4a, 0x04, 0x00, 0x00, 0x80, 0x3f
            ]
        );
    }

    #[test]
    fn symbolic_and_fixed_dims() {
        let v = ValueInfo {
            name: "x".into(),
            elem_type: DataType::Float,
            dims: vec![Dim::Symbolic("N".into()), Dim::Fixed(3)],
        };
        let mut w = Writer::new();
        v.encode(&mut w);
        let dims = [0x0a, 0x03, 0x12, 0x01, b'N', 0x0a, 0x02, 0x08, 0x03];
        let shape = [&[0x12, dims.len() as u8][..], &dims].concat();
        let tensor = [&[0x08, 0x01][..], &shape].concat();
        let ty = [&[0x0a, tensor.len() as u8][..], &tensor].concat();
        let expected = [&[0x0a, 0x01, b'x', 0x12, ty.len() as u8][..], &ty].concat();
        assert_eq!(w.into_bytes(), expected);
    }
}

//! The policy as an ONNX graph (standard ai.onnx ops, opset 17).
//!
//! ```text
//! obs [N, D] -Sub(mean)-> -Mul(inv_std)-> -Clip(-clip, clip)-> z [N, D]
//! MLP:  h -MatMul(W_i [in, out])-> -Add(b_i [out])-> -Elu|LeakyRelu|Tanh-> ... (no activation
//!       after the last layer)
//! Mlp:  action = MLP(z)                                              [N, A]
//! Moe:  gate = Softmax(MLP_gate(z), axis 1)                          [N, K]
//!       w_k = Split(gate, axis 1, [1; K])[k]                         [N, 1]
//!       action = Add(... Add(Mul(MLP_0(z), w_0), Mul(MLP_1(z), w_1)) ...)   [N, A]
//! ```
//!
//! Initializers are named as `ahc-nn`'s parameters: `normalizer.mean`, `normalizer.inv_std`,
//! `normalizer.clip_min`, `normalizer.clip_max` (scalars), `{mlp|experts.k|gate}.layers.i.weight`
//! `[in, out]` and `.bias` `[out]`. The batch dimension is the symbol `N`.

use crate::onnx_ir::{
    AttrValue, Attribute, DataType, Dim, Graph, Node, Tensor, TensorData, ValueInfo,
};
use crate::spec::{Activation, Body, MlpSpec, PolicySpec};

/// Graph input name: the raw observation `[N, D]`.
pub const INPUT: &str = "obs";
/// Graph output name: the action mean `[N, A]`.
pub const ACTION: &str = "action";
/// Graph output name (mixture only): the gate weights `[N, K]`.
pub const GATE: &str = "gate";
/// The symbolic batch dimension.
pub const BATCH: &str = "N";

/// The graph of a spec whose shapes have been checked (`PolicySpec::check_shapes`).
pub fn policy_graph(spec: &PolicySpec) -> Graph {
    let mut b = Builder::default();
    let z = normalizer(&mut b, spec);
    let batch = || Dim::Symbolic(BATCH.into());
    let mut outputs = vec![ValueInfo {
        name: ACTION.into(),
        elem_type: DataType::Float,
        dims: vec![batch(), Dim::Fixed(spec.action_dim() as i64)],
    }];
    match &spec.body {
        Body::Mlp(mlp) => {
            mlp_nodes(&mut b, "mlp", mlp, &z, Some(ACTION));
        }
        Body::Moe { experts, gate } => {
            moe_nodes(&mut b, experts, gate, &z);
            outputs.push(ValueInfo {
                name: GATE.into(),
                elem_type: DataType::Float,
                dims: vec![batch(), Dim::Fixed(experts.len() as i64)],
            });
        }
    }
    Graph {
        name: "ahc_policy".into(),
        nodes: b.nodes,
        initializers: b.initializers,
        inputs: vec![ValueInfo {
            name: INPUT.into(),
            elem_type: DataType::Float,
            dims: vec![batch(), Dim::Fixed(spec.input_dim() as i64)],
        }],
        outputs,
    }
}

/// Nodes and initializers being collected; every value is named after the node making it.
#[derive(Default)]
struct Builder {
    nodes: Vec<Node>,
    initializers: Vec<Tensor>,
}

impl Builder {
    fn constant(&mut self, name: String, dims: Vec<i64>, data: TensorData) -> String {
        self.initializers.push(Tensor {
            name: name.clone(),
            dims,
            data,
        });
        name
    }

    fn floats(&mut self, name: String, dims: Vec<i64>, data: &[f32]) -> String {
        self.constant(name, dims, TensorData::F32(data.to_vec()))
    }

    /// A one-output node; its output is `output`, or the node's name.
    fn node(
        &mut self,
        name: String,
        op: &str,
        inputs: &[&str],
        attrs: Vec<Attribute>,
        output: Option<&str>,
    ) -> String {
        let out = output.map_or_else(|| name.clone(), str::to_string);
        self.nodes.push(Node {
            name,
            op_type: op.into(),
            inputs: inputs.iter().map(|s| s.to_string()).collect(),
            outputs: vec![out.clone()],
            attributes: attrs,
        });
        out
    }
}

fn attr(name: &str, value: AttrValue) -> Attribute {
    Attribute {
        name: name.into(),
        value,
    }
}

/// `obs -> z`.
fn normalizer(b: &mut Builder, spec: &PolicySpec) -> String {
    let n = &spec.normalizer;
    let d = n.mean.len() as i64;
    let mean = b.floats("normalizer.mean".into(), vec![d], &n.mean);
    let inv_std = b.floats("normalizer.inv_std".into(), vec![d], &n.inv_std);
    let lo = b.floats("normalizer.clip_min".into(), vec![], &[-n.clip]);
    let hi = b.floats("normalizer.clip_max".into(), vec![], &[n.clip]);
    let centered = b.node(
        "normalizer/Sub".into(),
        "Sub",
        &[INPUT, &mean],
        vec![],
        None,
    );
    let scaled = b.node(
        "normalizer/Mul".into(),
        "Mul",
        &[&centered, &inv_std],
        vec![],
        None,
    );
    b.node(
        "normalizer/Clip".into(),
        "Clip",
        &[&scaled, &lo, &hi],
        vec![],
        None,
    )
}

/// `input -> MLP(input)`; the last layer's output is named `output` if given.
fn mlp_nodes(
    b: &mut Builder,
    prefix: &str,
    mlp: &MlpSpec,
    input: &str,
    output: Option<&str>,
) -> String {
    let last = mlp.layers.len() - 1;
    let mut h = input.to_string();
    for (i, layer) in mlp.layers.iter().enumerate() {
        let p = format!("{prefix}.layers.{i}");
        let dims = vec![layer.in_dim as i64, layer.out_dim as i64];
        let w = b.floats(format!("{p}.weight"), dims, &layer.weight);
        let bias = b.floats(format!("{p}.bias"), vec![layer.out_dim as i64], &layer.bias);
        let mm = b.node(format!("{p}/MatMul"), "MatMul", &[&h, &w], vec![], None);
        let out_name = if i == last { output } else { None };
        h = b.node(format!("{p}/Add"), "Add", &[&mm, &bias], vec![], out_name);
        if i != last {
            h = match mlp.activation {
                Activation::Elu => b.node(
                    format!("{p}/Elu"),
                    "Elu",
                    &[&h],
                    vec![attr("alpha", AttrValue::Float(1.0))],
                    None,
                ),
                Activation::LeakyRelu { slope } => b.node(
                    format!("{p}/LeakyRelu"),
                    "LeakyRelu",
                    &[&h],
                    vec![attr("alpha", AttrValue::Float(slope))],
                    None,
                ),
                Activation::Tanh => b.node(format!("{p}/Tanh"), "Tanh", &[&h], vec![], None),
            };
        }
    }
    h
}

/// `z -> gate [N, K]` and `action [N, A]`.
fn moe_nodes(b: &mut Builder, experts: &[MlpSpec], gate: &MlpSpec, z: &str) {
    let k = experts.len();
    let logits = mlp_nodes(b, "gate", gate, z, None);
    b.node(
        "gate/Softmax".into(),
        "Softmax",
        &[&logits],
        vec![attr("axis", AttrValue::Int(1))],
        Some(GATE),
    );
    let sizes = b.constant(
        "gate.split_sizes".into(),
        vec![k as i64],
        TensorData::I64(vec![1; k]),
    );
    let weights: Vec<String> = (0..k).map(|i| format!("gate/Split.{i}")).collect();
    b.nodes.push(Node {
        name: "gate/Split".into(),
        op_type: "Split".into(),
        inputs: vec![GATE.into(), sizes],
        outputs: weights.clone(),
        attributes: vec![attr("axis", AttrValue::Int(1))],
    });
    let mut acc: Option<String> = None;
    for (i, (expert, w)) in experts.iter().zip(&weights).enumerate() {
        let mean = mlp_nodes(b, &format!("experts.{i}"), expert, z, None);
        let last = i + 1 == k;
        let prod_out = if last && acc.is_none() {
            Some(ACTION)
        } else {
            None
        };
        let prod = b.node(
            format!("experts.{i}/Mul"),
            "Mul",
            &[&mean, w],
            vec![],
            prod_out,
        );
        acc = Some(match acc {
            None => prod,
            Some(sum) => {
                let out = if last { Some(ACTION) } else { None };
                b.node(format!("moe/Add.{i}"), "Add", &[&sum, &prod], vec![], out)
            }
        });
    }
}

//! The deployable policy as plain data.
//!
//! ```text
//! x [B, D]                      raw observation (the student: D = 759 = 10 x 69 history ++ 69)
//! z = clamp((x - mean) * inv_std, -clip, clip)            mean, inv_std: [D]; clip: scalar
//! Body::Mlp:  action = MLP(z)                             [B, A]
//! Body::Moe:  w = softmax(MLP_gate(z), axis 1)            [B, K]
//!             action = sum_k w[:, k] * MLP_k(z)           [B, A]
//! MLP: h <- h W_i + b_i for i = 0..L-1, the activation after every layer but the last
//! ```
//!
//! `Dense::weight` is `[in_dim, out_dim]` row-major (element `(i, o)` at `i * out_dim + o`), the
//! layout burn's `Linear` stores. All values are f32, in the units of the observation and action
//! the policy was trained on (this crate does not interpret them). The serde form is the plain
//! field layout; `Activation` matches `ahc-nn`'s TOML form (`"elu"`, `"tanh"`,
//! `{ leaky_relu = { slope = 0.2 } }`).

use serde::{Deserialize, Serialize};

/// A fully connected layer `y = x W + b`: `[B, in_dim] -> [B, out_dim]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dense {
    /// Input width.
    pub in_dim: usize,
    /// Output width.
    pub out_dim: usize,
    /// `[in_dim, out_dim]`, row-major.
    pub weight: Vec<f32>,
    /// `[out_dim]`.
    pub bias: Vec<f32>,
}

/// The activation after every hidden layer of an MLP (never after the output layer).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Activation {
    /// `x` for `x > 0`, `exp(x) - 1` otherwise (alpha 1).
    Elu,
    /// `x` for `x >= 0`, `slope * x` otherwise.
    LeakyRelu {
        /// Slope of the negative side.
        slope: f32,
    },
    /// `tanh(x)`.
    Tanh,
}

/// A multilayer perceptron: `layers[0].in_dim -> ... -> layers[L-1].out_dim`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpSpec {
    /// The layers in order; at least one.
    pub layers: Vec<Dense>,
    /// Applied after every layer except the last.
    pub activation: Activation,
}

/// The frozen running normalizer: `z = clamp((x - mean) * inv_std, -clip, clip)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normalizer {
    /// Per-feature mean, `[D]`.
    pub mean: Vec<f32>,
    /// Per-feature `1 / (std + epsilon)`, `[D]`.
    pub inv_std: Vec<f32>,
    /// Normalized values are clamped to `[-clip, clip]` (5.0 in training); positive, finite.
    pub clip: f32,
}

/// What maps the normalized observation to the action mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Body {
    /// Mixture of experts: K experts `[B, D] -> [B, A]` and a gate `[B, D] -> [B, K]` logits.
    Moe {
        /// The K experts, all with the same input and output widths.
        experts: Vec<MlpSpec>,
        /// The gate; its output width is K.
        gate: MlpSpec,
    },
    /// One MLP `[B, D] -> [B, A]`.
    Mlp(MlpSpec),
}

/// The deployable actor: normalizer then body; the output is the action mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicySpec {
    /// Observation normalizer (width D).
    pub normalizer: Normalizer,
    /// The network.
    pub body: Body,
}

impl MlpSpec {
    /// Input width (0 for an MLP without layers, which `validate` rejects).
    pub fn input_dim(&self) -> usize {
        self.layers.first().map_or(0, |l| l.in_dim)
    }

    /// Output width (0 for an MLP without layers).
    pub fn output_dim(&self) -> usize {
        self.layers.last().map_or(0, |l| l.out_dim)
    }

    /// The widest layer output (the scratch a forward pass needs per buffer).
    pub fn max_width(&self) -> usize {
        self.layers.iter().map(|l| l.out_dim).max().unwrap_or(0)
    }
}

impl PolicySpec {
    /// Observation width D.
    pub fn input_dim(&self) -> usize {
        self.normalizer.mean.len()
    }

    /// Action width A.
    pub fn action_dim(&self) -> usize {
        match &self.body {
            Body::Moe { experts, .. } => experts.first().map_or(0, MlpSpec::output_dim),
            Body::Mlp(mlp) => mlp.output_dim(),
        }
    }

    /// Number of experts K (`None` for a plain MLP).
    pub fn num_experts(&self) -> Option<usize> {
        match &self.body {
            Body::Moe { experts, .. } => Some(experts.len()),
            Body::Mlp(_) => None,
        }
    }

    /// The MLPs of the body, gate last for a mixture.
    pub fn mlps(&self) -> Vec<&MlpSpec> {
        match &self.body {
            Body::Moe { experts, gate } => experts.iter().chain(std::iter::once(gate)).collect(),
            Body::Mlp(mlp) => vec![mlp],
        }
    }

    /// The widest layer output of any MLP of the body (no allocation).
    pub fn max_width(&self) -> usize {
        match &self.body {
            Body::Moe { experts, gate } => experts
                .iter()
                .map(MlpSpec::max_width)
                .fold(gate.max_width(), usize::max),
            Body::Mlp(mlp) => mlp.max_width(),
        }
    }

    /// Number of parameters (weights and biases of every layer; the normalizer not counted).
    pub fn num_parameters(&self) -> usize {
        self.mlps()
            .iter()
            .flat_map(|m| m.layers.iter())
            .map(|l| l.weight.len() + l.bias.len())
            .sum()
    }
}

//! `PolicySpec::validate`: every shape, every value finite, the scalars in range.
//!
//! Locations are written as in the serde form: `normalizer.inv_std`, `mlp.layers[0].weight`,
//! `experts[1].layers[2].bias`, `gate.layers[0].in_dim`. The shape check allocates nothing
//! unless it fails (the robot loop runs it every step).

use std::fmt;

use crate::error::SpecError;
use crate::spec::{Activation, Body, MlpSpec, PolicySpec};

/// Which MLP of the body, written as its serde path.
#[derive(Debug, Clone, Copy)]
enum Which {
    Mlp,
    Expert(usize),
    Gate,
}

impl fmt::Display for Which {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Which::Mlp => write!(f, "mlp"),
            Which::Expert(k) => write!(f, "experts[{k}]"),
            Which::Gate => write!(f, "gate"),
        }
    }
}

impl PolicySpec {
    /// Checks the whole spec: shapes (cheap, `O(layers)`), then that every parameter and the
    /// normalizer are finite (`O(parameters)`). Call once after loading.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.check_shapes()?;
        self.check_values()
    }

    /// The shape half of `validate`: every size, and the scalars' ranges. After it succeeds a
    /// forward pass cannot index out of bounds.
    pub fn check_shapes(&self) -> Result<(), SpecError> {
        let d = self.input_dim();
        let norm = &self.normalizer;
        if d == 0 {
            return Err(empty(
                "normalizer.mean".into(),
                "is empty (input width D = 0)",
            ));
        }
        if norm.inv_std.len() != d {
            return Err(shape(
                "normalizer.inv_std".into(),
                "length",
                norm.inv_std.len(),
                d,
                "the input width D = normalizer.mean's length".into(),
            ));
        }
        if !(norm.clip.is_finite() && norm.clip > 0.0) {
            return Err(SpecError::Value {
                at: "normalizer.clip".into(),
                value: norm.clip,
                rule: "finite and > 0",
            });
        }
        match &self.body {
            Body::Mlp(mlp) => check_mlp(Which::Mlp, mlp, d),
            Body::Moe { experts, gate } => {
                let Some(first) = experts.first() else {
                    return Err(empty("experts".into(), "has no experts"));
                };
                let a = first.output_dim();
                for (k, expert) in experts.iter().enumerate() {
                    check_mlp(Which::Expert(k), expert, d)?;
                    if expert.output_dim() != a {
                        return Err(shape(
                            format!("experts[{k}].layers[{}].out_dim", expert.layers.len() - 1),
                            "action width",
                            expert.output_dim(),
                            a,
                            "experts[0]'s action width".into(),
                        ));
                    }
                }
                check_mlp(Which::Gate, gate, d)?;
                if gate.output_dim() != experts.len() {
                    return Err(shape(
                        format!("gate.layers[{}].out_dim", gate.layers.len() - 1),
                        "gate width",
                        gate.output_dim(),
                        experts.len(),
                        "the number of experts K".into(),
                    ));
                }
                Ok(())
            }
        }
    }

    fn check_values(&self) -> Result<(), SpecError> {
        finite("normalizer.mean", &self.normalizer.mean)?;
        finite("normalizer.inv_std", &self.normalizer.inv_std)?;
        let named: Vec<(Which, &MlpSpec)> = match &self.body {
            Body::Mlp(mlp) => vec![(Which::Mlp, mlp)],
            Body::Moe { experts, gate } => experts
                .iter()
                .enumerate()
                .map(|(k, e)| (Which::Expert(k), e))
                .chain(std::iter::once((Which::Gate, gate)))
                .collect(),
        };
        for (which, mlp) in named {
            if let Activation::LeakyRelu { slope } = mlp.activation
                && !slope.is_finite()
            {
                return Err(SpecError::Value {
                    at: format!("{which}.activation.leaky_relu.slope"),
                    value: slope,
                    rule: "finite",
                });
            }
            for (i, layer) in mlp.layers.iter().enumerate() {
                finite(&format!("{which}.layers[{i}].weight"), &layer.weight)?;
                finite(&format!("{which}.layers[{i}].bias"), &layer.bias)?;
            }
        }
        Ok(())
    }
}

/// One MLP fed `input_dim` values: the layers chain, weight and bias lengths, no zero widths.
fn check_mlp(which: Which, mlp: &MlpSpec, input_dim: usize) -> Result<(), SpecError> {
    if mlp.layers.is_empty() {
        return Err(empty(format!("{which}.layers"), "has no layers"));
    }
    let mut feeding = input_dim;
    for (i, layer) in mlp.layers.iter().enumerate() {
        if layer.in_dim != feeding {
            let source = if i == 0 {
                "the input width D".to_string()
            } else {
                format!("{which}.layers[{}].out_dim", i - 1)
            };
            let at = format!("{which}.layers[{i}].in_dim");
            return Err(shape(at, "in_dim", layer.in_dim, feeding, source));
        }
        if layer.out_dim == 0 {
            return Err(empty(format!("{which}.layers[{i}].out_dim"), "is 0"));
        }
        let weights = layer.in_dim * layer.out_dim;
        if layer.weight.len() != weights {
            let rule = format!("in_dim x out_dim = {} x {}", layer.in_dim, layer.out_dim);
            let at = format!("{which}.layers[{i}].weight");
            return Err(shape(at, "length", layer.weight.len(), weights, rule));
        }
        if layer.bias.len() != layer.out_dim {
            let at = format!("{which}.layers[{i}].bias");
            return Err(shape(
                at,
                "length",
                layer.bias.len(),
                layer.out_dim,
                "out_dim".into(),
            ));
        }
        feeding = layer.out_dim;
    }
    Ok(())
}

fn shape(at: String, what: &'static str, found: usize, expected: usize, rule: String) -> SpecError {
    SpecError::Shape {
        at,
        what,
        found,
        expected,
        rule,
    }
}

fn empty(at: String, what: &'static str) -> SpecError {
    SpecError::Empty { at, what }
}

fn finite(at: &str, values: &[f32]) -> Result<(), SpecError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SpecError::NonFinite {
            at: at.into(),
            index,
            value: values[index],
        }),
    }
}

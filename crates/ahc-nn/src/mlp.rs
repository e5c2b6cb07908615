//! Multi-layer perceptron: `Linear` layers with an activation between them and a linear output.
//!
//! Shapes: `forward([B, in]) -> [B, out]`. Parameters are named `layers.{i}.weight` (`[in_i,
//! out_i]`, burn's row layout: `y = x W + b`) and `layers.{i}.bias` (`[out_i]`).
//!
//! [`Mlp::input_vjp`] is the hand-written vector-Jacobian product `g^T d out / d x`, built from
//! the forward pass's pre-activations with ordinary ops, so that a loss on it (the AMP gradient
//! penalty) can be differentiated by an ordinary backward.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

use crate::activation::Activation;

/// `in -> hidden[0] -> ... -> hidden[n-1] -> out`, activation after every hidden layer, none
/// after the output.
#[derive(Module, Debug)]
pub struct Mlp {
    /// The linear layers, `hidden.len() + 1` of them.
    pub layers: Vec<Linear>,
    /// The activation between layers.
    #[module(skip)]
    pub activation: Activation,
    /// Input width.
    pub in_dim: usize,
    /// Output width.
    pub out_dim: usize,
}

impl Mlp {
    /// An ELU MLP with burn's default (PyTorch-like, `U(-1/sqrt(in), 1/sqrt(in))`) init.
    pub fn new(in_dim: usize, hidden: &[usize], out_dim: usize, device: &Device) -> Self {
        Self::with_activation(in_dim, hidden, out_dim, Activation::Elu, device)
    }

    /// An MLP with the given activation between layers.
    pub fn with_activation(
        in_dim: usize,
        hidden: &[usize],
        out_dim: usize,
        activation: Activation,
        device: &Device,
    ) -> Self {
        assert!(
            in_dim > 0 && out_dim > 0,
            "Mlp: in_dim and out_dim must be > 0"
        );
        let mut widths = Vec::with_capacity(hidden.len() + 2);
        widths.push(in_dim);
        widths.extend_from_slice(hidden);
        widths.push(out_dim);
        let layers = widths
            .windows(2)
            .map(|w| LinearConfig::new(w[0], w[1]).init(device))
            .collect();
        Self {
            layers,
            activation,
            in_dim,
            out_dim,
        }
    }

    /// `[B, in] -> [B, out]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut h = x; // [B, in]
        for (i, layer) in self.layers.iter().enumerate() {
            let z = layer.forward(h); // [B, out_i]
            h = if i < last {
                self.activation.apply(z)
            } else {
                z
            };
        }
        h // [B, out]
    }

    /// Forward pass that also returns the pre-activation of every hidden layer
    /// (`[B, hidden[i]]`, `hidden.len()` tensors).
    pub fn forward_trace(&self, x: Tensor<2>) -> (Tensor<2>, Vec<Tensor<2>>) {
        let last = self.layers.len() - 1;
        let mut pre = Vec::with_capacity(last);
        let mut h = x; // [B, in]
        for (i, layer) in self.layers.iter().enumerate() {
            let z = layer.forward(h); // [B, out_i]
            if i < last {
                pre.push(z.clone());
                h = self.activation.apply(z);
            } else {
                h = z;
            }
        }
        (h, pre)
    }

    /// Vector-Jacobian product `g^T (d out / d x)` per row: `x [B, in]`, `out_grad [B, out]` ->
    /// `[B, in]`, backpropagated by hand: `g <- (g W_l^T) * phi'(z_{l-1})`.
    ///
    /// Every op is an ordinary differentiable tensor op, so on an autodiff device the result
    /// is differentiable with respect to the parameters (through `W_l` and `z_l`).
    pub fn input_vjp(&self, x: Tensor<2>, out_grad: Tensor<2>) -> Tensor<2> {
        let (_, pre) = self.forward_trace(x);
        let mut g = out_grad; // [B, out]
        for l in (0..self.layers.len()).rev() {
            let w_t = self.layers[l].weight.val().transpose(); // [out_l, in_l]
            g = g.matmul(w_t); // [B, in_l]
            if l > 0 {
                g = g * self.activation.derivative(pre[l - 1].clone()); // [B, in_l]
            }
        }
        g // [B, in]
    }
}

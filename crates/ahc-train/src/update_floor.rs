//! The matrix-product floor of a teacher's PPO update: the products of its layers alone,
//! timed bare (no autodiff, no activation, no optimizer), against which `ahc bench learn`
//! reads the update it measured.
//!
//! Per sample and layer `in -> out` a forward and backward pass holds three products of
//! `in * out` multiply-adds each: the forward `x W`, the weight gradient `x^T g` and the input
//! gradient `g W^T`; the input gradient is left out where nothing upstream needs it (the first
//! layer of the history encoder and of every critic: their inputs are data).

use std::time::Instant;

use ahc_nn::NetConfig;
use burn::prelude::*;

/// One linear layer of the update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer {
    pub inputs: usize,
    pub outputs: usize,
    /// Whether the backward pass needs the gradient of this layer's input.
    pub input_grad: bool,
}

/// The teacher's layers (history encoder, actor, `groups` critics) for these widths, as
/// `teacher_ac::teacher` builds them.
pub fn teacher_layers(
    net: &NetConfig,
    history_dim: usize,
    actor_in: usize,
    critic_dim: usize,
    actions: usize,
    groups: usize,
) -> Vec<Layer> {
    let mlp = |inputs: usize, hidden: &[usize], outputs: usize, first_grad: bool| {
        let mut widths = vec![inputs];
        widths.extend_from_slice(hidden);
        widths.push(outputs);
        widths
            .windows(2)
            .enumerate()
            .map(|(i, w)| Layer {
                inputs: w[0],
                outputs: w[1],
                input_grad: i > 0 || first_grad,
            })
            .collect::<Vec<_>>()
    };
    let mut layers = mlp(history_dim, &net.encoder_hidden, net.latent_dim, false);
    // The actor's input holds the latent, whose gradient trains the encoder.
    layers.extend(mlp(
        net.latent_dim + actor_in,
        &net.actor_hidden,
        actions,
        true,
    ));
    for _ in 0..groups {
        layers.extend(mlp(critic_dim, &net.critic_hidden, 1, false));
    }
    layers
}

/// Floating-point operations of one sample's forward and backward pass through `layers`
/// (2 per multiply-add).
pub fn flop_per_sample(layers: &[Layer]) -> f64 {
    layers
        .iter()
        .map(|l| {
            let products = if l.input_grad { 3.0 } else { 2.0 };
            products * 2.0 * (l.inputs * l.outputs) as f64
        })
        .sum()
}

/// Seconds on this thread for the products of one forward and backward pass of `rows` samples
/// through `layers` (best of `repeats`, after one warm-up), on the inference device.
pub fn products_seconds(layers: &[Layer], rows: usize, repeats: usize) -> f64 {
    let dev = ahc_nn::device();
    let full = |r: usize, c: usize| Tensor::<2>::full([r, c], 0.01, &dev);
    let operands: Vec<_> = layers
        .iter()
        .map(|l| {
            (
                full(rows, l.inputs),
                full(l.inputs, l.outputs),
                full(rows, l.outputs),
            )
        })
        .collect();
    let pass = || {
        for ((x, w, g), l) in operands.iter().zip(layers) {
            let _ = x.clone().matmul(w.clone()).into_data(); // forward
            let _ = x.clone().transpose().matmul(g.clone()).into_data(); // weight gradient
            if l.input_grad {
                let _ = g.clone().matmul(w.clone().transpose()).into_data();
            }
        }
    };
    pass();
    (0..repeats.max(1))
        .map(|_| {
            let t = Instant::now();
            pass();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_teachers_layers_and_their_arithmetic() {
        let net = NetConfig::cpu();
        let layers = teacher_layers(&net, 690, 120, 120, 20, 4);
        // Encoder 690-256-128-32, actor 152-256-128-64-20, four critics 120-256-128-1.
        assert_eq!(layers.len(), 3 + 4 + 4 * 3);
        assert_eq!(
            layers[0],
            Layer {
                inputs: 690,
                outputs: 256,
                input_grad: false
            }
        );
        assert_eq!((layers[3].inputs, layers[3].input_grad), (32 + 120, true));
        assert!(!layers[7].input_grad && layers[8].input_grad);
        let macs: usize = layers.iter().map(|l| l.inputs * l.outputs).sum();
        let first: usize = [0, 7, 10, 13, 16]
            .iter()
            .map(|&i| layers[i].inputs * layers[i].outputs)
            .sum();
        assert_eq!(flop_per_sample(&layers), (6 * macs - 2 * first) as f64);
        assert!(products_seconds(&layers[..2], 8, 1) > 0.0);
    }
}

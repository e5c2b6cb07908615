//! Shared by the integration tests: a seeded random MoE student (759 -> [32] -> 20, 2 experts
//! and a gate) and temporary folders.

#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use ahc_onnx::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Input width of the student: 10 x 69 history + 69.
pub const D: usize = 759;
/// Actions.
pub const A: usize = 20;
/// Hidden width.
pub const H: usize = 32;

fn dense(rng: &mut Pcg64, in_dim: usize, out_dim: usize, scale: f32) -> Dense {
    let w = scale / (in_dim as f32).sqrt();
    Dense {
        in_dim,
        out_dim,
        weight: (0..in_dim * out_dim)
            .map(|_| rng.random_range(-w..w))
            .collect(),
        bias: (0..out_dim).map(|_| rng.random_range(-0.1..0.1)).collect(),
    }
}

fn mlp(rng: &mut Pcg64, out_dim: usize, out_scale: f32) -> MlpSpec {
    MlpSpec {
        layers: vec![dense(rng, D, H, 2.0), dense(rng, H, out_dim, out_scale)],
        activation: Activation::Elu,
    }
}

/// A student with seeded random weights: normalizer with random mean and scale, two experts
/// and a gate, each 759 -> 32 -> out. Actions are O(1) (targets move by ~0.25 rad).
pub fn random_student(seed: u64) -> PolicySpec {
    let mut rng = Pcg64::seed_from_u64(seed);
    let normalizer = Normalizer {
        mean: (0..D).map(|_| rng.random_range(-0.1..0.1)).collect(),
        inv_std: (0..D).map(|_| rng.random_range(0.5..2.0)).collect(),
        clip: 5.0,
    };
    let experts = vec![mlp(&mut rng, A, 2.0), mlp(&mut rng, A, 2.0)];
    let gate = mlp(&mut rng, 2, 1.0);
    PolicySpec {
        normalizer,
        body: Body::Moe { experts, gate },
    }
}

/// A fresh, empty folder under the system temp dir, unique per call (tests of one binary run
/// in parallel threads).
pub fn temp_dir(tag: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("ahc-deploy-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

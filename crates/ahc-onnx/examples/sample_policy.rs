//! Writes a seeded random policy of the student's size (D 759, A 20, K 2 experts, hidden
//! [512, 256, 128] for experts and gate as in the paper, Elu) for checking the deployment path with other tools, without a trained net:
//!
//! ```text
//! cargo run --release -p ahc-onnx --example sample_policy -- DIR [SEED]
//!   DIR/policy.json   the PolicySpec
//!   DIR/policy.onnx   its ONNX model
//!   DIR/rows.json     {"obs": [[759 values] x 8], "action": [[20] x 8], "gate": [[2] x 8]}
//!                     from the reference forward pass
//! and prints the time of one `forward_into` (the robot's per-step cost).
//! ```

use std::path::PathBuf;
use std::time::Instant;

use ahc_onnx::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec, Scratch, write_onnx};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const D: usize = 759;
const A: usize = 20;
const K: usize = 2;
const HIDDEN: [usize; 3] = [512, 256, 128];
const ROWS: usize = 8;

fn mlp(rng: &mut Pcg64, out: usize) -> MlpSpec {
    let widths = [D, HIDDEN[0], HIDDEN[1], HIDDEN[2], out];
    let layers = widths
        .windows(2)
        .map(|w| {
            let bound = 1.0 / (w[0] as f32).sqrt();
            let mut draw = |n: usize| (0..n).map(|_| rng.random_range(-bound..bound)).collect();
            Dense {
                in_dim: w[0],
                out_dim: w[1],
                weight: draw(w[0] * w[1]),
                bias: draw(w[1]),
            }
        })
        .collect();
    MlpSpec {
        layers,
        activation: Activation::Elu,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: sample_policy DIR [SEED]")?);
    let seed: u64 = match args.next() {
        Some(s) => s.parse().map_err(|e| format!("SEED {s:?}: {e}"))?,
        None => 0,
    };
    let mut rng = Pcg64::seed_from_u64(seed);
    let normalizer = Normalizer {
        mean: (0..D).map(|_| rng.random_range(-1.0..1.0)).collect(),
        inv_std: (0..D).map(|_| rng.random_range(0.2..3.0)).collect(),
        clip: 5.0,
    };
    let experts = (0..K).map(|_| mlp(&mut rng, A)).collect();
    let gate = mlp(&mut rng, K);
    let spec = PolicySpec {
        normalizer,
        body: Body::Moe { experts, gate },
    };
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    spec.write_json(dir.join("policy.json"))?;
    write_onnx(&spec, dir.join("policy.onnx"))?;

    let obs: Vec<Vec<f32>> = (0..ROWS)
        .map(|_| {
            let nz = &spec.normalizer;
            nz.mean
                .iter()
                .zip(&nz.inv_std)
                .map(|(m, s)| m + rng.random_range(-8.0f32..8.0) / s)
                .collect()
        })
        .collect();
    let action: Vec<Vec<f32>> = obs.iter().map(|x| spec.forward(x)).collect();
    let gate: Vec<Option<Vec<f32>>> = obs.iter().map(|x| spec.gate_weights(x)).collect();
    let rows = serde_json::json!({ "obs": obs, "action": action, "gate": gate });
    let path = dir.join("rows.json");
    std::fs::write(&path, rows.to_string()).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut scratch = Scratch::new(&spec);
    let mut out = vec![0.0; A];
    let reps = 200;
    let start = Instant::now();
    for i in 0..reps {
        spec.forward_into(&obs[i % ROWS], &mut scratch, &mut out)?;
    }
    let per_row = start.elapsed().as_secs_f64() / reps as f64;
    println!(
        "forward_into: {:.3} ms a row (mean of {reps})",
        per_row * 1e3
    );
    println!(
        "wrote {}/policy.json, policy.onnx, rows.json ({} parameters)",
        dir.display(),
        spec.num_parameters()
    );
    Ok(())
}

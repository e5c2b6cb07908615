//! The trained student (distilled or fine-tuned) as plain data: `ahc_onnx::PolicySpec`
//! (normalizer + MoE), the form the deployment runtime, the ONNX writer and sim-to-sim use.

use crate::error::{Result, TrainError};
use std::path::Path;

use ahc_nn::{Activation, Mlp, MoeActor, RunningNorm};
use ahc_onnx::{Body, Dense, MlpSpec, Normalizer, PolicySpec};
use ahc_run::checkpoints::Checkpoints;

use crate::tensors::vals;

fn activation(a: Activation) -> ahc_onnx::Activation {
    match a {
        Activation::Elu => ahc_onnx::Activation::Elu,
        Activation::LeakyRelu { slope } => ahc_onnx::Activation::LeakyRelu { slope },
        Activation::Tanh => ahc_onnx::Activation::Tanh,
    }
}

fn mlp(m: &Mlp) -> MlpSpec {
    MlpSpec {
        layers: m
            .layers
            .iter()
            .map(|l| {
                let w = l.weight.val(); // [in, out]
                let [in_dim, out_dim] = w.dims();
                Dense {
                    in_dim,
                    out_dim,
                    weight: vals(w),
                    bias: l
                        .bias
                        .as_ref()
                        .map_or_else(|| vec![0.0; out_dim], |b| vals(b.val())),
                }
            })
            .collect(),
        activation: activation(m.activation),
    }
}

/// The MoE actor and its normalizer as a `PolicySpec`.
pub fn student_spec(actor: &MoeActor, norm: &RunningNorm) -> PolicySpec {
    let eps = f64::from(norm.epsilon);
    PolicySpec {
        normalizer: Normalizer {
            mean: norm.mean.iter().map(|m| *m as f32).collect(),
            inv_std: norm
                .var
                .iter()
                .map(|v| (1.0 / (v.sqrt() + eps)) as f32)
                .collect(),
            clip: norm.clip,
        },
        body: Body::Moe {
            experts: actor.experts.iter().map(mlp).collect(),
            gate: mlp(&actor.gate),
        },
    }
}

/// The student of the newest checkpoint of a distillation or fine-tuning run, with the env
/// config it was trained on (for the deployment sidecar).
pub fn load_student_spec(run: &Path) -> Result<(PolicySpec, ahc_env::EnvConfig)> {
    let config = run.join("config.toml");
    let text = std::fs::read_to_string(&config).map_err(TrainError::at(&config))?;
    let (net, env) = if let Ok(d) = toml::from_str::<crate::distill_config::DistillConfig>(&text) {
        (d.net, d.walk_env)
    } else if let Ok(f) = toml::from_str::<crate::finetune_config::FinetuneConfig>(&text) {
        (f.student_net, f.walk_env)
    } else {
        return Err(TrainError::run(
            run,
            "not a distillation or fine-tuning run (teachers read privileged observations and \
             are not deployable)",
        ));
    };
    let (_, dir) = Checkpoints::new(run, 0)
        .latest()
        .ok_or_else(|| TrainError::run(run, "no complete checkpoint"))?;
    let probe = ahc_env::VecEnv::new(env.clone(), 1, 1, 0)?;
    let dim = probe.history_len() * probe.obs_dim() + probe.obs_dim();
    let dev = ahc_nn::device();
    let actor = MoeActor::new(&net, dim, ahc_sim::NUM_JOINTS, &dev);
    let p = dir.join("student.safetensors");
    let bytes = std::fs::read(&p).map_err(TrainError::at(&p))?;
    let actor = ahc_nn::checkpoint::from_bytes(actor, bytes, &p)?;
    let norm = crate::run_setup::read_norm(&dir, "student_norm.json", dim)?;
    Ok((student_spec(&actor, &norm), env))
}

//! Forward shapes of every network at both presets, MoE gate and mixture, config serde.

use burn::prelude::*;

use super::{assert_close, pseudo_random, t2, vals};
use crate::{Critics, Discriminator, MoeActor, NetConfig, TeacherActor};

const B: usize = 3;
const OBS: usize = 69;
const HIST: usize = 10 * OBS;
const PRIV: usize = 8;
const A: usize = 20;

fn input(cols: usize, seed: u64, dev: &Device) -> Tensor<2> {
    t2(&pseudo_random(B * cols, seed), B, cols, dev)
}

#[test]
fn every_forward_has_the_documented_shape() {
    let dev = crate::device();
    for cfg in [NetConfig::cpu(), NetConfig::paper()] {
        cfg.validate().unwrap();
        let teacher = TeacherActor::new(&cfg, HIST, OBS + PRIV, A, &dev);
        let mean = teacher.forward(input(HIST, 1, &dev), input(OBS + PRIV, 2, &dev));
        assert_eq!(mean.dims(), [B, A]);
        assert_eq!(
            teacher.latent(input(HIST, 1, &dev)).dims(),
            [B, cfg.latent_dim]
        );
        assert_eq!(teacher.std().dims(), [A]);
        assert_close(&vals(teacher.std()), &[1.0; A], 1e-6, "initial std");

        let critics = Critics::new(&cfg, OBS + PRIV, 4, &dev);
        assert_eq!(critics.forward(input(OBS + PRIV, 3, &dev)).dims(), [B, 4]);

        let moe = MoeActor::new(&cfg, OBS, A, &dev);
        let (m, g) = moe.forward(input(OBS, 4, &dev));
        assert_eq!(m.dims(), [B, A]);
        assert_eq!(g.dims(), [B, cfg.moe_experts]);
        assert_eq!(moe.std().dims(), [A]);

        let disc = Discriminator::new(&cfg, 100, &dev);
        let x = input(100, 5, &dev);
        assert_eq!(disc.forward(x.clone()).dims(), [B, 1]);
        assert_eq!(disc.input_grad(x.clone()).dims(), [B, 100]);
        assert_eq!(disc.gradient_penalty(x).dims(), [1]);
        assert_eq!(disc.head_l2().dims(), [1]);
    }
}

#[test]
fn paper_teacher_has_the_measured_parameter_count() {
    // design/measurements.md: encoder 690-1024-512-128-64 + actor 133-512-256-128-20 + log_std
    // 20 = 1.54M: sum of (in * out + out) over the layers = 1_541_716, + 20.
    let t = TeacherActor::new(&NetConfig::paper(), HIST, OBS, A, &crate::device());
    let n = t.num_params();
    assert_eq!(n, 1_541_736, "{n} parameters");
}

#[test]
fn moe_gate_sums_to_one_and_mixes_the_experts() {
    let dev = crate::device();
    let moe = MoeActor::new(&NetConfig::cpu(), OBS, A, &dev);
    let obs = input(OBS, 7, &dev);
    let (mean, gate) = moe.forward(obs.clone());
    let g = vals(gate);
    for row in g.chunks(2) {
        assert!(row.iter().all(|&w| w > 0.0));
        assert!(
            (row.iter().sum::<f32>() - 1.0).abs() < 1e-6,
            "gate row {row:?}"
        );
    }
    // mean = w_0 * expert_0 + w_1 * expert_1, row by row.
    let e0 = vals(moe.experts[0].forward(obs.clone()));
    let e1 = vals(moe.experts[1].forward(obs));
    let want: Vec<f32> = (0..B * A)
        .map(|i| g[(i / A) * 2] * e0[i] + g[(i / A) * 2 + 1] * e1[i])
        .collect();
    assert_close(&vals(mean), &want, 1e-5, "moe mean");
}

#[test]
fn critics_are_independent_columns() {
    let dev = crate::device();
    let critics = Critics::new(&NetConfig::cpu(), 12, 3, &dev);
    let x = input(12, 9, &dev);
    let all = vals(critics.forward(x.clone()));
    for (k, c) in critics.critics.iter().enumerate() {
        let col = vals(c.forward(x.clone()));
        for b in 0..B {
            assert_eq!(all[b * 3 + k], col[b]);
        }
    }
}

#[test]
fn config_serde_round_trip_and_unknown_fields() {
    let cfg = NetConfig::paper();
    let s = serde_json::to_string(&cfg).unwrap();
    let back: NetConfig = serde_json::from_str(&s).unwrap();
    assert_eq!(back, cfg);
    let bad = s.replacen('{', "{\"latent\": 3,", 1);
    let err = serde_json::from_str::<NetConfig>(&bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("latent"), "{err}");
    let mut zero = NetConfig::cpu();
    zero.actor_hidden = vec![64, 0];
    assert!(
        zero.validate()
            .unwrap_err()
            .to_string()
            .contains("actor_hidden")
    );
}

#[test]
fn device_names() {
    assert!(crate::device_named("cpu").is_ok());
    assert!(crate::device_named("flex").is_ok());
    assert!(crate::device_named("tpu").is_err());
    assert!(crate::device_named("cuda:x").is_err());
    #[cfg(not(feature = "cuda"))]
    assert!(
        crate::device_named("cuda:0")
            .unwrap_err()
            .to_string()
            .contains("cuda")
    );
}

#[test]
fn scaled_actions_multiply_the_mean_and_the_std() {
    let dev = crate::device();
    let cfg = NetConfig::cpu();
    let teacher = TeacherActor::new(&cfg, HIST, OBS + PRIV, A, &dev);
    let (h, o) = (input(HIST, 1, &dev), input(OBS + PRIV, 2, &dev));
    let mean = vals(teacher.forward(h.clone(), o.clone()));
    let std = vals(teacher.std());
    let scaled = teacher.scale_actions(2.5);
    let want: Vec<f32> = mean.iter().map(|m| m * 2.5).collect();
    assert_close(&vals(scaled.forward(h, o)), &want, 1e-5, "mean x 2.5");
    let want: Vec<f32> = std.iter().map(|s| s * 2.5).collect();
    assert_close(&vals(scaled.std()), &want, 1e-5, "std x 2.5");
}

//! Warm start: a new teacher run that begins from another teacher run's weights
//! (`TrainConfig::init_from`, `ahc train --init-from RUN`).
//!
//! The actor, the critics and both normalizers come from the newest complete checkpoint of
//! the source run; Adam, AMP's discriminator, the curricula, the episodes and the iteration
//! count start fresh, as in a new run. The source must be a teacher of the same task with the
//! same network sizes (a mismatch is an error naming the file).
//!
//! When the two runs' action scales differ, the actor is converted so that the **standing
//! posture keeps its joint targets**: with `u` the scale an upright robot acts with
//! (`sim.upright_action_scale`, else `sim.action_scale`), the factor is `k = u_source /
//! u_target`; the actor's mean and std are multiplied by `k`
//! ([`ahc_nn::TeacherActor::scale_actions`]) and the last-action inputs
//! ([`ahc_env::obs::last_action_slots`]: every history step and the current observation of
//! the actor, the critic's one) are normalized as before ([`ahc_nn::RunningNorm::scale_features`]). Away from the upright
//! posture the joint targets of a posture-dependent target differ from the source's: that is
//! the point of warm-starting a balance policy into a posture schedule (docs/results,
//! "Recovery: balance first"). Actions relative to the current joint positions
//! (`sim.action_mode` other than "default") convert only at the same scale.

use crate::error::{Result, TrainError};
use std::path::Path;

use ahc_env::obs::last_action_slots;
use ahc_run::checkpoints::Checkpoints;

use crate::run_setup::{read_config, read_norm};
use crate::teacher_ac::{TeacherAc, TeacherModel};
use crate::teacher_run::TrainConfig;

/// Loads `from`'s newest checkpoint into `ac` (a fresh teacher for `cfg`), converting its
/// actions to `cfg`'s scale; returns a one-line account for the log.
pub fn warm_start(ac: &mut TeacherAc, cfg: &TrainConfig, from: &Path) -> Result<String> {
    let src: TrainConfig = read_config(from)?;
    let init_from = |reason: String| TrainError::config("init_from", from.display(), reason);
    let (iteration, dir) = Checkpoints::new(from, 0).latest().ok_or_else(|| {
        init_from(format!(
            "no complete checkpoint in {}",
            from.join("checkpoints").display()
        ))
    })?;
    if src.env.task != cfg.env.task {
        return Err(init_from(format!(
            "a {:?} teacher cannot start a {:?} run",
            src.env.task, cfg.env.task
        )));
    }
    let k = factor(&src, cfg).map_err(|e| init_from(e.to_string()))?;
    let path = dir.join("model.safetensors");
    let bytes = std::fs::read(&path).map_err(TrainError::at(&path))?;
    let model = ac.model.take().expect("a fresh teacher has its model");
    let model = ahc_nn::checkpoint::from_bytes(model, bytes, &path).map_err(|e| {
        init_from(format!(
            "{e} (init_from needs the same network sizes: net.* of {} and of this run)",
            from.join("config.toml").display()
        ))
    })?;
    ac.model = Some(if k == 1.0 {
        model
    } else {
        TeacherModel {
            actor: model.actor.scale_actions(k as f32),
            critics: model.critics,
        }
    });
    ac.actor_norm = read_norm(&dir, "actor_norm.json", ac.actor_norm.dim)?;
    ac.critic_norm = read_norm(&dir, "critic_norm.json", ac.critic_norm.dim)?;
    if k != 1.0 {
        let history = cfg.env.history_len;
        ac.actor_norm
            .scale_features(last_action_slots(history + 1), k);
        ac.critic_norm.scale_features(last_action_slots(1), k);
    }
    ac.sync_pending_norms();
    Ok(format!(
        "initialized from {} (iteration {iteration}): actor, critics and normalizers; actions \
         x {k:.4} (upright scale {} -> {}); fresh Adam, curricula{}",
        dir.display(),
        upright_scale(&src),
        upright_scale(cfg),
        if cfg.amp.enabled {
            " and AMP discriminator"
        } else {
            ""
        }
    ))
}

/// The action scale of an upright robot: `sim.upright_action_scale`, else `sim.action_scale`.
fn upright_scale(cfg: &TrainConfig) -> f64 {
    let sim = &cfg.env.sim;
    sim.upright_action_scale.unwrap_or(sim.action_scale)
}

/// `k = u_source / u_target`; an error where actions relative to the current joint positions
/// would need a factor other than 1.
fn factor(src: &TrainConfig, dst: &TrainConfig) -> Result<f64> {
    let k = upright_scale(src) / upright_scale(dst);
    let relative = |c: &TrainConfig| c.env.sim.action_mode != ahc_sim::ActionMode::Default;
    if (k - 1.0).abs() > 1e-12 && (relative(src) || relative(dst)) {
        return Err(TrainError::Text(format!(
            "the upright action scales differ ({} -> {}) and actions relative to the current \
             joint positions (sim.action_mode {:?} -> {:?}) cannot be converted; use \
             \"default\" or the same scale",
            upright_scale(src),
            upright_scale(dst),
            src.env.sim.action_mode,
            dst.env.sim.action_mode
        )));
    }
    Ok(if (k - 1.0).abs() <= 1e-12 { 1.0 } else { k })
}

//! Sim-to-sim: the paper's evaluation (ahc-eval, Table 1) of a bundle twice, once in the
//! simulator it was trained in and once in a second simulator set-up, with a gap table.
//!
//! The second set-up ([`Sim2SimConfig`]) takes its rates, solver, collisions and the other
//! physics settings from `sim` (default `SimConfig::pd_500hz()`: dt 0.002 s x 10, PD at
//! 500 Hz), and the policy's interface from the bundle (default pose, action scale, Kp / Kd);
//! on top it scales Kp and Kd by `gain_scale`, sets the sole friction to `friction` and delays
//! the PD targets by `latency_ms`. Those four are fixed for every env (the evaluation's
//! randomization of friction, Kp, Kd and action delay is replaced); the other randomization
//! terms, the seed and the protocol are the caller's `EvalConfig`, the same for both runs.
//! Both runs feed the policy the env's own observation rows (`ahc_env`'s code in either
//! simulator).

use ahc_env::EnvConfig;
use ahc_env::randomization::Uniform;
use ahc_eval::{EvalConfig, EvalReport, run_table};
use ahc_sim::SimConfig;
use ahc_sim::robot_sim::TARGET_HISTORY;
use serde::{Deserialize, Serialize};

use crate::bundle::Bundle;
use crate::error::{DeployError, Result};
use crate::eval_policy::SpecPolicy;

/// The second simulator's physics and offsets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sim2SimConfig {
    /// Multipliers on the bundle's Kp and Kd [x], in that order.
    pub gain_scale: [f64; 2],
    /// Sliding friction of the soles [-] (`sim.foot_friction` is replaced by it).
    pub friction: f64,
    /// Delay from a policy step to the PD tracking its targets [ms]; rounded to physics steps,
    /// at most `(TARGET_HISTORY - 1)` policy steps (140 ms at 50 Hz).
    pub latency_ms: f64,
    /// Rates, solver and the rest of the simulator; its gains, default pose and action scale
    /// are replaced by the bundle's (they are the policy's, not the physics').
    pub sim: SimConfig,
}

impl Default for Sim2SimConfig {
    fn default() -> Self {
        let sim = SimConfig::pd_500hz();
        Self {
            gain_scale: [1.0, 1.0],
            friction: sim.foot_friction,
            latency_ms: 0.0,
            sim,
        }
    }
}

impl Sim2SimConfig {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<()> {
        for (k, name) in ["gain_scale[0] (kp)", "gain_scale[1] (kd)"]
            .iter()
            .enumerate()
        {
            let v = self.gain_scale[k];
            if !(v.is_finite() && v > 0.0) {
                return Err(DeployError::sim2sim(name, v, "must be finite and > 0"));
            }
        }
        if !(self.friction.is_finite() && self.friction > 0.0) {
            return Err(DeployError::sim2sim(
                "friction",
                self.friction,
                "must be finite and > 0",
            ));
        }
        self.sim
            .validate()
            .map_err(|e| DeployError::sim2sim("sim", "(see reason)", e.to_string()))?;
        let max = (TARGET_HISTORY - 1) as f64 * self.sim.policy_dt() * 1e3;
        if !(self.latency_ms >= 0.0 && self.latency_ms <= max) {
            return Err(DeployError::sim2sim(
                "latency_ms",
                self.latency_ms,
                format!("must be in [0, {max}] ms"),
            ));
        }
        Ok(())
    }

    /// A short label: rates and offsets.
    pub fn label(&self) -> String {
        format!(
            "dt {} s x {}, kp x{}, kd x{}, friction {}, latency {} ms",
            self.sim.dt,
            self.sim.decimation,
            self.gain_scale[0],
            self.gain_scale[1],
            self.friction,
            self.latency_ms
        )
    }
}

/// The two evaluations of one bundle.
#[derive(Clone, Debug, PartialEq)]
pub struct Sim2SimReport {
    /// In the training simulator (the bundle's `sim`).
    pub training: EvalReport,
    /// In the second simulator.
    pub sim2sim: EvalReport,
}

impl Sim2SimReport {
    /// The gap table ([`crate::gap::gap_markdown`]).
    pub fn to_markdown(&self) -> String {
        crate::gap::gap_markdown(&self.training, &self.sim2sim)
    }
}

fn fixed(value: f64) -> Uniform {
    Uniform {
        enabled: true,
        range: [value, value],
    }
}

/// The evaluation settings of the two runs: (training simulator, second simulator).
///
/// Errors when the bundle's observation layout is not the one ahc-eval's envs write (default
/// scales, the default history length) or when the second simulator's policy rate differs
/// from the training one.
pub fn sim2sim_eval_configs(
    bundle: &Bundle,
    cfg: &Sim2SimConfig,
    eval_cfg: &EvalConfig,
) -> Result<(EvalConfig, EvalConfig)> {
    cfg.validate()?;
    eval_cfg.validate()?;
    let sc = &bundle.sidecar;
    let env_default = EnvConfig::default();
    if sc.obs_scales != env_default.obs_scales || sc.history_len != env_default.history_len {
        return Err(DeployError::sim2sim(
            "bundle deploy.json obs_scales / history_len",
            format!("{:?} / {}", sc.obs_scales, sc.history_len),
            format!(
                "ahc-eval's envs write the default layout ({:?} / {}); this bundle's cannot be \
                 evaluated by it",
                env_default.obs_scales, env_default.history_len
            ),
        ));
    }
    let trained = &sc.sim;
    let (dt_a, dt_b) = (trained.policy_dt(), cfg.sim.policy_dt());
    if (dt_a - dt_b).abs() > 1e-9 {
        return Err(DeployError::sim2sim(
            "sim.dt x sim.decimation",
            format!("{} s x {} = {dt_b} s", cfg.sim.dt, cfg.sim.decimation),
            format!("must be the training policy step {dt_a} s (the policy's rate)"),
        ));
    }
    let training = EvalConfig {
        sim: trained.clone(),
        ..eval_cfg.clone()
    };
    let mut sim = cfg.sim.with_actions_of(trained);
    sim.gains = trained.gains.clone();
    sim.foot_friction = cfg.friction;
    let mut randomization = eval_cfg.randomization.clone();
    randomization.friction.enabled = false;
    randomization.kp = fixed(cfg.gain_scale[0]);
    randomization.kd = fixed(cfg.gain_scale[1]);
    randomization.action_delay_ms = fixed(cfg.latency_ms);
    let second = EvalConfig {
        sim,
        randomization,
        ..eval_cfg.clone()
    };
    Ok((training, second))
}

/// Runs the paper's evaluation of `bundle` in its training simulator and in the second one
/// (`cfg`), with the protocol settings of `eval_cfg` (its `sim` is ignored).
pub fn sim2sim(
    bundle: &Bundle,
    cfg: &Sim2SimConfig,
    eval_cfg: &EvalConfig,
) -> Result<Sim2SimReport> {
    let (a, b) = sim2sim_eval_configs(bundle, cfg, eval_cfg)?;
    let name = bundle.dir.file_name().map_or_else(
        || "bundle".to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let trained = &bundle.sidecar.sim;
    let mut policy = SpecPolicy::new(
        bundle.spec.clone(),
        format!(
            "{name} @ training sim (dt {} s x {})",
            trained.dt, trained.decimation
        ),
    );
    let training = run_table(&a, &mut policy)?;
    let mut policy = SpecPolicy::new(
        bundle.spec.clone(),
        format!("{name} @ sim2sim ({})", cfg.label()),
    );
    let sim2sim = run_table(&b, &mut policy)?;
    Ok(Sim2SimReport { training, sim2sim })
}

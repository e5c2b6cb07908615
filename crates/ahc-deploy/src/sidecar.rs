//! `deploy.json`: everything besides the network that running the policy needs, taken from the
//! training configs by [`Sidecar::from_env`] so that it cannot drift from training.
//!
//! Units: angles [rad], Kp [N m/rad], Kd [N m s/rad], efforts [N m], rates [Hz], times [s].
//! Joint lists are in paper order (`ahc_sim::JOINTS`, 20 entries) with each joint's index in
//! the robot's 29-motor order; `held` lists the 9 motors the policy does not drive (waist and
//! wrists, `ahc_g1::motors::held_motors`), held by PD at their pose.
//!
//! The policy's input row is `history (history_len x proprio_dim, oldest first) ++ current
//! proprioception (proprio_dim)` = `input_dim` floats (10 x 69 + 69 = 759); its output is
//! `action_dim` (20) actions with `q_target = default_q + action_scale * action`.

use std::path::Path;

#[cfg(feature = "sim")]
use ahc_env::EnvConfig;
#[cfg(feature = "sim")]
use ahc_g1::G1Config;
use ahc_g1::motors::{MOTORS, held_motors};
use ahc_robot::proprio::{ObsNoise, ObsScales, PROPRIO_DIM};
use ahc_robot::{JOINTS, NUM_JOINTS, SimConfig};
use serde::{Deserialize, Serialize};

use crate::error::{DeployError, Result};

/// The `format` this code writes and reads.
pub const SIDECAR_FORMAT: u32 = 1;

/// One joint the policy drives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyJoint {
    /// Joint name (Unitree's URDF, mjlab's `g1.xml`).
    pub name: String,
    /// Index in the robot's 29-motor order.
    pub motor_index: usize,
    /// Default angle [rad]: the zero of the observation's joint positions and of the actions.
    pub default_q: f64,
    /// PD stiffness [N m/rad] the policy was trained with.
    pub kp: f64,
    /// PD damping [N m s/rad] the policy was trained with.
    pub kd: f64,
    /// Torque limit [N m] (the URDF's effort).
    pub effort: f64,
}

/// One motor held by PD at a fixed pose (waist and wrists).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeldJoint {
    /// Joint name.
    pub name: String,
    /// Index in the robot's 29-motor order.
    pub motor_index: usize,
    /// Hold pose [rad].
    pub pose: f64,
    /// Stiffness [N m/rad].
    pub kp: f64,
    /// Damping [N m s/rad].
    pub kd: f64,
}

/// The bundle's `deploy.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// [`SIDECAR_FORMAT`].
    pub format: u32,
    /// The 20 policy joints in paper order.
    pub joints: Vec<PolicyJoint>,
    /// `alpha` in `q_target = default_q + alpha * action` [rad per unit action].
    pub action_scale: f64,
    /// Observation scales the policy was trained with.
    pub obs_scales: ObsScales,
    /// Observation noise: `enabled` is false (deployment adds none); the widths are those of
    /// training, for the record.
    pub obs_noise: ObsNoise,
    /// Whether training added the noise above.
    pub trained_with_noise: bool,
    /// Steps of proprioception history in the input row (paper: 10).
    pub history_len: usize,
    /// Proprioception width (69).
    pub proprio_dim: usize,
    /// Input row width: `(history_len + 1) * proprio_dim`.
    pub input_dim: usize,
    /// Action width (20).
    pub action_dim: usize,
    /// Policy rate [Hz] = `1 / (sim.dt * sim.decimation)`.
    pub policy_hz: f64,
    /// The simulator the policy was trained in (rates, solver, gains, default pose).
    pub sim: SimConfig,
    /// The 9 held motors in robot order.
    pub held: Vec<HeldJoint>,
}

impl Sidecar {
    /// The sidecar of a policy trained in envs configured by `env`; the held joints get
    /// `ahc_g1::G1Config::default()`'s pose and gains.
    #[cfg(feature = "sim")]
    pub fn from_env(env: &EnvConfig) -> Self {
        let sim = &env.sim;
        let default_q = sim.default_q();
        let (kp, kd) = sim.gains.per_joint();
        let joints = JOINTS
            .iter()
            .enumerate()
            .map(|(i, j)| PolicyJoint {
                name: j.name.to_string(),
                motor_index: j.motor_index,
                default_q: default_q[i],
                kp: kp[i],
                kd: kd[i],
                effort: j.motor.effort,
            })
            .collect();
        let g1 = G1Config::default();
        let held = held_motors()
            .into_iter()
            .map(|m| HeldJoint {
                name: MOTORS[m].name.to_string(),
                motor_index: m,
                pose: f64::from(g1.default_pose[m]),
                kp: f64::from(g1.kp[m]),
                kd: f64::from(g1.kd[m]),
            })
            .collect();
        Self {
            format: SIDECAR_FORMAT,
            joints,
            action_scale: sim.action_scale,
            obs_scales: env.obs_scales.clone(),
            obs_noise: ObsNoise {
                enabled: false,
                ..env.obs_noise.clone()
            },
            trained_with_noise: env.obs_noise.enabled,
            history_len: env.history_len,
            proprio_dim: PROPRIO_DIM,
            input_dim: (env.history_len + 1) * PROPRIO_DIM,
            action_dim: NUM_JOINTS,
            policy_hz: 1.0 / sim.policy_dt(),
            sim: sim.clone(),
            held,
        }
    }

    /// Default angles [rad], paper order.
    pub fn default_q(&self) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| self.joints.get(i).map_or(0.0, |j| j.default_q))
    }

    /// Reads and validates `path`; errors name the file and the field.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| DeployError::Io {
            path: path.into(),
            source,
        })?;
        let sidecar: Self = serde_json::from_str(&text).map_err(|source| DeployError::Json {
            path: path.into(),
            source,
        })?;
        sidecar.validate(path)?;
        Ok(sidecar)
    }

    /// Writes `path` as pretty JSON, atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|source| DeployError::Json {
            path: path.into(),
            source,
        })?;
        Ok(ahc_atomic::replace(path, text.as_bytes())?)
    }

    /// Checks every field and that the per-joint values agree with `sim` (the training
    /// simulator); `path` is named in errors.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let bad = |field: String, value: String, reason: String| {
            Err(DeployError::field(path, field, value, reason))
        };
        if self.format != SIDECAR_FORMAT {
            let why = format!("this build reads format {SIDECAR_FORMAT}");
            return bad("format".into(), self.format.to_string(), why);
        }
        if let Err(e) = self.sim.validate() {
            return bad("sim".into(), "(see reason)".into(), e.to_string());
        }
        self.validate_joints(path)?;
        self.validate_held(path)?;
        if self.action_scale != self.sim.action_scale {
            let why = format!(
                "differs from sim.action_scale = {} (the one the policy was trained with)",
                self.sim.action_scale
            );
            return bad("action_scale".into(), self.action_scale.to_string(), why);
        }
        if self.obs_noise.enabled {
            let why = "must be false: a deployed policy gets no added noise".to_string();
            return bad("obs_noise.enabled".into(), "true".into(), why);
        }
        if !(1..=100).contains(&self.history_len) {
            let why = "must be in 1..=100".to_string();
            return bad("history_len".into(), self.history_len.to_string(), why);
        }
        let dims = [
            ("proprio_dim", self.proprio_dim, PROPRIO_DIM),
            (
                "input_dim",
                self.input_dim,
                (self.history_len + 1) * PROPRIO_DIM,
            ),
            ("action_dim", self.action_dim, NUM_JOINTS),
        ];
        for (field, found, want) in dims {
            if found != want {
                let why = format!("must be {want} (history_len {})", self.history_len);
                return bad(field.into(), found.to_string(), why);
            }
        }
        let hz = 1.0 / self.sim.policy_dt();
        if !(self.policy_hz.is_finite() && (self.policy_hz - hz).abs() <= 1e-9 * hz) {
            let why = format!(
                "must be 1 / (sim.dt x sim.decimation) = {hz} Hz ({} s x {})",
                self.sim.dt, self.sim.decimation
            );
            return bad("policy_hz".into(), self.policy_hz.to_string(), why);
        }
        Ok(())
    }

    fn validate_joints(&self, path: &Path) -> Result<()> {
        if self.joints.len() != NUM_JOINTS {
            let why = format!("must list the {NUM_JOINTS} policy joints in paper order");
            return Err(DeployError::field(
                path,
                "joints",
                format!("{} entries", self.joints.len()),
                why,
            ));
        }
        let trained_q = self.sim.default_q();
        let (trained_kp, trained_kd) = self.sim.gains.per_joint();
        for (i, (j, want)) in self.joints.iter().zip(JOINTS.iter()).enumerate() {
            let f = |name: &str| format!("joints[{i}].{name}");
            if j.name != want.name || j.motor_index != want.motor_index {
                let why = format!(
                    "must be {} (motor {}): joints are in paper order",
                    want.name, want.motor_index
                );
                let value = format!("{} (motor {})", j.name, j.motor_index);
                return Err(DeployError::field(path, f("name"), value, why));
            }
            let checks = [
                ("default_q", j.default_q, trained_q[i], "sim.default_pose"),
                ("kp", j.kp, trained_kp[i], "sim.gains"),
                ("kd", j.kd, trained_kd[i], "sim.gains"),
            ];
            for (name, v, trained, source) in checks {
                if v != trained {
                    let why = format!(
                        "differs from {source} ({trained} for {}), the value the policy was trained with",
                        want.name
                    );
                    return Err(DeployError::field(path, f(name), v, why));
                }
            }
            if !(j.effort.is_finite() && j.effort > 0.0) {
                return Err(DeployError::field(
                    path,
                    f("effort"),
                    j.effort,
                    "must be finite and > 0 N m",
                ));
            }
        }
        Ok(())
    }

    fn validate_held(&self, path: &Path) -> Result<()> {
        let held = held_motors();
        if self.held.len() != held.len() {
            let why = format!("must list the {} held motors {held:?}", held.len());
            let value = format!("{} entries", self.held.len());
            return Err(DeployError::field(path, "held", value, why));
        }
        for (k, (h, &m)) in self.held.iter().zip(&held).enumerate() {
            let f = |name: &str| format!("held[{k}].{name}");
            if h.motor_index != m || h.name != MOTORS[m].name {
                let why = format!("must be motor {m} ({}), in robot order", MOTORS[m].name);
                let value = format!("{} (motor {})", h.name, h.motor_index);
                return Err(DeployError::field(path, f("name"), value, why));
            }
            let [lo, hi] = MOTORS[m].range;
            if !(h.pose.is_finite() && f64::from(lo) <= h.pose && h.pose <= f64::from(hi)) {
                let why = format!("must lie in the joint range [{lo}, {hi}] rad");
                return Err(DeployError::field(path, f("pose"), h.pose, why));
            }
            for (name, v) in [("kp", h.kp), ("kd", h.kd)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(DeployError::field(
                        path,
                        f(name),
                        v,
                        "must be finite and >= 0",
                    ));
                }
            }
        }
        Ok(())
    }
}

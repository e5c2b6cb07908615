//! `G1Config`: the deployment's gains, poses, limits and rates, per motor in robot order
//! (29 entries, see [`crate::motors`]). Units: rad, N m/rad (kp), N m s/rad (kd), N m, s, Hz.
//!
//! Loaded from TOML (`G1Config::load`) with unknown fields rejected; every field is validated
//! and an error names the file, the field (with the motor index and name) and the value.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::motors::{MOTORS, NUM_MOTORS};

/// What a deployment needs to know about the robot and its loops.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct G1Config {
    /// Default (hold) pose [rad], the target of MoveToDefault and Hold.
    pub default_pose: [f32; NUM_MOTORS],
    /// Position gains [N m/rad] in MoveToDefault, Hold and Run.
    pub kp: [f32; NUM_MOTORS],
    /// Velocity gains [N m s/rad] in MoveToDefault, Hold and Run.
    pub kd: [f32; NUM_MOTORS],
    /// Velocity gain of Damping (kp = 0) [N m s/rad], all motors.
    pub damping_kd: f32,
    /// Joint position limits [lower, upper] [rad]; targets are clamped into them.
    pub joint_limits: [[f32; 2]; NUM_MOTORS],
    /// Torque limits [N m]; targets are clamped so that |kp (q_t - q) - kd dq| stays within.
    pub torque_limits: [f32; NUM_MOTORS],
    /// A policy target further than this outside its joint limits is a fault (Damping) [rad].
    pub target_margin: f32,
    /// LowState older than this switches to Damping [s] (one policy period).
    pub watchdog_timeout: f32,
    /// Duration of MoveToDefault [s].
    pub move_to_default_s: f32,
    /// Policy loop rate [Hz].
    pub policy_hz: f32,
    /// Command loop rate [Hz].
    pub command_hz: f32,
}

/// A config that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Parse {
        path: String,
        source: toml::de::Error,
    },
    #[error("{path}: {field} = {value}: {why}")]
    Invalid {
        path: String,
        field: String,
        value: String,
        why: String,
    },
}

fn per_motor(kp_hip: f32, kp_knee: f32, kp_ankle: f32, kp_waist: f32, arm: [f32; 7]) -> [f32; 29] {
    let leg = [kp_hip, kp_hip, kp_hip, kp_knee, kp_ankle, kp_ankle];
    let mut out = [0.0; NUM_MOTORS];
    out[..6].copy_from_slice(&leg);
    out[6..12].copy_from_slice(&leg);
    out[12..15].copy_from_slice(&[kp_waist; 3]);
    out[15..22].copy_from_slice(&arm);
    out[22..29].copy_from_slice(&arm);
    out
}

impl Default for G1Config {
    /// The paper's gains (hip 150/4, knee 200/6, ankle 40/2, shoulder 40/4, elbow 100/4),
    /// waist 200/5 and wrists 20/1 (held joints, our choice); mjlab's "knees bent" pose;
    /// damping kd 8 (unitree_rl_gym's deploy_real); the URDF's ranges and efforts; 50 Hz
    /// policy, 500 Hz commands, 20 ms watchdog, 2 s move to default.
    fn default() -> Self {
        let kp = per_motor(
            150.0,
            200.0,
            40.0,
            200.0,
            [40.0, 40.0, 40.0, 100.0, 20.0, 20.0, 20.0],
        );
        let kd = per_motor(4.0, 6.0, 2.0, 5.0, [4.0, 4.0, 4.0, 4.0, 1.0, 1.0, 1.0]);
        let mut pose = [0.0; NUM_MOTORS];
        for side in [0, 6] {
            pose[side] = -0.312;
            pose[side + 3] = 0.669;
            pose[side + 4] = -0.363;
        }
        for (arm, roll) in [(15, 0.2), (22, -0.2)] {
            pose[arm] = 0.2;
            pose[arm + 1] = roll;
            pose[arm + 3] = 0.6;
        }
        G1Config {
            default_pose: pose,
            kp,
            kd,
            damping_kd: 8.0,
            joint_limits: MOTORS.map(|m| m.range),
            torque_limits: MOTORS.map(|m| m.effort),
            target_margin: 0.5,
            watchdog_timeout: 0.02,
            move_to_default_s: 2.0,
            policy_hz: 50.0,
            command_hz: 500.0,
        }
    }
}

impl G1Config {
    /// Reads and validates a TOML file whose fields are this struct's.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: shown.clone(),
            source,
        })?;
        let config: G1Config = toml::from_str(&text).map_err(|source| ConfigError::Parse {
            path: shown.clone(),
            source,
        })?;
        config.validate(&shown)?;
        Ok(config)
    }

    /// Checks every field; `origin` names where the config came from in errors.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |field: String, value: String, why: &str| ConfigError::Invalid {
            path: origin.to_string(),
            field,
            value,
            why: why.to_string(),
        };
        let motor_field = |field: &str, i: usize| format!("{field}[{i}] ({})", MOTORS[i].name);
        for i in 0..NUM_MOTORS {
            let [lo, hi] = self.joint_limits[i];
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                let v = format!("[{lo}, {hi}]");
                return Err(bad(
                    motor_field("joint_limits", i),
                    v,
                    "need finite lower < upper",
                ));
            }
            let q = self.default_pose[i];
            if !(q.is_finite() && lo <= q && q <= hi) {
                let why = format!("must lie within joint_limits[{i}] = [{lo}, {hi}]");
                return Err(bad(motor_field("default_pose", i), q.to_string(), &why));
            }
            let gains = [
                ("kp", self.kp[i], false),
                ("kd", self.kd[i], false),
                ("torque_limits", self.torque_limits[i], true),
            ];
            for (name, v, strictly) in gains {
                let ok = v.is_finite() && if strictly { v > 0.0 } else { v >= 0.0 };
                if !ok {
                    let why = if strictly {
                        "must be finite and > 0"
                    } else {
                        "must be finite and >= 0"
                    };
                    return Err(bad(motor_field(name, i), v.to_string(), why));
                }
            }
        }
        let scalars = [
            ("damping_kd", self.damping_kd, 0.0, false),
            ("target_margin", self.target_margin, 0.0, false),
            ("watchdog_timeout", self.watchdog_timeout, 0.0, true),
            ("move_to_default_s", self.move_to_default_s, 0.0, true),
            ("policy_hz", self.policy_hz, 0.0, true),
            ("command_hz", self.command_hz, 0.0, true),
        ];
        for (name, v, min, strictly) in scalars {
            let ok = v.is_finite() && if strictly { v > min } else { v >= min };
            if !ok {
                let why = if strictly {
                    "must be finite and > 0"
                } else {
                    "must be finite and >= 0"
                };
                return Err(bad(name.to_string(), v.to_string(), why));
            }
        }
        if self.command_hz < self.policy_hz {
            let why = format!("must be >= policy_hz = {}", self.policy_hz);
            return Err(bad("command_hz".into(), self.command_hz.to_string(), &why));
        }
        let period = 1.0 / self.command_hz;
        if self.watchdog_timeout < period {
            let why = format!("must be at least one command period ({period} s)");
            return Err(bad(
                "watchdog_timeout".into(),
                self.watchdog_timeout.to_string(),
                &why,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = G1Config::default();
        c.validate("default").unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: G1Config = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        assert_eq!(c.kp[3], 200.0);
        assert_eq!(c.kd[18], 4.0);
    }

    #[test]
    fn errors_name_field_motor_and_value() {
        let mut c = G1Config::default();
        c.kd[4] = -1.0;
        let err = c.validate("g1.toml").unwrap_err().to_string();
        assert!(
            err.contains("g1.toml: kd[4] (left_ankle_pitch_joint) = -1"),
            "{err}"
        );
        let mut c = G1Config::default();
        c.default_pose[3] = 3.5;
        let err = c.validate("x").unwrap_err().to_string();
        assert!(
            err.contains("default_pose[3] (left_knee_joint) = 3.5"),
            "{err}"
        );
        let c = G1Config {
            watchdog_timeout: f32::NAN,
            ..G1Config::default()
        };
        let err = c.validate("x").unwrap_err().to_string();
        assert!(err.contains("watchdog_timeout = NaN"), "{err}");
        let c = G1Config {
            command_hz: 20.0,
            ..G1Config::default()
        };
        let err = c.validate("x").unwrap_err().to_string();
        assert!(
            err.contains("command_hz = 20: must be >= policy_hz"),
            "{err}"
        );
    }

    #[test]
    fn load_names_the_file_and_rejects_unknown_fields() {
        let dir = std::env::temp_dir().join(format!("ahc-g1-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("g1.toml");
        let mut text = toml::to_string(&G1Config::default()).unwrap();
        text.push_str("\nkp_scale = 2.0\n");
        std::fs::write(&path, text).unwrap();
        let err = G1Config::load(&path).unwrap_err().to_string();
        assert!(err.contains("g1.toml") && err.contains("kp_scale"), "{err}");
        let missing = G1Config::load(&dir.join("none.toml"))
            .unwrap_err()
            .to_string();
        assert!(missing.contains("none.toml: cannot read"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

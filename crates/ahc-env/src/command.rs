//! Velocity commands of the walking task: (vx, vy) [m/s] in the robot's heading frame and the
//! yaw rate wz [rad/s], drawn uniformly from their ranges, a share of them zero (stand still),
//! resampled every `resample_interval` seconds.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::EnvError;

/// Ranges of the velocity command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CommandConfig {
    /// Forward speed range [m/s].
    pub vx: [f64; 2],
    /// Lateral speed range [m/s].
    pub vy: [f64; 2],
    /// Yaw rate range [rad/s].
    pub wz: [f64; 2],
    /// Seconds between resamples.
    pub resample_interval: f64,
    /// Share of commands that are exactly zero (standing), in [0, 1].
    pub standing_share: f64,
    /// Speeds below this norm [m/s] are set to zero (legged_gym: avoids tiny commands).
    pub min_norm: f64,
}

impl Default for CommandConfig {
    fn default() -> Self {
        Self {
            vx: [-0.5, 1.0],
            vy: [-0.5, 0.5],
            wz: [-1.0, 1.0],
            resample_interval: 10.0,
            standing_share: 0.1,
            min_norm: 0.1,
        }
    }
}

impl CommandConfig {
    /// Every command zero (standing still), never resampled to anything else.
    pub fn zero() -> Self {
        Self {
            vx: [0.0, 0.0],
            vy: [0.0, 0.0],
            wz: [0.0, 0.0],
            standing_share: 1.0,
            ..Self::default()
        }
    }

    pub fn validate(&self) -> Result<(), EnvError> {
        for (name, r) in [
            ("command.vx", self.vx),
            ("command.vy", self.vy),
            ("command.wz", self.wz),
        ] {
            if !(r[0] <= r[1] && r[0].is_finite() && r[1].is_finite()) {
                return Err(EnvError::config(
                    name,
                    format!("{r:?}"),
                    "must be [low, high] with low <= high",
                ));
            }
        }
        if self.resample_interval.is_nan() || self.resample_interval <= 0.0 {
            return Err(EnvError::config(
                "command.resample_interval",
                self.resample_interval,
                "must be > 0 s",
            ));
        }
        if !(0.0..=1.0).contains(&self.standing_share) {
            return Err(EnvError::config(
                "command.standing_share",
                self.standing_share,
                "must be in [0, 1]",
            ));
        }
        Ok(())
    }

    /// Draws one command.
    pub fn sample(&self, rng: &mut impl Rng) -> [f64; 3] {
        if rng.random::<f64>() < self.standing_share {
            return [0.0; 3];
        }
        let u = |rng: &mut dyn rand::RngCore, r: [f64; 2]| {
            r[0] + (r[1] - r[0]) * rand::Rng::random::<f64>(rng)
        };
        let mut c = [u(rng, self.vx), u(rng, self.vy), u(rng, self.wz)];
        if (c[0] * c[0] + c[1] * c[1]).sqrt() < self.min_norm {
            c[0] = 0.0;
            c[1] = 0.0;
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_stay_in_range_and_some_stand() {
        let cfg = CommandConfig::default();
        let mut rng = ahc_sim::rng::stream(1, 0, "command");
        let mut standing = 0;
        for _ in 0..2000 {
            let c = cfg.sample(&mut rng);
            assert!(
                (cfg.vx[0]..=cfg.vx[1]).contains(&c[0]) && (cfg.vy[0]..=cfg.vy[1]).contains(&c[1])
            );
            assert!((cfg.wz[0]..=cfg.wz[1]).contains(&c[2]));
            if c == [0.0; 3] {
                standing += 1;
            }
        }
        // 10 % standing share: 200 of 2000 expected; 4 sigma is about 54.
        assert!((146..=254).contains(&standing), "{standing}");
        let bad = CommandConfig {
            vx: [1.0, -1.0],
            ..CommandConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("command.vx")
        );
    }
}

//! What an evaluation runs: envs per patch, seed, threads, the protocol's constants (paper
//! defaults) and the env settings that are not the protocol's (randomization, simulator).
//! TOML with `deny_unknown_fields`: a misspelled key is an error that names it.

use ahc_env::randomization::RandomizationConfig;
use ahc_sim::SimConfig;
use ahc_terrain::EvalTerrainConfig;
use serde::{Deserialize, Serialize};

use crate::error::EvalError;

/// Settings of one evaluation (`Default` = the paper's protocol: 4 x 250 = 1000 envs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalConfig {
    /// Envs (= trials: one each) on every patch; the paper's 1000 envs are 4 x 250.
    pub envs_per_patch: usize,
    /// Seeds the terrain (the same for every policy), randomization and commands. Every patch
    /// uses it: env `i` gets the same randomization and command on each patch (paired trials).
    pub seed: u64,
    /// Simulation threads (0 = one per core).
    pub threads: usize,
    /// Locomotion: range of the per-episode forward speed command [m/s] (paper: 0.4-1.0).
    pub speed: [f64; 2],
    /// Locomotion: time limit [s] (paper: 20).
    pub locomotion_seconds: f64,
    /// Locomotion: +x progress from the start point that counts as crossing [m] (paper: the
    /// 8 m patch). The start lies `terrain.start_offset` inside the patch, so the crossing ends
    /// that far onto the flat border beyond the far edge.
    pub success_distance: f64,
    /// Recovery: time limit [s] (paper: 10); success is judged at its end.
    pub recovery_seconds: f64,
    /// Recovery: head height above the ground that counts as standing [m]; `None` = the recover
    /// task's target (`recover.terms.head_height_min`, 1.0 m).
    pub stand_head_height: Option<f64>,
    /// Recovery: after standing, a base height above the ground below this is a fall [m]
    /// (HoST's evaluation: 0.5).
    pub fall_base_height: f64,
    /// The evaluation strip (paper's patches).
    pub terrain: EvalTerrainConfig,
    /// Domain randomization during evaluation (default: the training ranges; the paper does not
    /// say, `RandomizationConfig::off()` for nominal physics).
    pub randomization: RandomizationConfig,
    /// Simulator settings (rates, gains); the policy's training values.
    pub sim: SimConfig,
    /// Progress lines on stderr.
    pub progress: bool,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            envs_per_patch: 250,
            seed: 1,
            threads: 0,
            speed: [0.4, 1.0],
            locomotion_seconds: 20.0,
            success_distance: 8.0,
            recovery_seconds: 10.0,
            stand_head_height: None,
            fall_base_height: 0.5,
            terrain: EvalTerrainConfig::default(),
            randomization: RandomizationConfig::default(),
            sim: SimConfig::default(),
            progress: true,
        }
    }
}

impl EvalConfig {
    /// Parses TOML; `source` (a file name) is named in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, EvalError> {
        let cfg: Self = toml::from_str(text).map_err(|e| EvalError::Parse {
            source_name: source.to_string(),
            message: e.to_string(),
        })?;
        cfg.validate().map_err(|e| EvalError::Parse {
            source_name: source.to_string(),
            message: e.to_string(),
        })?;
        Ok(cfg)
    }

    /// Checks every field; the error names the first bad one and its value.
    pub fn validate(&self) -> Result<(), EvalError> {
        if !(1..=100_000).contains(&self.envs_per_patch) {
            return Err(EvalError::config(
                "envs_per_patch",
                self.envs_per_patch,
                "must be in 1..=100000",
            ));
        }
        let [lo, hi] = self.speed;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(EvalError::config(
                "speed",
                format!("{:?}", self.speed),
                "must be [low, high] with 0 < low <= high [m/s]",
            ));
        }
        for (field, v) in [
            ("locomotion_seconds", self.locomotion_seconds),
            ("recovery_seconds", self.recovery_seconds),
        ] {
            if !(v > 0.0 && v <= 3600.0) {
                return Err(EvalError::config(field, v, "must be in (0, 3600] s"));
            }
        }
        self.terrain
            .validate()
            .map_err(|e| EvalError::config("terrain", e.to_string(), "invalid evaluation strip"))?;
        let t = &self.terrain;
        let room = f64::from(t.patch_size + t.border - t.start_offset);
        if !(self.success_distance > 0.0 && self.success_distance <= room) {
            return Err(EvalError::config(
                "success_distance",
                self.success_distance,
                &format!("must be in (0, {room}] m (patch + border beyond the start)"),
            ));
        }
        if let Some(h) = self.stand_head_height
            && !(h > 0.0 && h < 3.0)
        {
            return Err(EvalError::config(
                "stand_head_height",
                h,
                "must be in (0, 3) m",
            ));
        }
        if !(self.fall_base_height > 0.0 && self.fall_base_height < 2.0) {
            return Err(EvalError::config(
                "fall_base_height",
                self.fall_base_height,
                "must be in (0, 2) m",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_protocol() {
        let c = EvalConfig::default();
        assert!(c.validate().is_ok());
        assert_eq!(4 * c.envs_per_patch, 1000);
        assert_eq!(c.speed, [0.4, 1.0]);
        assert_eq!((c.locomotion_seconds, c.recovery_seconds), (20.0, 10.0));
        assert_eq!(c.success_distance, f64::from(c.terrain.patch_size));
    }

    #[test]
    fn bad_values_are_named() {
        let cases: [(&str, EvalConfig); 4] = [
            (
                "envs_per_patch",
                EvalConfig {
                    envs_per_patch: 0,
                    ..EvalConfig::default()
                },
            ),
            (
                "speed",
                EvalConfig {
                    speed: [1.0, 0.4],
                    ..EvalConfig::default()
                },
            ),
            (
                "success_distance",
                EvalConfig {
                    success_distance: 100.0,
                    ..EvalConfig::default()
                },
            ),
            (
                "fall_base_height",
                EvalConfig {
                    fall_base_height: f64::NAN,
                    ..EvalConfig::default()
                },
            ),
        ];
        for (field, cfg) in cases {
            let e = cfg.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
    }

    #[test]
    fn toml_errors_name_the_file_and_key() {
        let c = EvalConfig::from_toml("envs_per_patch = 4\nseed = 9\n", "eval.toml").unwrap();
        assert_eq!((c.envs_per_patch, c.seed), (4, 9));
        let e = EvalConfig::from_toml("env_per_patch = 4\n", "eval.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("eval.toml") && e.contains("env_per_patch"),
            "{e}"
        );
        let e = EvalConfig::from_toml("speed = [0.0, 1.0]\n", "eval.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("eval.toml") && e.contains("speed"), "{e}");
    }
}

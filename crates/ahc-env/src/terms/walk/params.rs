//! [`WalkTermParams`]: the walking terms' parameters, their defaults and their checks.

/// Parameters of the walking terms. Defaults are the paper's values where it prints them,
/// legged_gym's otherwise.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct WalkTermParams {
    /// Width of both tracking kernels [(m/s)^2 for `track_lin_vel`, (rad/s)^2 for
    /// `track_ang_vel`]; the paper's 0.25.
    pub tracking_sigma: f64,
    /// Swing height the `feet_clearance` term asks for: sole height above the terrain under the
    /// foot [m]. 0.08 m, the `foot_clearance_target` of public legged_gym-based humanoid configs.
    pub feet_clearance_target: f64,
    /// `feet_stumble` fires when a foot's horizontal contact force is at least this many times
    /// its vertical force [1]; the paper's 3.
    pub stumble_ratio: f64,
    /// Swing length `feet_air_time` rewards above (and penalizes below) [s]; the paper's 0.5.
    pub air_time_target: f64,
    /// `feet_air_time` is zero while the planar command's norm is at most this [m/s];
    /// legged_gym's 0.1.
    pub air_time_min_command: f64,
    /// `stuck`: the base counts as not moving at a planar speed up to this [m/s]; the paper's 0.1.
    pub stuck_max_speed: f64,
    /// `stuck`: only a planar command of at least this norm asks the base to move [m/s]; the
    /// paper's 0.2.
    pub stuck_min_command: f64,
    /// `hip_deviation` also counts hip pitch [bool]; false: hip roll and yaw only.
    pub hip_deviation_pitch: bool,
}

impl Default for WalkTermParams {
    fn default() -> Self {
        Self {
            tracking_sigma: 0.25,
            feet_clearance_target: 0.08,
            stumble_ratio: 3.0,
            air_time_target: 0.5,
            air_time_min_command: 0.1,
            stuck_max_speed: 0.1,
            stuck_min_command: 0.2,
            hip_deviation_pitch: false,
        }
    }
}

impl WalkTermParams {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("tracking_sigma", self.tracking_sigma),
            ("stumble_ratio", self.stumble_ratio),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "walk terms: {name} must be finite and > 0, got {v}"
                ));
            }
        }
        let non_negative = [
            ("feet_clearance_target", self.feet_clearance_target),
            ("air_time_target", self.air_time_target),
            ("air_time_min_command", self.air_time_min_command),
            ("stuck_max_speed", self.stuck_max_speed),
            ("stuck_min_command", self.stuck_min_command),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "walk terms: {name} must be finite and >= 0, got {v}"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_accepts_defaults_and_names_bad_fields() {
        assert_eq!(WalkTermParams::default().validate(), Ok(()));
        let p = WalkTermParams {
            tracking_sigma: -0.25,
            ..Default::default()
        };
        let err = p.validate().unwrap_err();
        assert!(
            err.contains("tracking_sigma") && err.contains("-0.25"),
            "{err}"
        );
        let p = WalkTermParams {
            tracking_sigma: 0.0,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().contains("tracking_sigma"));
        let p = WalkTermParams {
            stuck_min_command: f64::NAN,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().contains("stuck_min_command"));
        let p = WalkTermParams {
            feet_clearance_target: -0.01,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().contains("feet_clearance_target"));
    }

    #[test]
    fn params_deserialize_with_defaults_and_reject_unknown_fields() {
        let p: WalkTermParams = toml::from_str("stumble_ratio = 5.0").unwrap();
        assert_eq!(
            p,
            WalkTermParams {
                stumble_ratio: 5.0,
                ..Default::default()
            }
        );
        assert!(toml::from_str::<WalkTermParams>("stumble_ratoi = 5.0").is_err());
        let text = toml::to_string(&WalkTermParams::default()).unwrap();
        assert_eq!(
            toml::from_str::<WalkTermParams>(&text).unwrap(),
            WalkTermParams::default()
        );
    }
}

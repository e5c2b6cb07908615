//! Errors of the simulator crate. Each says what is wrong and, for set-up problems, what to run.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(
        "G1 model not found at {path}: run `make setup` (scripts/setup.sh) from the repository root, \
         or point `model_path` / $AHC_G1_XML at mjlab's g1.xml"
    )]
    ModelNotFound { path: PathBuf },
    #[error(
        "cannot read the G1 model {path}: {reason} (is it mjlab 1.6.0's g1.xml? `make setup` reinstalls it)"
    )]
    ModelInvalid { path: PathBuf, reason: String },
    #[error("building the 20-DoF model failed at step '{step}': {reason}")]
    Build { step: &'static str, reason: String },
    #[error("invalid simulator config: {field} = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
    #[error("invalid argument: {0}")]
    Argument(String),
}

/// A bad setting found by `SimConfig::validate` (ahc-robot), as this crate reports it.
impl From<ahc_robot::ConfigError> for SimError {
    fn from(e: ahc_robot::ConfigError) -> Self {
        Self::Config {
            field: e.field,
            value: e.value,
            reason: e.reason,
        }
    }
}

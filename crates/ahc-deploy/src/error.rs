//! Errors of deployment: every message names the file and field, the input or the step.

use std::path::PathBuf;

/// What went wrong in exporting, loading, running or comparing a policy bundle.
#[derive(Debug, thiserror::Error)]
pub enum DeployError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An atomic write failed (the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    /// A JSON file that does not parse into what it must hold.
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The cause (line and column included).
        source: serde_json::Error,
    },
    /// A field of a bundle file with a value that cannot be used.
    #[error("{}: {field} = {value}: {reason}", path.display())]
    Field {
        /// The file (`deploy.json`, `policy.json`, ...).
        path: PathBuf,
        /// The field, e.g. `joints[3].kp`.
        field: String,
        /// The value found.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// The policy spec or its ONNX export (errors name the layer or the file).
    #[error(transparent)]
    Onnx(#[from] ahc_onnx::Error),
    /// A robot state or command given to the runtime that the policy cannot take.
    #[error("policy input: {field} = {value}: {reason}")]
    Input {
        /// The field of the raw state, e.g. `q[3]`.
        field: String,
        /// The value.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// A sim-to-sim setting that cannot be used.
    #[error("invalid sim2sim config: {field} = {value}: {reason}")]
    Sim2Sim {
        /// The field of `Sim2SimConfig` (or of the bundle it conflicts with).
        field: String,
        /// The value.
        value: String,
        /// Why.
        reason: String,
    },
    /// The evaluation protocol failed.
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Eval(#[from] ahc_eval::EvalError),
    /// The robot config derived from the bundle is invalid.
    #[error(transparent)]
    G1Config(#[from] ahc_g1::ConfigError),
    /// The DDS link to the robot could not be opened.
    #[error(transparent)]
    Transport(#[from] ahc_g1::TransportError),
}

impl DeployError {
    /// A bad field of `path`.
    pub fn field(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self::Field {
            path: path.into(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// A bad value of the runtime's input.
    pub fn input(field: impl Into<String>, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::Input {
            field: field.into(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A bad sim-to-sim setting.
    pub fn sim2sim(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Self::Sim2Sim {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Result of this crate's operations.
pub type Result<T, E = DeployError> = std::result::Result<T, E>;

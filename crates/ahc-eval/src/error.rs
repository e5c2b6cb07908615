//! Errors of the evaluation: each names the config field, the file, the policy or the env.

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error("invalid eval config: {field} = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
    #[error("{source_name}: {message}")]
    Parse {
        source_name: String,
        message: String,
    },
    #[error("policy '{policy}': {message}")]
    Policy { policy: String, message: String },
    #[error(transparent)]
    Env(#[from] ahc_env::EnvError),
    #[error("eval report: {0}")]
    Report(String),
}

impl EvalError {
    pub fn config(field: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::Config {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

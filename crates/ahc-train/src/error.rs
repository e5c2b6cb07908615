//! Errors of the training stages (`ahc train`, `ahc distill`, `ahc finetune`, `ahc export`):
//! each names the config key, the file, the run directory or the worker that is wrong.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A config value that is out of range or does not fit another one.
    #[error("invalid config: {field} = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
    /// A `--set key=value` override that cannot be applied.
    #[error("--set {set}: {reason}")]
    Override { set: String, reason: String },
    /// A file that cannot be read, parsed or encoded.
    #[error("{}: {reason}", path.display())]
    File { path: PathBuf, reason: String },
    /// A run directory that cannot serve here (no complete checkpoint, the wrong kind of run).
    #[error("{}: {reason}", path.display())]
    Run { path: PathBuf, reason: String },
    /// Saved or computed data of the wrong shape: a broken invariant, not bad input.
    #[error("{0}")]
    Shape(String),
    /// One fine-tuning worker failed.
    #[error("worker {rank} ({task}): {source}")]
    Worker {
        rank: usize,
        task: &'static str,
        source: Box<TrainError>,
    },
    /// A lower layer that reports text: `ahc-rl`'s env and PPO interfaces, `ahc-nn`'s
    /// optimizer state.
    #[error("{0}")]
    Text(String),
    #[error(transparent)]
    Env(#[from] ahc_env::EnvError),
    #[error(transparent)]
    Nn(#[from] ahc_nn::NnError),
    #[error(transparent)]
    RunDir(#[from] ahc_run::RunError),
    #[error(transparent)]
    Motion(#[from] ahc_motion::MotionError),
    #[error(transparent)]
    Exchange(#[from] ahc_exchange::ExchangeError),
}

impl TrainError {
    pub fn config(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Self::Config {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    pub fn file(path: &Path, reason: impl std::fmt::Display) -> Self {
        Self::File {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    pub fn run(path: &Path, reason: impl Into<String>) -> Self {
        Self::Run {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    /// Whether this is a fine-tuning worker's "a peer left the group" (the consequence of
    /// another worker's failure, not a cause).
    pub fn is_peer_gone(&self) -> bool {
        match self {
            Self::Exchange(ahc_exchange::ExchangeError::PeerGone { .. }) => true,
            Self::Worker { source, .. } => source.is_peer_gone(),
            _ => false,
        }
    }

    /// A closure for `map_err` that names the file: `.map_err(TrainError::at(&path))`.
    pub fn at<E: std::fmt::Display>(path: &Path) -> impl FnOnce(E) -> Self + '_ {
        move |e| Self::file(path, e)
    }
}

/// The first of `fields` (config key, value) that is 0, as an error "must be >= 1".
pub fn require_positive(fields: &[(&str, u64)]) -> Result<()> {
    match fields.iter().find(|(_, v)| *v == 0) {
        Some((k, v)) => Err(TrainError::config(k, v, "must be >= 1")),
        None => Ok(()),
    }
}

/// `ppo.minibatches` must divide the samples of an iteration (`samples_key`, e.g.
/// `num_envs * ppo.steps_per_env`, equal to `samples`).
pub fn require_minibatches_divide(
    minibatches: usize,
    samples_key: &str,
    samples: usize,
) -> Result<()> {
    if samples.is_multiple_of(minibatches) {
        return Ok(());
    }
    Err(TrainError::config(
        "ppo.minibatches",
        minibatches,
        format!("does not divide {samples_key} = {samples}"),
    ))
}

/// The text errors of the lower layers into [`TrainError::Text`].
impl From<String> for TrainError {
    fn from(e: String) -> Self {
        Self::Text(e)
    }
}

pub type Result<T, E = TrainError> = std::result::Result<T, E>;

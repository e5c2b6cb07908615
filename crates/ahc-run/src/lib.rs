//! ahc-run: what a training run leaves on disk, written so that nothing is ever half-written.
//!
//! Every file it replaces is written through `ahc_atomic` (temporary beside it, synced,
//! renamed).
//! - [`run_dir`]: a self-describing run directory created before the first step: resolved
//!   config, seed, git commit and dirty flag, versions ([`RunDir`]).
//! - [`metrics`]: a CSV of scalars per iteration and TensorBoard event files ([`tensorboard`]).
//! - [`checkpoints`]: numbered checkpoints, atomic, the newest found on resume.
//! - [`progress`]: a one-line progress bar with rate and ETA on stderr.

pub mod checkpoints;
pub mod metrics;
pub mod progress;
pub mod run_dir;
pub mod tensorboard;

pub use run_dir::RunDir;

/// Errors name the file and what went wrong.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    #[error("{path}: {reason}")]
    Invalid {
        path: std::path::PathBuf,
        reason: String,
    },
}

impl RunError {
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

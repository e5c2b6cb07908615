//! Errors of the report crate: every one names the file it concerns.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// An atomic write failed (the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Draw { path: PathBuf, message: String },
    #[error(
        "no font for the charts: none of {tried:?} exists (install Debian's fonts-dejavu-core; scripts/setup.sh does)"
    )]
    NoFont { tried: Vec<PathBuf> },
}

impl ReportError {
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

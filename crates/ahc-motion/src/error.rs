//! Errors of the motion crate. Each names where the problem is: the file, its 1-based row and
//! column for CSV input; the clip, frame and joint for a clip that fails validation.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// Reading or writing a file failed.
    #[error("cannot {op} {path}: {source}")]
    Io {
        op: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// An atomic write failed (the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    /// A CSV cell or row is malformed. `row` and `column` are 1-based.
    #[error("{path}: row {row}, column {column}: {reason}")]
    Csv {
        path: PathBuf,
        row: usize,
        column: usize,
        reason: String,
    },
    /// A frame of a clip breaks an invariant: non-finite value, joint outside its range, ...
    /// `frame` is 0-based (CSV row `frame + 1`).
    #[error("clip '{clip}': frame {frame} (row {row}), {field}: {reason}", row = frame + 1)]
    Invalid {
        clip: String,
        frame: usize,
        field: String,
        reason: String,
    },
    /// A whole clip is unusable: bad fps, frame counts that disagree.
    #[error("clip '{clip}': {reason}")]
    InvalidClip { clip: String, reason: String },
    /// Encoding a PNG failed.
    #[error("cannot write the plot {path}: {reason}")]
    Png { path: PathBuf, reason: String },
    /// No clip of a data set is long enough for a window of `len` frames.
    #[error(
        "no window of {len} frames fits: the longest of the {clips} clips has {longest} frames"
    )]
    NoWindows {
        len: usize,
        clips: usize,
        longest: usize,
    },
    /// A bad argument (fps, window length, ...).
    #[error("invalid argument: {0}")]
    Argument(String),
}

impl MotionError {
    pub(crate) fn io(op: &'static str, path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            op,
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn invalid(
        clip: &str,
        frame: usize,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            clip: clip.to_string(),
            frame,
            field: field.into(),
            reason: reason.into(),
        }
    }
}

//! Errors of the crate, each naming what is wrong: the file, the tensor, the expected and the
//! found shape.

use std::path::PathBuf;

/// Everything that can go wrong in `ahc-nn`.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// A network configuration that cannot build a network.
    #[error("invalid network config: {0}")]
    InvalidConfig(String),

    /// A device name that this build cannot open.
    #[error("unknown or unavailable device `{name}`: {reason}")]
    UnknownDevice {
        /// The name as given.
        name: String,
        /// Why it cannot be opened (e.g. the crate was built without `cuda`).
        reason: String,
    },

    /// Reading or writing a checkpoint file failed at the file-system level.
    #[error("checkpoint {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },

    /// An atomic write failed (the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),

    /// The file exists but is not a readable safetensors file.
    #[error("checkpoint {} is corrupt or not a safetensors file: {message}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the reader said.
        message: String,
    },

    /// A tensor of the file has another shape than the module's parameter of the same name.
    #[error(
        "checkpoint {}: tensor `{tensor}` has shape {found:?} in the file, the module expects \
         {expected:?}{}",
        path.display(),
        more_problems(*others)
    )]
    ShapeMismatch {
        /// The file.
        path: PathBuf,
        /// The tensor's path in the module, e.g. `encoder.layers.0.weight`.
        tensor: String,
        /// The module's shape.
        expected: Vec<usize>,
        /// The file's shape.
        found: Vec<usize>,
        /// How many further problems the file has.
        others: usize,
    },

    /// The module has a parameter that the file lacks.
    #[error(
        "checkpoint {}: tensor `{tensor}` is missing from the file{}",
        path.display(),
        more_problems(*others)
    )]
    MissingTensor {
        /// The file.
        path: PathBuf,
        /// The tensor's path in the module.
        tensor: String,
        /// How many further problems the file has.
        others: usize,
    },

    /// The file has a tensor that the module has no parameter for (a file of another network).
    #[error(
        "checkpoint {}: tensor `{tensor}` of the file has no parameter in the module{}",
        path.display(),
        more_problems(*others)
    )]
    UnexpectedTensor {
        /// The file.
        path: PathBuf,
        /// The tensor's name in the file.
        tensor: String,
        /// How many further problems the file has.
        others: usize,
    },

    /// Any other problem applying a file's tensor (dtype, conversion).
    #[error("checkpoint {}: tensor `{tensor}`: {message}", path.display())]
    TensorLoad {
        /// The file.
        path: PathBuf,
        /// The tensor's path in the module.
        tensor: String,
        /// What went wrong.
        message: String,
    },

    /// A serialized running normalizer whose length does not fit its feature dimension.
    #[error("running normalizer state: expected {expected} values for dim {dim}, found {found}")]
    NormalizerState {
        /// The feature dimension.
        dim: usize,
        /// `1 + 2 * dim`.
        expected: usize,
        /// The length given.
        found: usize,
    },
}

fn more_problems(others: usize) -> String {
    if others == 0 {
        String::new()
    } else {
        format!(" (and {others} more problems)")
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, NnError>;

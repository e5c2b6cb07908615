//! Errors: what is wrong with a spec (`SpecError`), and the crate's operations (`Error`).
//!
//! Every message names where the problem is: the layer (`experts[1].layers[0].bias`), the
//! field and both sizes, or the file.

use std::path::PathBuf;

/// A `PolicySpec` that does not describe a network.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A size that does not match the size it must equal.
    #[error("{at}: {what} is {found}, expected {expected} ({rule})")]
    Shape {
        /// Where, e.g. `experts[1].layers[0].bias`.
        at: String,
        /// Which size, e.g. `length` or `in_dim`.
        what: &'static str,
        /// The size found.
        found: usize,
        /// The size required.
        expected: usize,
        /// What the required size is, e.g. `out_dim`.
        rule: String,
    },
    /// Something that must not be empty or zero.
    #[error("{at}: {what}")]
    Empty {
        /// Where, e.g. `gate.layers`.
        at: String,
        /// What is missing.
        what: &'static str,
    },
    /// A NaN or infinite value in the parameters.
    #[error("{at}[{index}] is {value}, not finite")]
    NonFinite {
        /// Which array, e.g. `mlp.layers[2].weight`.
        at: String,
        /// Index into it.
        index: usize,
        /// The value.
        value: f32,
    },
    /// A scalar outside its allowed range.
    #[error("{at} is {value}, must be {rule}")]
    Value {
        /// Which scalar, e.g. `normalizer.clip`.
        at: String,
        /// The value.
        value: f32,
        /// The allowed range.
        rule: &'static str,
    },
}

/// Errors of the forward pass and of reading and writing files.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The spec is not valid.
    #[error("invalid policy spec: {0}")]
    Spec(#[from] SpecError),
    /// The observation is not a whole number of rows of width D.
    #[error("observation of {found} values, expected {expected}")]
    Input {
        /// Number of values given.
        found: usize,
        /// What was required, e.g. `759` or `a multiple of 759`.
        expected: String,
    },
    /// An output buffer of the wrong length.
    #[error("output buffer of {found} values, expected {expected}")]
    Output {
        /// Length given.
        found: usize,
        /// Length required.
        expected: usize,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An atomic write failed (the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    /// A JSON file that is not a `PolicySpec`.
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The cause (with line and column).
        source: serde_json::Error,
    },
    /// A file whose spec parses but is not valid.
    #[error("{}: {source}", path.display())]
    InvalidFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with the spec.
        source: SpecError,
    },
}

/// Result of this crate's operations.
pub type Result<T, E = Error> = std::result::Result<T, E>;

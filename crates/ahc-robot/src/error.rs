//! The one error of this crate: a setting out of its range.

/// A bad setting of [`crate::config::SimConfig`]: the field, its value and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid simulator config: {field} = {value}: {reason}")]
pub struct ConfigError {
    pub field: String,
    pub value: String,
    pub reason: String,
}

//! Error type of the crate and the small checks every config `validate()` uses.
//!
//! A config error always names the offending field (dotted path from the config
//! root, e.g. `hurdle.max_height`) and the value that was rejected, so a bad TOML
//! file can be fixed without reading the source.

use std::path::PathBuf;

/// Everything that can go wrong while building or writing terrain.
#[derive(Debug, thiserror::Error)]
pub enum TerrainError {
    /// A configuration value is out of its allowed range.
    #[error("invalid terrain config: `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Dotted path of the field, e.g. `discrete.max_side`.
        field: String,
        /// The rejected value, formatted with `{:?}`.
        value: String,
        /// What the value must satisfy.
        reason: String,
    },
    /// A file could not be written (atomically: the file, the step, the cause).
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    /// The PNG encoder failed.
    #[error("png encoding failed for `{}`: {source}", path.display())]
    Png {
        /// The file that failed.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: png::EncodingError,
    },
}

impl TerrainError {
    /// Builds an [`TerrainError::InvalidConfig`] for `field` holding `value`.
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        reason: impl Into<String>,
    ) -> Self {
        Self::InvalidConfig {
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    /// The field named by an [`TerrainError::InvalidConfig`], `None` otherwise.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::InvalidConfig { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// `v` must be finite and `> 0`.
pub(crate) fn positive(field: &str, v: f32) -> Result<(), TerrainError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(TerrainError::invalid(field, v, "must be finite and > 0"))
    }
}

/// `v` must be finite and `>= 0`.
pub(crate) fn non_negative(field: &str, v: f32) -> Result<(), TerrainError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(TerrainError::invalid(field, v, "must be finite and >= 0"))
    }
}

/// `v` must lie in the closed interval `[lo, hi]`.
pub(crate) fn in_range(field: &str, v: f32, lo: f32, hi: f32) -> Result<(), TerrainError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(TerrainError::invalid(
            field,
            v,
            format!("must lie in [{lo}, {hi}]"),
        ))
    }
}

/// `lo <= hi` for a pair of fields; the error names the upper field.
pub(crate) fn ordered(
    field_hi: &str,
    lo: f32,
    hi: f32,
    field_lo: &str,
) -> Result<(), TerrainError> {
    if hi >= lo {
        Ok(())
    } else {
        Err(TerrainError::invalid(
            field_hi,
            hi,
            format!("must be >= `{field_lo}` ({lo})"),
        ))
    }
}

/// `v` must be a whole number of cells of size `cell` (within 0.1 % of a cell).
pub(crate) fn whole_cells(field: &str, v: f32, cell: f32) -> Result<(), TerrainError> {
    let n = v / cell;
    if (n - n.round()).abs() <= 1e-3 {
        Ok(())
    } else {
        Err(TerrainError::invalid(
            field,
            v,
            format!("must be a whole multiple of the cell size {cell} m"),
        ))
    }
}

/// Number of cells in a length that [`whole_cells`] accepted.
pub(crate) fn cells(len: f32, cell: f32) -> usize {
    (len / cell).round() as usize
}

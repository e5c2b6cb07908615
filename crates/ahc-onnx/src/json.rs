//! The spec as a JSON file (the serde form of `PolicySpec`), validated on reading.

use std::path::Path;

use crate::error::{Error, Result};
use crate::spec::PolicySpec;

impl PolicySpec {
    /// Reads and validates a spec written by `write_json`; errors name the file (and, for bad
    /// JSON, the line and column).
    pub fn read_json(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })?;
        let spec: Self = serde_json::from_str(&text).map_err(|source| Error::Json {
            path: path.into(),
            source,
        })?;
        spec.validate().map_err(|source| Error::InvalidFile {
            path: path.into(),
            source,
        })?;
        Ok(spec)
    }

    /// Writes the spec as JSON, atomically. f32 values round-trip exactly.
    pub fn write_json(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = serde_json::to_string(self).map_err(|source| Error::Json {
            path: path.into(),
            source,
        })?;
        Ok(ahc_atomic::replace(path, text.as_bytes())?)
    }
}

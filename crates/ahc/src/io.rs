//! File helpers of the CLI: TOML configs whose errors name the file. (Output goes through
//! `ahc_atomic`.)

use std::path::Path;

use anyhow::{Context, Result};

/// Reads a TOML config file into `T`, naming the file in every error.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read config {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("invalid config {}", path.display()))
}

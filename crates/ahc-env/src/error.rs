//! Errors of the environment crate: each names the config field or value that is wrong.

#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("invalid env config: {field} = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
    #[error("unknown reward term '{name}' in {field}; the {task} task has: {known}")]
    UnknownTerm {
        name: String,
        field: String,
        task: String,
        known: String,
    },
    #[error(transparent)]
    Sim(#[from] ahc_sim::SimError),
    #[error(transparent)]
    Terrain(#[from] ahc_terrain::TerrainError),
    #[error("invalid argument: {0}")]
    Argument(String),
}

impl EnvError {
    pub fn config(field: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::Config {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

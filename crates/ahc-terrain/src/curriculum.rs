//! Terrain curriculum (legged_gym's automatic level adjustment).
//!
//! Each env has a fixed column (`env % columns`, spreading envs evenly over
//! terrain types) and a level that moves on reset: up one level when the robot
//! got far, down one when it fell short of its command, and past the top level
//! to a uniformly random level (so mastered envs keep revisiting the grid).
//! Initial levels are uniform in `0..=max_init_level` (legged_gym: 0..5).
//! Each env owns a stream seeded from `(seed, "curriculum", env)`, so draws do
//! not depend on the order in which envs reset.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::TerrainError;
use crate::rng::{DOMAIN_CURRICULUM, TerrainRng, stream};

/// Curriculum settings; `Default` follows legged_gym.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumConfig {
    /// Highest initial level (inclusive); clamped to the top level.
    pub max_init_level: usize,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        Self { max_init_level: 4 }
    }
}

/// What to do with an env's level on reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LevelMove {
    /// One level harder (past the top: a random level).
    Up,
    /// One level easier (saturating at 0).
    Down,
    /// Keep the level.
    Stay,
}

/// legged_gym's rule on reset, all distances \[m\] in the horizontal plane:
/// `Up` if the robot ended more than half a patch from its origin, else `Down`
/// if it covered less than half of the commanded distance
/// (`|cmd| * episode length`), else `Stay`.
pub fn legged_gym_move(distance: f32, patch_size: f32, commanded_distance: f32) -> LevelMove {
    if distance > 0.5 * patch_size {
        LevelMove::Up
    } else if distance < 0.5 * commanded_distance {
        LevelMove::Down
    } else {
        LevelMove::Stay
    }
}

/// Per-env (level, column) assignment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TerrainCurriculum {
    levels: usize,
    columns: usize,
    env_level: Vec<usize>,
    env_column: Vec<usize>,
    rngs: Vec<TerrainRng>,
}

impl TerrainCurriculum {
    /// Assigns `num_envs` envs: column `i % columns`, level uniform in
    /// `0..=min(max_init_level, levels - 1)`.
    pub fn new(
        num_envs: usize,
        levels: usize,
        columns: usize,
        max_init_level: usize,
        seed: u64,
    ) -> Result<Self, TerrainError> {
        if levels == 0 {
            return Err(TerrainError::invalid("levels", levels, "must be >= 1"));
        }
        if columns == 0 {
            return Err(TerrainError::invalid("columns", columns, "must be >= 1"));
        }
        let top = max_init_level.min(levels - 1);
        let mut rngs: Vec<TerrainRng> = (0..num_envs)
            .map(|i| stream(seed, DOMAIN_CURRICULUM, i as u64, 0))
            .collect();
        let env_level = rngs.iter_mut().map(|r| r.random_range(0..=top)).collect();
        let env_column = (0..num_envs).map(|i| i % columns).collect();
        Ok(Self {
            levels,
            columns,
            env_level,
            env_column,
            rngs,
        })
    }

    /// Same as [`TerrainCurriculum::new`] with the settings of `cfg`.
    pub fn from_config(
        num_envs: usize,
        levels: usize,
        columns: usize,
        cfg: &CurriculumConfig,
        seed: u64,
    ) -> Result<Self, TerrainError> {
        Self::new(num_envs, levels, columns, cfg.max_init_level, seed)
    }

    /// Applies `mv` to `env`'s level and returns the new level.
    pub fn apply(&mut self, env: usize, mv: LevelMove) -> usize {
        let level = &mut self.env_level[env];
        *level = match mv {
            LevelMove::Stay => *level,
            LevelMove::Down => level.saturating_sub(1),
            LevelMove::Up if *level + 1 < self.levels => *level + 1,
            LevelMove::Up => self.rngs[env].random_range(0..self.levels),
        };
        *level
    }

    /// Current level of `env`.
    pub fn level(&self, env: usize) -> usize {
        self.env_level[env]
    }

    /// Column of `env` (fixed).
    pub fn column(&self, env: usize) -> usize {
        self.env_column[env]
    }

    /// Mean level over all envs (0 with no envs), for logging.
    pub fn mean_level(&self) -> f32 {
        if self.env_level.is_empty() {
            return 0.0;
        }
        let sum: usize = self.env_level.iter().sum();
        sum as f32 / self.env_level.len() as f32
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.env_level.len()
    }

    /// Number of levels.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Number of columns.
    pub fn columns(&self) -> usize {
        self.columns
    }
}

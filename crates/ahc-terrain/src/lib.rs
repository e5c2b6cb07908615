//! Terrain for AHC's fine-tuning stage and its evaluation.
//!
//! Units: metres \[m\] for lengths and heights, degrees \[deg\] for slope angles.
//! Height fields are vertex grids stored row-major (`heights[iy * nx + ix]`).
//!
//! Map of the crate:
//!
//! * [`heightfield`] - [`HeightField`], the vertex grid with bilinear lookup.
//! * [`generators`] - one file per sub-terrain ([`TerrainKind`]: flat, slope,
//!   hurdle, discrete), each filling one patch at a difficulty in [0, 1].
//! * [`grid`] - [`TerrainGridConfig`] and [`build_grid`], the paper's 10 x 12
//!   grid of 8 m patches (levels along x, columns along y).
//! * [`terrain`] - [`Terrain`] and [`Patch`], the built result (env origins,
//!   spawn points, obstacle lists).
//! * [`curriculum`] - [`TerrainCurriculum`], legged_gym's level up/down rule.
//! * [`eval`] - [`build_eval`], the paper's four evaluation patches.
//! * [`png`] - height-map images ([`write_png`], [`write_terrain_png`]).
//! * [`rng`] - seeded streams; the same seed always gives the same terrain.
//! * [`error`] - [`TerrainError`].
//!
//! ```
//! use ahc_terrain::{LevelMove, TerrainCurriculum, TerrainGridConfig, build_grid, legged_gym_move};
//!
//! let cfg = TerrainGridConfig { levels: 2, ..TerrainGridConfig::default() };
//! let terrain = build_grid(&cfg, 42)?;
//! let mut curriculum = TerrainCurriculum::new(8, terrain.levels, terrain.columns, 1, 42)?;
//! let [x, y, z] = terrain.env_origin(curriculum.level(0), curriculum.column(0));
//! assert!((z - terrain.height_at(x, y)).abs() < 1e-5);
//! // The robot ended 5 m from its origin: more than half a patch, so one level up.
//! let mv = legged_gym_move(5.0, cfg.patch_size, 6.0);
//! assert_eq!(mv, LevelMove::Up);
//! curriculum.apply(0, mv);
//! # Ok::<(), ahc_terrain::TerrainError>(())
//! ```

pub mod curriculum;
pub mod error;
pub mod eval;
pub mod generators;
pub mod grid;
pub mod heightfield;
pub mod png;
pub mod rng;
pub mod terrain;

pub use curriculum::{CurriculumConfig, LevelMove, TerrainCurriculum, legged_gym_move};
pub use error::TerrainError;
pub use eval::{EVAL_KINDS, EvalTask, EvalTerrainConfig, build_eval};
pub use generators::{
    DiscreteParams, GeneratorParams, HurdleParams, Obstacle, PatchInfo, SlopeParams, TerrainKind,
    generate,
};
pub use grid::{TerrainGridConfig, build_grid};
pub use heightfield::HeightField;
pub use png::{write_png, write_terrain_png};
pub use rng::TerrainRng;
pub use terrain::{Patch, Terrain};

//! The training terrain grid (paper: 10 levels x 12 columns of 8 m x 8 m).
//!
//! Layout \[m\]: the field's vertex (0, 0) is the world origin. A flat border of
//! `border` surrounds the patches. Level `l` runs along x and column `c` along
//! y: patch `(l, c)` spans `x in [border + l * patch_size, border + (l + 1) *
//! patch_size]` and the same for y with `c`. Neighbouring patches share their
//! edge vertices, which every generator leaves at height 0. Level `l` has
//! difficulty `l / (levels - 1)` (0 when there is a single level). Column `c`
//! uses generator `columns[c]` with variant = the number of earlier columns of
//! the same kind. Patch `(l, c)` draws its randomness from the stream
//! `(seed, "grid", l, c)`, so one patch's layout does not depend on the others.

use serde::{Deserialize, Serialize};

use crate::error::{TerrainError, cells, non_negative, positive, whole_cells};
use crate::generators::{
    DiscreteParams, GeneratorParams, HurdleParams, SlopeParams, TerrainKind, generate,
};
use crate::heightfield::HeightField;
use crate::rng::{DOMAIN_GRID, stream};
use crate::terrain::{ORIGIN_SQUARE, Patch, Terrain, origin_of};

/// Most vertices a field may have (about 256 MiB of `f32`).
pub const MAX_VERTICES: usize = 64 << 20;

/// Configuration of the training grid; `Default` is the paper's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainGridConfig {
    /// Number of difficulty levels, laid out along x (paper: 10).
    pub levels: usize,
    /// Terrain kind of each column, laid out along y (paper: 3 x flat, slope, hurdle, discrete).
    pub columns: Vec<TerrainKind>,
    /// Side of one square patch \[m\] (paper: 8.0).
    pub patch_size: f32,
    /// Vertex spacing of the height field \[m\] (legged_gym: 0.1).
    pub cell: f32,
    /// Width of the flat border around the grid \[m\].
    pub border: f32,
    /// Side of the central square whose highest vertex is the env origin z \[m\] (legged_gym: 2.0).
    pub origin_square: f32,
    /// Slope generator parameters.
    pub slope: SlopeParams,
    /// Hurdle generator parameters.
    pub hurdle: HurdleParams,
    /// Discrete-block generator parameters.
    pub discrete: DiscreteParams,
}

impl Default for TerrainGridConfig {
    fn default() -> Self {
        let columns = TerrainKind::ALL.iter().flat_map(|&k| [k; 3]).collect();
        Self {
            levels: 10,
            columns,
            patch_size: 8.0,
            cell: 0.1,
            border: 8.0,
            origin_square: ORIGIN_SQUARE,
            slope: SlopeParams::default(),
            hurdle: HurdleParams::default(),
            discrete: DiscreteParams::default(),
        }
    }
}

impl TerrainGridConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TerrainError> {
        if self.levels == 0 {
            return Err(TerrainError::invalid("levels", self.levels, "must be >= 1"));
        }
        if self.columns.is_empty() {
            return Err(TerrainError::invalid(
                "columns",
                &self.columns,
                "must not be empty",
            ));
        }
        positive("cell", self.cell)?;
        positive("patch_size", self.patch_size)?;
        whole_cells("patch_size", self.patch_size, self.cell)?;
        non_negative("border", self.border)?;
        whole_cells("border", self.border, self.cell)?;
        let [nx, ny] = self.vertex_counts();
        if nx.saturating_mul(ny) > MAX_VERTICES {
            return Err(TerrainError::invalid(
                "levels",
                self.levels,
                format!("grid of {nx} x {ny} vertices exceeds {MAX_VERTICES}"),
            ));
        }
        non_negative("origin_square", self.origin_square)?;
        self.slope.validate()?;
        self.hurdle.validate()?;
        self.discrete.validate()?;
        self.check_fit()
    }

    /// Cross-checks between generator parameters and the patch geometry.
    fn check_fit(&self) -> Result<(), TerrainError> {
        let s = self.patch_size;
        let platform = [
            ("slope.platform_size", self.slope.platform_size),
            ("hurdle.platform_size", self.hurdle.platform_size),
            ("discrete.platform_size", self.discrete.platform_size),
        ];
        for (field, p) in platform {
            if p >= s {
                return Err(TerrainError::invalid(
                    field,
                    p,
                    format!("must be < patch_size ({s})"),
                ));
            }
        }
        let smallest = platform
            .iter()
            .map(|&(_, p)| p)
            .fold(f32::INFINITY, f32::min);
        if self.origin_square > smallest + 1e-4 {
            // Spawns would no longer stand on flat ground.
            return Err(TerrainError::invalid(
                "origin_square",
                self.origin_square,
                format!("must not exceed the smallest platform_size ({smallest})"),
            ));
        }
        if self.hurdle.thickness < self.cell {
            return Err(TerrainError::invalid(
                "hurdle.thickness",
                self.hurdle.thickness,
                format!("must be >= cell ({})", self.cell),
            ));
        }
        // A block of the largest side must fit between the platform and the edge.
        let d = &self.discrete;
        let room = 0.5 * (s - d.platform_size) - d.edge_margin.max(self.cell) - self.cell;
        if d.max_side > room {
            return Err(TerrainError::invalid(
                "discrete.max_side",
                d.max_side,
                format!("must fit between platform and patch edge ({room:.3} m)"),
            ));
        }
        Ok(())
    }

    /// Vertex counts `[nx, ny]` of the world field (assumes valid sizes).
    pub fn vertex_counts(&self) -> [usize; 2] {
        let n = cells(self.patch_size, self.cell);
        let b = cells(self.border, self.cell);
        [
            2 * b + self.levels.saturating_mul(n) + 1,
            2 * b + self.columns.len().saturating_mul(n) + 1,
        ]
    }

    /// Difficulty in [0, 1] of `level`.
    pub fn difficulty(&self, level: usize) -> f32 {
        if self.levels <= 1 {
            0.0
        } else {
            level as f32 / (self.levels - 1) as f32
        }
    }

    /// Variant index of `column` (number of earlier columns of the same kind).
    /// Panics if `column >= columns.len()`.
    pub fn variant(&self, column: usize) -> usize {
        let kind = self.columns[column];
        self.columns[..column]
            .iter()
            .filter(|&&k| k == kind)
            .count()
    }

    /// The generator parameters, borrowed.
    pub fn generator_params(&self) -> GeneratorParams<'_> {
        GeneratorParams {
            slope: &self.slope,
            hurdle: &self.hurdle,
            discrete: &self.discrete,
        }
    }
}

/// Builds the training grid; the same `(cfg, seed)` always gives the same terrain.
pub fn build_grid(cfg: &TerrainGridConfig, seed: u64) -> Result<Terrain, TerrainError> {
    cfg.validate()?;
    let n = cells(cfg.patch_size, cfg.cell);
    let b = cells(cfg.border, cfg.cell);
    let [nx, ny] = cfg.vertex_counts();
    let columns = cfg.columns.len();
    let mut field = HeightField::new(nx, ny, cfg.cell, [0.0, 0.0]);
    let mut local = HeightField::new(n + 1, n + 1, cfg.cell, [0.0, 0.0]);
    let mut infos = Vec::with_capacity(cfg.levels * columns);
    for level in 0..cfg.levels {
        for column in 0..columns {
            let mut rng = stream(seed, DOMAIN_GRID, level as u64, column as u64);
            let info = generate(
                cfg.columns[column],
                &mut local,
                cfg.difficulty(level),
                cfg.variant(column),
                &mut rng,
                cfg.generator_params(),
            );
            let (ix0, iy0) = (b + level * n, b + column * n);
            field.blit(&local, ix0, iy0);
            infos.push((level, column, ix0, iy0, info));
        }
    }
    let patches = infos
        .into_iter()
        .map(|(level, column, ix0, iy0, info)| {
            let [x0, y0] = field.vertex_pos(ix0, iy0);
            let [x1, y1] = field.vertex_pos(ix0 + n, iy0 + n);
            let bounds = [x0, y0, x1, y1];
            let origin = origin_of(&field, bounds, cfg.origin_square);
            Patch {
                level,
                column,
                kind: cfg.columns[column],
                difficulty: cfg.difficulty(level),
                bounds,
                origin,
                start: origin,
                info: info.translated(x0, y0),
            }
        })
        .collect();
    Ok(Terrain {
        field,
        patches,
        levels: cfg.levels,
        columns,
    })
}

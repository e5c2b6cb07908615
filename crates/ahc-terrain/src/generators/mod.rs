//! Sub-terrain generators: each fills one square patch of vertices.
//!
//! A generator receives a patch-local [`HeightField`] and treats its whole
//! extent as the patch (side `(nx - 1) * cell` \[m\]). It overwrites every vertex,
//! so buffers can be reused. Shared invariants, all tested:
//!
//! * every vertex on the patch boundary stays at height 0, so neighbouring
//!   patches never meet in a cliff;
//! * the central platform (a square of `platform_size` \[m\]) is flat, so the
//!   environment origin (legged_gym: centre, z = max of the central 2 m x 2 m)
//!   is a safe spawn point;
//! * the returned [`PatchInfo`] lists what was drawn (slope angle, obstacle
//!   rectangles and heights) in the coordinates of the field passed in.
//!
//! Difficulty `d` is clamped to [0, 1]; `variant` is the index of the column
//! among the columns of the same kind (0, 1, 2 in the paper's grid).

pub mod discrete;
pub mod flat;
pub mod hurdle;
pub mod slope;

use serde::{Deserialize, Serialize};

use crate::heightfield::HeightField;
use crate::rng::TerrainRng;

pub use discrete::DiscreteParams;
pub use hurdle::HurdleParams;
pub use slope::SlopeParams;

/// The four training terrain types of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum TerrainKind {
    /// Plane at height 0.
    Flat,
    /// Pyramid slope around a flat central platform (up or down).
    Slope,
    /// Regularly spaced bars.
    Hurdle,
    /// Random rectangular blocks.
    Discrete,
}

impl TerrainKind {
    /// All kinds, in the paper's column order.
    pub const ALL: [TerrainKind; 4] = [Self::Flat, Self::Slope, Self::Hurdle, Self::Discrete];

    /// The lowercase name used in configs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Flat => "flat",
            Self::Slope => "slope",
            Self::Hurdle => "hurdle",
            Self::Discrete => "discrete",
        }
    }
}

impl std::fmt::Display for TerrainKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One raised axis-aligned rectangle (a hurdle bar or a discrete block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// `[x0, y0, x1, y1]` \[m\] of the rectangle.
    pub rect: [f32; 4],
    /// Height above the surrounding ground \[m\].
    pub height: f32,
}

impl Obstacle {
    /// Side lengths `[along x, along y]` \[m\].
    pub fn size(&self) -> [f32; 2] {
        [self.rect[2] - self.rect[0], self.rect[3] - self.rect[1]]
    }

    /// The same obstacle shifted by `(dx, dy)` \[m\].
    pub fn translated(&self, dx: f32, dy: f32) -> Self {
        let [x0, y0, x1, y1] = self.rect;
        Self {
            rect: [x0 + dx, y0 + dy, x1 + dx, y1 + dy],
            height: self.height,
        }
    }
}

/// What a generator drew, for tests, logging and evaluation bookkeeping.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PatchInfo {
    /// Slope angle \[deg\]: positive when the ground rises from the patch edge
    /// (pyramid up, evaluation ridge), negative for a pyramid down, 0 otherwise.
    pub slope_deg: f32,
    /// Raised rectangles in drawing order (empty for flat and slope).
    pub obstacles: Vec<Obstacle>,
}

impl PatchInfo {
    /// The same info with every obstacle shifted by `(dx, dy)` \[m\].
    pub fn translated(&self, dx: f32, dy: f32) -> Self {
        Self {
            slope_deg: self.slope_deg,
            obstacles: self
                .obstacles
                .iter()
                .map(|o| o.translated(dx, dy))
                .collect(),
        }
    }
}

/// The parameter structs the dispatcher needs, borrowed from a config.
#[derive(Debug, Clone, Copy)]
pub struct GeneratorParams<'a> {
    /// Slope generator parameters.
    pub slope: &'a SlopeParams,
    /// Hurdle generator parameters.
    pub hurdle: &'a HurdleParams,
    /// Discrete-block generator parameters.
    pub discrete: &'a DiscreteParams,
}

/// Fills `patch` with a sub-terrain of `kind` at `difficulty` (clamped to
/// [0, 1], NaN -> 0) and returns what was drawn. Only `Discrete` draws from `rng`.
pub fn generate(
    kind: TerrainKind,
    patch: &mut HeightField,
    difficulty: f32,
    variant: usize,
    rng: &mut TerrainRng,
    params: GeneratorParams<'_>,
) -> PatchInfo {
    let d = clamp_difficulty(difficulty);
    match kind {
        TerrainKind::Flat => flat::fill(patch),
        TerrainKind::Slope => slope::fill(patch, d, variant, params.slope),
        TerrainKind::Hurdle => hurdle::fill(patch, d, variant, params.hurdle),
        TerrainKind::Discrete => discrete::fill(patch, d, rng, params.discrete),
    }
}

/// Difficulty clamped to [0, 1]; NaN maps to 0.
pub fn clamp_difficulty(d: f32) -> f32 {
    if d.is_nan() { 0.0 } else { d.clamp(0.0, 1.0) }
}

/// The patch square `[x0, y0, x1, y1]` \[m\] of side `size` centred in `field`.
pub(crate) fn centred_square(field: &HeightField, size: f32) -> [f32; 4] {
    let [x0, y0, x1, y1] = field.extent();
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let h = 0.5 * size;
    [cx - h, cy - h, cx + h, cy + h]
}

/// The edge margin actually used: at least one cell, so that no obstacle
/// vertex ever lands on the patch boundary.
pub(crate) fn effective_margin(field: &HeightField, margin: f32) -> f32 {
    margin.max(field.cell)
}

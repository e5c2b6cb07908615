//! Discrete sub-terrain: random axis-aligned rectangular blocks.
//!
//! The paper: 20 rectangles, sides U(0.5, 2.0) \[m\], heights U(0.03, 0.15) \[m\].
//! We scale the height range with difficulty: heights U(min_height,
//! min_height + d * (max_height - min_height)), so level 0 has 0.03 m blocks
//! and the top level spans the paper's full range. Each block is drawn as
//! (side x, side y, height, position); positions are uniform over the places
//! where the block lies inside the patch (minus `edge_margin`, at least one
//! cell) without touching the central platform (plus half a cell). Where
//! blocks overlap, a vertex takes the higher block.

use serde::{Deserialize, Serialize};

use super::{Obstacle, PatchInfo, centred_square, effective_margin};
use crate::error::{TerrainError, non_negative, ordered, positive};
use crate::heightfield::HeightField;
use crate::rng::{TerrainRng, uniform};

/// Rejection-sampling tries per block before the deterministic fallback.
const PLACEMENT_TRIES: usize = 64;

/// Parameters of the training discrete-block generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DiscreteParams {
    /// Number of blocks per patch (paper: 20).
    pub count: usize,
    /// Smallest block side \[m\] (paper: 0.5).
    pub min_side: f32,
    /// Largest block side \[m\] (paper: 2.0).
    pub max_side: f32,
    /// Lowest block height, at every difficulty \[m\] (paper: 0.03).
    pub min_height: f32,
    /// Highest block height, reached at difficulty 1 \[m\] (paper: 0.15).
    pub max_height: f32,
    /// Side of the block-free central square \[m\] (the spawn platform).
    pub platform_size: f32,
    /// Gap between blocks and the patch edge \[m\] (at least one cell is kept).
    pub edge_margin: f32,
}

impl Default for DiscreteParams {
    fn default() -> Self {
        Self {
            count: 20,
            min_side: 0.5,
            max_side: 2.0,
            min_height: 0.03,
            max_height: 0.15,
            platform_size: 2.0,
            edge_margin: 0.1,
        }
    }
}

impl DiscreteParams {
    /// Checks ranges; errors name `discrete.<field>`.
    pub fn validate(&self) -> Result<(), TerrainError> {
        if self.count > 10_000 {
            return Err(TerrainError::invalid(
                "discrete.count",
                self.count,
                "must be <= 10000",
            ));
        }
        positive("discrete.min_side", self.min_side)?;
        ordered(
            "discrete.max_side",
            self.min_side,
            self.max_side,
            "discrete.min_side",
        )?;
        positive("discrete.min_height", self.min_height)?;
        ordered(
            "discrete.max_height",
            self.min_height,
            self.max_height,
            "discrete.min_height",
        )?;
        if self.max_height > 1.0 {
            return Err(TerrainError::invalid(
                "discrete.max_height",
                self.max_height,
                "must be <= 1 m",
            ));
        }
        non_negative("discrete.platform_size", self.platform_size)?;
        non_negative("discrete.edge_margin", self.edge_margin)
    }

    /// Upper end of the block height range \[m\] at difficulty `d` in [0, 1].
    pub fn height_bound(&self, d: f32) -> f32 {
        self.min_height + d * (self.max_height - self.min_height)
    }
}

/// How to scatter blocks over a patch; shared by training and evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockSpec {
    /// Number of blocks.
    pub count: usize,
    /// Side range `[lo, hi]` \[m\], drawn independently for x and y.
    pub side: [f32; 2],
    /// Height range `[lo, hi]` \[m\].
    pub height: [f32; 2],
    /// Rectangle `[x0, y0, x1, y1]` \[m\] that no block may touch, if any.
    pub keep_clear: Option<[f32; 4]>,
    /// Gap to the patch edge \[m\] (at least one cell is kept).
    pub edge_margin: f32,
}

/// Fills a training discrete patch (see the module doc).
pub fn fill(
    patch: &mut HeightField,
    d: f32,
    rng: &mut TerrainRng,
    params: &DiscreteParams,
) -> PatchInfo {
    patch.heights.fill(0.0);
    let spec = BlockSpec {
        count: params.count,
        side: [params.min_side, params.max_side],
        height: [params.min_height, params.height_bound(d)],
        keep_clear: Some(centred_square(patch, params.platform_size)),
        edge_margin: params.edge_margin,
    };
    PatchInfo {
        slope_deg: 0.0,
        obstacles: place_blocks(patch, &spec, rng),
    }
}

/// Draws `spec.count` blocks onto `patch` (raising vertices, never lowering)
/// and returns them. A block that cannot be placed at all (only possible
/// when the spec does not fit the patch) is skipped.
pub fn place_blocks(
    patch: &mut HeightField,
    spec: &BlockSpec,
    rng: &mut TerrainRng,
) -> Vec<Obstacle> {
    let [px0, py0, px1, py1] = patch.extent();
    let m = effective_margin(patch, spec.edge_margin);
    let area = [px0 + m, py0 + m, px1 - m, py1 - m];
    let pad = 0.5 * patch.cell;
    let clear = spec
        .keep_clear
        .map(|[a, b, c, e]| [a - pad, b - pad, c + pad, e + pad]);
    let mut out = Vec::with_capacity(spec.count);
    for _ in 0..spec.count {
        let w = uniform(rng, spec.side[0], spec.side[1]);
        let l = uniform(rng, spec.side[0], spec.side[1]);
        let h = uniform(rng, spec.height[0], spec.height[1]);
        if let Some(rect) = position(rng, area, clear, w, l) {
            patch.raise_rect(rect, h);
            out.push(Obstacle { rect, height: h });
        }
    }
    out
}

/// A `w x l` rectangle inside `area` avoiding `clear`: rejection sampling, then
/// a push out of `clear` along x or y as a fallback.
fn position(
    rng: &mut TerrainRng,
    area: [f32; 4],
    clear: Option<[f32; 4]>,
    w: f32,
    l: f32,
) -> Option<[f32; 4]> {
    let (xmax, ymax) = (area[2] - w, area[3] - l);
    if xmax < area[0] || ymax < area[1] {
        return None;
    }
    let hits = |x: f32, y: f32| {
        clear.is_some_and(|c| x < c[2] && x + w > c[0] && y < c[3] && y + l > c[1])
    };
    let (mut x, mut y) = (area[0], area[1]);
    for _ in 0..PLACEMENT_TRIES {
        x = uniform(rng, area[0], xmax);
        y = uniform(rng, area[1], ymax);
        if !hits(x, y) {
            return Some([x, y, x + w, y + l]);
        }
    }
    let c = clear?;
    // Fallback: keep one coordinate of the last try, move the other beside `clear`.
    let candidates = [(c[0] - w, y), (c[2], y), (x, c[1] - l), (x, c[3])];
    candidates
        .into_iter()
        .find(|&(cx, cy)| {
            cx >= area[0] && cx <= xmax && cy >= area[1] && cy <= ymax && !hits(cx, cy)
        })
        .map(|(cx, cy)| [cx, cy, cx + w, cy + l])
}

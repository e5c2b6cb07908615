//! Slope sub-terrains.
//!
//! Training (legged_gym's "pyramid slope"): height 0 on the patch edge, rising
//! (or falling) at angle `d * max_slope_deg` \[deg\] towards a flat square
//! platform of side `platform_size` \[m\] in the centre:
//! `h = s * tan(angle) * min(dist_x, dist_y, cap)`, where `dist_*` is the
//! distance \[m\] of the vertex to the nearest patch edge along that axis,
//! `cap = (side - platform_size) / 2` and `s = +1` for even variants (up,
//! centre high) and `-1` for odd ones (down, centre low). A minimum of
//! functions with slope <= 1 along an axis has slope <= 1, so the gradient
//! along x and along y never exceeds `tan(angle)`.
//!
//! Evaluation ([`fill_ridge`]): a ridge along x, `h = tan(angle) * dist_x`,
//! constant along y, so a crossing along +x climbs to the middle and descends.

use serde::{Deserialize, Serialize};

use super::PatchInfo;
use crate::error::{TerrainError, in_range, non_negative};
use crate::heightfield::HeightField;

/// Parameters of the training slope generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SlopeParams {
    /// Slope angle at difficulty 1 \[deg\] (paper: 16.6).
    pub max_slope_deg: f32,
    /// Side of the flat central platform \[m\] (legged_gym: 2.0).
    pub platform_size: f32,
}

impl Default for SlopeParams {
    fn default() -> Self {
        Self {
            max_slope_deg: 16.6,
            platform_size: 2.0,
        }
    }
}

impl SlopeParams {
    /// Checks ranges; errors name `slope.<field>`.
    pub fn validate(&self) -> Result<(), TerrainError> {
        in_range("slope.max_slope_deg", self.max_slope_deg, 0.0, 60.0)?;
        non_negative("slope.platform_size", self.platform_size)
    }

    /// Slope angle \[deg\] at difficulty `d` in [0, 1].
    pub fn angle_deg(&self, d: f32) -> f32 {
        d * self.max_slope_deg
    }
}

/// Fills a pyramid slope (see the module doc). Even `variant` = up, odd = down.
pub fn fill(patch: &mut HeightField, d: f32, variant: usize, params: &SlopeParams) -> PatchInfo {
    let angle = params.angle_deg(d);
    let sign = if variant.is_multiple_of(2) { 1.0 } else { -1.0 };
    let grad = angle.to_radians().tan();
    let cell = patch.cell;
    let side = (patch.nx.min(patch.ny) - 1) as f32 * cell;
    let cap = (0.5 * (side - params.platform_size)).max(0.0);
    let (nx, ny) = (patch.nx, patch.ny);
    for iy in 0..ny {
        let dy = iy.min(ny - 1 - iy) as f32 * cell;
        for ix in 0..nx {
            let dx = ix.min(nx - 1 - ix) as f32 * cell;
            patch.set(ix, iy, sign * grad * dx.min(dy).min(cap));
        }
    }
    PatchInfo {
        slope_deg: sign * angle,
        obstacles: Vec::new(),
    }
}

/// Fills an evaluation ridge along x at `angle_deg` \[deg\] (see the module doc).
pub fn fill_ridge(patch: &mut HeightField, angle_deg: f32) -> PatchInfo {
    let grad = angle_deg.to_radians().tan();
    let (nx, ny, cell) = (patch.nx, patch.ny, patch.cell);
    for ix in 0..nx {
        let h = grad * ix.min(nx - 1 - ix) as f32 * cell;
        for iy in 0..ny {
            patch.set(ix, iy, h);
        }
    }
    PatchInfo {
        slope_deg: angle_deg,
        obstacles: Vec::new(),
    }
}

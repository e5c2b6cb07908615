//! Hurdle sub-terrain: regularly spaced bars.
//!
//! A bar is a raised strip of `thickness` \[m\] across the patch, running from
//! `edge_margin` \[m\] to `side - edge_margin` along its length. Variants 0 and 1
//! draw lines of constant x (bars to step over when walking along x), variant
//! 2 lines of constant y; the variant also picks the spacing `spacing[variant % 3]`
//! \[m\]. Bar centres sit at `centre +- spacing * (k + 1/2)`, k = 0, 1, ...; bars
//! that would touch the central platform (`platform_size` \[m\] square, plus half
//! a cell) or come closer than the margin to the patch edge are left out. All
//! bars of a patch have the height `min_height + d * (max_height - min_height)`.

use serde::{Deserialize, Serialize};

use super::{Obstacle, PatchInfo, effective_margin};
use crate::error::{TerrainError, in_range, non_negative, ordered, positive};
use crate::heightfield::HeightField;

/// Parameters of the training hurdle generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct HurdleParams {
    /// Bar height at difficulty 0 \[m\] (our choice: 0.02).
    pub min_height: f32,
    /// Bar height at difficulty 1 \[m\] (paper: 0.10).
    pub max_height: f32,
    /// Bar width across its length \[m\].
    pub thickness: f32,
    /// Distance between bar centres \[m\] for variants 0, 1 and 2.
    pub spacing: [f32; 3],
    /// Side of the bar-free central square \[m\] (the spawn platform).
    pub platform_size: f32,
    /// Gap between bar ends / outer bars and the patch edge \[m\] (at least one cell is kept).
    pub edge_margin: f32,
}

impl Default for HurdleParams {
    fn default() -> Self {
        Self {
            min_height: 0.02,
            max_height: 0.10,
            thickness: 0.2,
            spacing: [1.0, 1.5, 1.0],
            platform_size: 2.0,
            edge_margin: 0.1,
        }
    }
}

impl HurdleParams {
    /// Checks ranges; errors name `hurdle.<field>`.
    pub fn validate(&self) -> Result<(), TerrainError> {
        non_negative("hurdle.min_height", self.min_height)?;
        in_range("hurdle.max_height", self.max_height, 0.0, 1.0)?;
        ordered(
            "hurdle.max_height",
            self.min_height,
            self.max_height,
            "hurdle.min_height",
        )?;
        positive("hurdle.thickness", self.thickness)?;
        for (i, &s) in self.spacing.iter().enumerate() {
            positive(&format!("hurdle.spacing[{i}]"), s)?;
            if s <= self.thickness {
                return Err(TerrainError::invalid(
                    format!("hurdle.spacing[{i}]"),
                    s,
                    format!("must exceed hurdle.thickness ({})", self.thickness),
                ));
            }
        }
        non_negative("hurdle.platform_size", self.platform_size)?;
        non_negative("hurdle.edge_margin", self.edge_margin)
    }

    /// Bar height \[m\] at difficulty `d` in [0, 1].
    pub fn height(&self, d: f32) -> f32 {
        self.min_height + d * (self.max_height - self.min_height)
    }
}

/// Which way a bar runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarAxis {
    /// Lines of constant x (bar spans y; crossed when walking along x).
    ConstX,
    /// Lines of constant y (bar spans x; crossed when walking along y).
    ConstY,
}

impl BarAxis {
    /// The orientation used by a training variant.
    pub fn of_variant(variant: usize) -> Self {
        if variant % 3 == 2 {
            Self::ConstY
        } else {
            Self::ConstX
        }
    }
}

/// Fills a training hurdle patch (see the module doc).
pub fn fill(patch: &mut HeightField, d: f32, variant: usize, params: &HurdleParams) -> PatchInfo {
    patch.heights.fill(0.0);
    let axis = BarAxis::of_variant(variant);
    let spacing = params.spacing[variant % 3];
    let [x0, y0, x1, y1] = patch.extent();
    let (lo, hi) = match axis {
        BarAxis::ConstX => (x0, x1),
        BarAxis::ConstY => (y0, y1),
    };
    let centre = 0.5 * (lo + hi);
    let half_t = 0.5 * params.thickness;
    let margin = effective_margin(patch, params.edge_margin);
    let clear = 0.5 * params.platform_size + 0.5 * patch.cell;
    let mut offsets = Vec::new();
    let mut k = 0usize;
    loop {
        let off = spacing * (k as f32 + 0.5);
        if centre + off + half_t > hi - margin {
            break;
        }
        if off - half_t > clear {
            offsets.push(off);
        }
        k += 1;
    }
    let mut centres: Vec<f32> = offsets.iter().rev().map(|o| centre - o).collect();
    centres.extend(offsets.iter().map(|o| centre + o));
    let h = params.height(d);
    let heights = vec![h; centres.len()];
    let obstacles = draw_bars(
        patch,
        axis,
        &centres,
        &heights,
        params.thickness,
        params.edge_margin,
    );
    PatchInfo {
        slope_deg: 0.0,
        obstacles,
    }
}

/// Raises one bar per entry of `centres` (world coordinate \[m\] across the bar)
/// with the matching entry of `heights` \[m\]; bars span the patch along their
/// length minus `edge_margin` (at least one cell) at both ends. Returns the
/// drawn rectangles. Does not clear the patch first.
pub fn draw_bars(
    patch: &mut HeightField,
    axis: BarAxis,
    centres: &[f32],
    heights: &[f32],
    thickness: f32,
    edge_margin: f32,
) -> Vec<Obstacle> {
    let [x0, y0, x1, y1] = patch.extent();
    let m = effective_margin(patch, edge_margin);
    let half_t = 0.5 * thickness;
    centres
        .iter()
        .zip(heights)
        .map(|(&c, &h)| {
            let rect = match axis {
                BarAxis::ConstX => [c - half_t, y0 + m, c + half_t, y1 - m],
                BarAxis::ConstY => [x0 + m, c - half_t, x1 - m, c + half_t],
            };
            patch.raise_rect(rect, h);
            Obstacle { rect, height: h }
        })
        .collect()
}

//! The paper's four evaluation patches (Table 1): plane, slope, hurdle, discrete.
//!
//! Layout \[m\]: four `patch_size` squares side by side along y, in that order,
//! separated by flat strips of `gap` and surrounded by a flat `border`; field
//! vertex (0, 0) is the world origin. Patch `k` spans
//! `x in [border, border + patch_size]`,
//! `y in [border + k * (patch_size + gap), ... + patch_size]`.
//!
//! * plane: height 0.
//! * slope: a ridge along x at angle U(slope_min_deg, slope_max_deg) \[deg\]:
//!   height 0 at both x edges, highest at the middle, constant along y, so an
//!   8 m crossing along +x climbs and then descends.
//! * hurdle: `n` bars of constant x (3 for locomotion, 8 for recovery), centres
//!   evenly spaced at `x0 + k * patch_size / (n + 1)`, k = 1..n, each with its
//!   own height U(hurdle_min_height, hurdle_max_height).
//! * discrete: `discrete_count` blocks, sides U(min_side, max_side), heights
//!   U(discrete_min_height, discrete_max_height), kept off a `start_clear`
//!   square around the start point.
//!
//! Start points (`Patch::start`): locomotion `(x0 + start_offset, y centre)`,
//! facing +x; recovery the patch centre, except on the slope, whose centre is
//! the ridge crest: there the middle of the rising face `(x0 + patch_size / 4,
//! y centre)`. z is the ground height there. Patch `k` draws from the stream
//! `(seed, "eval", k)`.

use serde::{Deserialize, Serialize};

use crate::error::{TerrainError, cells, in_range, non_negative, ordered, positive, whole_cells};
use crate::generators::discrete::{BlockSpec, place_blocks};
use crate::generators::hurdle::{BarAxis, draw_bars};
use crate::generators::{PatchInfo, TerrainKind, slope};
use crate::heightfield::HeightField;
use crate::rng::{DOMAIN_EVAL, stream, uniform};
use crate::terrain::{ORIGIN_SQUARE, Patch, Terrain, origin_of};

/// The evaluation patches, in layout order.
pub const EVAL_KINDS: [TerrainKind; 4] = TerrainKind::ALL;

/// Which evaluation the terrain is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum EvalTask {
    /// Walk across the patch along +x.
    Locomotion,
    /// Stand up from a fallen posture.
    Recovery,
}

/// Configuration of the evaluation strip; `Default` is the paper's setup.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EvalTerrainConfig {
    /// Side of each square evaluation patch \[m\] (paper: 8.0).
    pub patch_size: f32,
    /// Vertex spacing \[m\].
    pub cell: f32,
    /// Flat border around the strip \[m\].
    pub border: f32,
    /// Flat strip between neighbouring patches along y \[m\].
    pub gap: f32,
    /// Side of the central square whose highest vertex is the origin z \[m\].
    pub origin_square: f32,
    /// Smallest ridge angle \[deg\] (paper: 12).
    pub slope_min_deg: f32,
    /// Largest ridge angle \[deg\] (paper: 16).
    pub slope_max_deg: f32,
    /// Lowest hurdle bar \[m\] (paper: 0.08).
    pub hurdle_min_height: f32,
    /// Highest hurdle bar \[m\] (paper: 0.10).
    pub hurdle_max_height: f32,
    /// Number of bars for the locomotion task (paper: 3).
    pub hurdles_locomotion: usize,
    /// Number of bars for the recovery task (paper: 8).
    pub hurdles_recovery: usize,
    /// Bar width along x \[m\].
    pub hurdle_thickness: f32,
    /// Number of discrete blocks (training value: 20).
    pub discrete_count: usize,
    /// Smallest block side \[m\] (training value: 0.5).
    pub discrete_min_side: f32,
    /// Largest block side \[m\] (training value: 2.0).
    pub discrete_max_side: f32,
    /// Lowest block \[m\] (paper: 0.08).
    pub discrete_min_height: f32,
    /// Highest block \[m\] (paper: 0.10).
    pub discrete_max_height: f32,
    /// Gap between obstacles and the patch edge \[m\] (at least one cell is kept).
    pub edge_margin: f32,
    /// Locomotion start: distance from the patch's low-x edge \[m\].
    pub start_offset: f32,
    /// Side of the square around the start kept free of discrete blocks \[m\].
    pub start_clear: f32,
}

impl Default for EvalTerrainConfig {
    fn default() -> Self {
        Self {
            patch_size: 8.0,
            cell: 0.1,
            border: 8.0,
            gap: 1.0,
            origin_square: ORIGIN_SQUARE,
            slope_min_deg: 12.0,
            slope_max_deg: 16.0,
            hurdle_min_height: 0.08,
            hurdle_max_height: 0.10,
            hurdles_locomotion: 3,
            hurdles_recovery: 8,
            hurdle_thickness: 0.2,
            discrete_count: 20,
            discrete_min_side: 0.5,
            discrete_max_side: 2.0,
            discrete_min_height: 0.08,
            discrete_max_height: 0.10,
            edge_margin: 0.1,
            start_offset: 0.5,
            start_clear: 1.0,
        }
    }
}

impl EvalTerrainConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TerrainError> {
        positive("cell", self.cell)?;
        positive("patch_size", self.patch_size)?;
        for (field, v) in [
            ("patch_size", self.patch_size),
            ("border", self.border),
            ("gap", self.gap),
        ] {
            non_negative(field, v)?;
            whole_cells(field, v, self.cell)?;
        }
        if cells(self.patch_size, self.cell) > 10_000 || cells(self.border, self.cell) > 10_000 {
            return Err(TerrainError::invalid(
                "patch_size",
                self.patch_size,
                "field too large",
            ));
        }
        non_negative("origin_square", self.origin_square)?;
        in_range("slope_min_deg", self.slope_min_deg, 0.0, 60.0)?;
        in_range("slope_max_deg", self.slope_max_deg, 0.0, 60.0)?;
        ordered(
            "slope_max_deg",
            self.slope_min_deg,
            self.slope_max_deg,
            "slope_min_deg",
        )?;
        non_negative("hurdle_min_height", self.hurdle_min_height)?;
        in_range("hurdle_max_height", self.hurdle_max_height, 0.0, 1.0)?;
        ordered(
            "hurdle_max_height",
            self.hurdle_min_height,
            self.hurdle_max_height,
            "hurdle_min_height",
        )?;
        positive("hurdle_thickness", self.hurdle_thickness)?;
        if self.hurdle_thickness < self.cell {
            return Err(TerrainError::invalid(
                "hurdle_thickness",
                self.hurdle_thickness,
                format!("must be >= cell ({})", self.cell),
            ));
        }
        for (field, n) in [
            ("hurdles_locomotion", self.hurdles_locomotion),
            ("hurdles_recovery", self.hurdles_recovery),
        ] {
            let pitch = self.patch_size / (n as f32 + 1.0);
            let edge = self.edge_margin.max(self.cell);
            if n == 0
                || pitch <= self.hurdle_thickness
                || pitch - 0.5 * self.hurdle_thickness <= edge
            {
                return Err(TerrainError::invalid(
                    field,
                    n,
                    "must be >= 1 and leave room between bars and to the patch edge",
                ));
            }
        }
        if self.discrete_count > 10_000 {
            return Err(TerrainError::invalid(
                "discrete_count",
                self.discrete_count,
                "must be <= 10000",
            ));
        }
        positive("discrete_min_side", self.discrete_min_side)?;
        ordered(
            "discrete_max_side",
            self.discrete_min_side,
            self.discrete_max_side,
            "discrete_min_side",
        )?;
        let room = self.patch_size - 2.0 * (self.edge_margin.max(self.cell) + self.cell);
        if self.discrete_max_side > room {
            return Err(TerrainError::invalid(
                "discrete_max_side",
                self.discrete_max_side,
                format!("must fit inside the patch minus margins ({room:.3} m)"),
            ));
        }
        positive("discrete_min_height", self.discrete_min_height)?;
        in_range("discrete_max_height", self.discrete_max_height, 0.0, 1.0)?;
        ordered(
            "discrete_max_height",
            self.discrete_min_height,
            self.discrete_max_height,
            "discrete_min_height",
        )?;
        non_negative("edge_margin", self.edge_margin)?;
        in_range("start_offset", self.start_offset, 0.0, self.patch_size)?;
        in_range("start_clear", self.start_clear, 0.0, self.patch_size)
    }

    /// Number of hurdle bars for `task`.
    pub fn hurdle_count(&self, task: EvalTask) -> usize {
        match task {
            EvalTask::Locomotion => self.hurdles_locomotion,
            EvalTask::Recovery => self.hurdles_recovery,
        }
    }

    /// Patch-local start `(x, y)` \[m\] of `kind` for `task` (see the module doc).
    pub fn local_start(&self, kind: TerrainKind, task: EvalTask) -> [f32; 2] {
        let s = self.patch_size;
        match (task, kind) {
            (EvalTask::Locomotion, _) => [self.start_offset, 0.5 * s],
            (EvalTask::Recovery, TerrainKind::Slope) => [0.25 * s, 0.5 * s],
            (EvalTask::Recovery, _) => [0.5 * s, 0.5 * s],
        }
    }
}

/// Builds the evaluation strip for `task`; the same inputs give the same terrain.
pub fn build_eval(
    cfg: &EvalTerrainConfig,
    task: EvalTask,
    seed: u64,
) -> Result<Terrain, TerrainError> {
    cfg.validate()?;
    let n = cells(cfg.patch_size, cfg.cell);
    let b = cells(cfg.border, cfg.cell);
    let g = cells(cfg.gap, cfg.cell);
    let k = EVAL_KINDS.len();
    let nx = 2 * b + n + 1;
    // With `gap` = 0 neighbours share their edge vertices; the later patch wins.
    let ny = 2 * b + k * n + (k - 1) * g + 1;
    let mut field = HeightField::new(nx, ny, cfg.cell, [0.0, 0.0]);
    let mut local = HeightField::new(n + 1, n + 1, cfg.cell, [0.0, 0.0]);
    let mut placed = Vec::with_capacity(k);
    for (index, &kind) in EVAL_KINDS.iter().enumerate() {
        let info = fill_eval_patch(cfg, task, kind, &mut local, seed, index);
        let (ix0, iy0) = (b, b + index * (n + g));
        field.blit(&local, ix0, iy0);
        placed.push((index, kind, ix0, iy0, info));
    }
    let patches = placed
        .into_iter()
        .map(|(index, kind, ix0, iy0, info)| {
            let [x0, y0] = field.vertex_pos(ix0, iy0);
            let [x1, y1] = field.vertex_pos(ix0 + n, iy0 + n);
            let bounds = [x0, y0, x1, y1];
            let [sx, sy] = cfg.local_start(kind, task);
            let (sx, sy) = (x0 + sx, y0 + sy);
            Patch {
                level: 0,
                column: index,
                kind,
                difficulty: 1.0,
                bounds,
                origin: origin_of(&field, bounds, cfg.origin_square),
                start: [sx, sy, field.height_at(sx, sy)],
                info: info.translated(x0, y0),
            }
        })
        .collect();
    Ok(Terrain {
        field,
        patches,
        levels: 1,
        columns: k,
    })
}

/// Draws evaluation patch `index` of `kind` into the patch-local `local`.
fn fill_eval_patch(
    cfg: &EvalTerrainConfig,
    task: EvalTask,
    kind: TerrainKind,
    local: &mut HeightField,
    seed: u64,
    index: usize,
) -> PatchInfo {
    let mut rng = stream(seed, DOMAIN_EVAL, index as u64, 0);
    local.heights.fill(0.0);
    let s = cfg.patch_size;
    match kind {
        TerrainKind::Flat => PatchInfo::default(),
        TerrainKind::Slope => {
            let angle = uniform(&mut rng, cfg.slope_min_deg, cfg.slope_max_deg);
            slope::fill_ridge(local, angle)
        }
        TerrainKind::Hurdle => {
            let count = cfg.hurdle_count(task);
            let pitch = s / (count as f32 + 1.0);
            let centres: Vec<f32> = (1..=count).map(|i| i as f32 * pitch).collect();
            let heights: Vec<f32> = (0..count)
                .map(|_| uniform(&mut rng, cfg.hurdle_min_height, cfg.hurdle_max_height))
                .collect();
            let obstacles = draw_bars(
                local,
                BarAxis::ConstX,
                &centres,
                &heights,
                cfg.hurdle_thickness,
                cfg.edge_margin,
            );
            PatchInfo {
                slope_deg: 0.0,
                obstacles,
            }
        }
        TerrainKind::Discrete => {
            let [sx, sy] = cfg.local_start(kind, task);
            let h = 0.5 * cfg.start_clear;
            let spec = BlockSpec {
                count: cfg.discrete_count,
                side: [cfg.discrete_min_side, cfg.discrete_max_side],
                height: [cfg.discrete_min_height, cfg.discrete_max_height],
                keep_clear: (cfg.start_clear > 0.0).then_some([sx - h, sy - h, sx + h, sy + h]),
                edge_margin: cfg.edge_margin,
            };
            PatchInfo {
                slope_deg: 0.0,
                obstacles: place_blocks(local, &spec, &mut rng),
            }
        }
    }
}

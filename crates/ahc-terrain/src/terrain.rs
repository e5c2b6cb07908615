//! A built terrain: one world height field plus the patches laid out on it.
//!
//! Patches are stored level-major: `patches[level * columns + column]`. All
//! positions are world coordinates \[m\]; the field's vertex (0, 0) is at the
//! world origin for both the training grid and the evaluation strip.

use crate::generators::{PatchInfo, TerrainKind};
use crate::heightfield::HeightField;

/// Side of the central square \[m\] whose highest vertex gives the env origin z
/// (legged_gym's rule), used unless a config says otherwise.
pub const ORIGIN_SQUARE: f32 = 2.0;

/// One sub-terrain placed on the world field.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    /// Difficulty level (row along x); 0 for evaluation patches.
    pub level: usize,
    /// Column along y (evaluation: patch index).
    pub column: usize,
    /// Terrain type.
    pub kind: TerrainKind,
    /// Difficulty in [0, 1] the generator was called with.
    pub difficulty: f32,
    /// `[x0, y0, x1, y1]` \[m\] of the patch.
    pub bounds: [f32; 4],
    /// Env origin \[m\]: patch centre, z = highest vertex of the central square.
    pub origin: [f32; 3],
    /// Spawn point \[m\] (training: `origin`; evaluation: see `eval`), z = ground height.
    pub start: [f32; 3],
    /// What the generator drew, in world coordinates.
    pub info: PatchInfo,
}

impl Patch {
    /// Spawn point \[m\] (same as the `start` field).
    pub fn start(&self) -> [f32; 3] {
        self.start
    }

    /// Centre `(x, y)` \[m\] of the patch.
    pub fn centre(&self) -> [f32; 2] {
        let [x0, y0, x1, y1] = self.bounds;
        [0.5 * (x0 + x1), 0.5 * (y0 + y1)]
    }

    /// Whether `(x, y)` \[m\] lies inside the patch bounds (edges included).
    pub fn contains(&self, x: f32, y: f32) -> bool {
        let [x0, y0, x1, y1] = self.bounds;
        x >= x0 && x <= x1 && y >= y0 && y <= y1
    }
}

/// A world height field and its patches.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// World height field.
    pub field: HeightField,
    /// Patches, level-major: `patches[level * columns + column]`.
    pub patches: Vec<Patch>,
    /// Number of difficulty levels (rows along x).
    pub levels: usize,
    /// Number of columns (along y).
    pub columns: usize,
}

impl Terrain {
    /// The patch at `(level, column)`, `None` when out of range.
    pub fn get_patch(&self, level: usize, column: usize) -> Option<&Patch> {
        if level < self.levels && column < self.columns {
            self.patches.get(level * self.columns + column)
        } else {
            None
        }
    }

    /// The patch at `(level, column)`.
    ///
    /// # Panics
    /// When `level >= levels` or `column >= columns`.
    pub fn patch(&self, level: usize, column: usize) -> &Patch {
        self.get_patch(level, column).unwrap_or_else(|| {
            panic!(
                "patch ({level}, {column}) out of range: terrain has {} levels x {} columns",
                self.levels, self.columns
            )
        })
    }

    /// Env origin \[m\] of patch `(level, column)`; panics like [`Terrain::patch`].
    pub fn env_origin(&self, level: usize, column: usize) -> [f32; 3] {
        self.patch(level, column).origin
    }

    /// The patch containing `(x, y)` \[m\], if any (first match on shared edges).
    pub fn patch_at(&self, x: f32, y: f32) -> Option<&Patch> {
        self.patches.iter().find(|p| p.contains(x, y))
    }

    /// Ground height \[m\] at `(x, y)`; shorthand for `field.height_at`.
    #[inline]
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        self.field.height_at(x, y)
    }
}

/// legged_gym's origin rule: the centre of `bounds` with z = the highest vertex
/// inside the central `square` \[m\] (ground height at the centre if the square
/// holds no vertex).
pub(crate) fn origin_of(field: &HeightField, bounds: [f32; 4], square: f32) -> [f32; 3] {
    let cx = 0.5 * (bounds[0] + bounds[2]);
    let cy = 0.5 * (bounds[1] + bounds[3]);
    let h = 0.5 * square;
    let z = field
        .max_in([cx - h, cy - h, cx + h, cy + h])
        .unwrap_or_else(|| field.height_at(cx, cy));
    [cx, cy, z]
}

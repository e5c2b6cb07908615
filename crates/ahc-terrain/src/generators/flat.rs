//! Flat sub-terrain: every vertex at height 0 \[m\].

use super::PatchInfo;
use crate::heightfield::HeightField;

/// Sets the whole patch to height 0.
pub fn fill(patch: &mut HeightField) -> PatchInfo {
    patch.heights.fill(0.0);
    PatchInfo::default()
}

//! Floor grid: line geoms in the renderer's user scene, `2 GRID_HALF_LINES + 1` lines along x
//! and as many along y, `spacing` \[m\] apart, a few millimetres above the model's plane and
//! centred on the camera's look-at point snapped to the spacing (so the lines stay fixed in the
//! world while the camera follows the robot).

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_visualization::MjvScene;

use crate::error::{RenderError, Result};
use crate::options::GRID_HALF_LINES;

/// Height of the lines above the plane \[m\] (avoids depth fighting with the plane).
const LIFT: f64 = 0.003;
/// Line width \[pixels\].
const LINE_WIDTH: f64 = 1.0;

/// The height \[m\] of the first horizontal plane attached to the world, if the model has one.
pub(crate) fn plane_height(model: &MjModel) -> Option<f64> {
    let types = model.geom_type();
    let bodies = model.geom_bodyid();
    (0..types.len())
        .find(|&i| types[i] == MjtGeomBase::mjGEOM_PLANE && bodies[i] == 0)
        .map(|i| model.geom_pos()[i][2])
}

/// Replaces the geoms of `scene` by the grid around `centre` at height `z` \[m\].
pub(crate) fn draw(
    scene: &mut MjvScene,
    centre: [f64; 3],
    spacing: f64,
    z: f64,
    rgba: [f32; 4],
) -> Result<()> {
    scene.clear_geom();
    let n = GRID_HALF_LINES as f64;
    let cx = (centre[0] / spacing).round() * spacing;
    let cy = (centre[1] / spacing).round() * spacing;
    let half = n * spacing;
    let z = z + LIFT;
    for k in -(GRID_HALF_LINES as i64)..=(GRID_HALF_LINES as i64) {
        let d = k as f64 * spacing;
        for (from, to) in [
            ([cx + d, cy - half, z], [cx + d, cy + half, z]),
            ([cx - half, cy + d, z], [cx + half, cy + d, z]),
        ] {
            // SAFETY: the geom uses no material, texture, flex or skin (ids stay -1).
            let geom = unsafe {
                scene.try_create_geom(MjtGeom::mjGEOM_LINE, None, None, None, Some(rgba))
            }
            .map_err(|e| RenderError::Draw {
                reason: format!("floor grid: {e}"),
            })?;
            geom.connect(LINE_WIDTH, from, to);
        }
    }
    Ok(())
}

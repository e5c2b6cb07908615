//! The renderer's own copy of the model, restyled for drawing: offscreen buffer at least the
//! image size, effects as in [`RenderOptions`], opaque robot and ground colours. The physics
//! fields are untouched, so the copy stays layout-compatible with the caller's `MjData`.

use mujoco_rs::prelude::*;

use crate::options::{RenderOptions, SHADOW_SIZE};

/// Whether geom type `t` (MuJoCo's `mjtGeom`) is ground: a plane or a height field.
pub(crate) fn is_ground_type(t: MjtGeomBase) -> bool {
    matches!(t, MjtGeomBase::mjGEOM_PLANE | MjtGeomBase::mjGEOM_HFIELD)
}

/// A copy of `model` styled by `opts` for a `width x height` renderer.
pub(crate) fn styled_copy(
    model: &MjModel,
    width: u32,
    height: u32,
    opts: &RenderOptions,
) -> MjModel {
    let mut m = model.clone();
    {
        let vis = m.vis_mut();
        vis.global.offwidth = vis.global.offwidth.max(width as i32);
        vis.global.offheight = vis.global.offheight.max(height as i32);
        vis.quality.offsamples = opts.multisample as i32;
        vis.quality.shadowsize = if opts.shadows { SHADOW_SIZE } else { 0 };
    }
    if !opts.reflection {
        m.mat_reflectance_mut().fill(0.0);
    }
    let types: Vec<MjtGeomBase> = m.geom_type().to_vec();
    let mut recoloured = Vec::new();
    for (i, (rgba, t)) in m.geom_rgba_mut().iter_mut().zip(types).enumerate() {
        let colour = if is_ground_type(t) {
            opts.ground_rgba
        } else {
            opts.robot_rgba
        };
        if let Some(c) = colour {
            *rgba = c;
            recoloured.push(i);
        }
    }
    // A material's colour overrides geom_rgba: recoloured geoms drop their material.
    // SAFETY: -1 is MuJoCo's "no material", valid for every geom.
    let matid = unsafe { m.geom_matid_mut() };
    for i in recoloured {
        matid[i] = -1;
    }
    m
}

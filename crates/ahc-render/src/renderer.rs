//! Headless offscreen renderer: mujoco-rs's `MjRenderer` (an EGL pbuffer context on the first
//! EGL device that opens one, Mesa's llvmpipe when there is no GPU, and MuJoCo's offscreen
//! context) over a styled copy of the model (`style.rs`).
//!
//! `render` copies the caller's `MjData` into the renderer's own (MuJoCo's `mjv_copyData`, the
//! visualization fields only), so the caller's data is only read. Output: a [`Frame`] of
//! `width x height` RGB pixels, top row first. What is drawn (geoms, terrain, colours) is the
//! renderer's model; the data only supplies the state, so a randomized physics copy of the
//! model (same layout) renders like the original. The OpenGL context belongs to the thread
//! that made it: `Renderer` is not `Send`.

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::{MjRenderer, RendererError};
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::camera::Camera;
use crate::error::{RenderError, Result};
use crate::frame::Frame;
use crate::options::{MAX_SAMPLES, RenderOptions};
use crate::{grid, style};

/// Largest image side accepted \[pixels\].
pub const MAX_SIDE: u32 = 8192;

pub struct Renderer {
    inner: MjRenderer,
    /// The renderer's copy of the caller's state, over the styled model copy.
    scratch: MjData<Box<MjModel>>,
    width: u32,
    height: u32,
    options: RenderOptions,
    /// Height of the model's plane \[m\], where the floor grid goes (None: no plane).
    grid_z: Option<f64>,
}

/// The message of `e` followed by those of its sources.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(inner) = src {
        s.push_str(": ");
        s.push_str(&inner.to_string());
        src = inner.source();
    }
    s
}

fn draw_err(e: RendererError) -> RenderError {
    RenderError::Draw { reason: chain(&e) }
}

impl Renderer {
    /// A `width x height` renderer for `model` with the default [`RenderOptions`] (no
    /// shadows, multisampling or reflection; opaque robot, coloured ground, 1 m floor grid).
    pub fn new(model: &MjModel, width: u32, height: u32) -> Result<Self> {
        Self::with_options(model, width, height, RenderOptions::default())
    }

    /// A `width x height` renderer for `model` drawing as `options` say.
    pub fn with_options(
        model: &MjModel,
        width: u32,
        height: u32,
        options: RenderOptions,
    ) -> Result<Self> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(RenderError::BadSize {
                width,
                height,
                max: MAX_SIDE,
            });
        }
        if options.multisample > MAX_SAMPLES {
            return Err(RenderError::BadSamples {
                samples: options.multisample,
                max: MAX_SAMPLES,
            });
        }
        if let Some(s) = options.floor_grid
            && !(s.is_finite() && s > 0.0)
        {
            return Err(RenderError::BadOption {
                field: "floor_grid",
                value: s,
                expected: "a grid spacing > 0 m",
            });
        }
        let styled = style::styled_copy(model, width, height, &options);
        let inner = MjRenderer::builder()
            .width(width)
            .height(height)
            .num_visual_user_geom(options.grid_geoms() as u32)
            .opts(visible_groups(options.collision_geoms))
            .build(&styled)
            .map_err(|e| match e {
                RendererError::GlutinError(g) => RenderError::Context {
                    width,
                    height,
                    reason: chain(&g),
                },
                other => RenderError::Context {
                    width,
                    height,
                    reason: chain(&other),
                },
            })?;
        let grid_z = grid::plane_height(&styled);
        let mut scratch = MjData::new(Box::new(styled));
        scratch.forward();
        let mut renderer = Self {
            inner,
            scratch,
            width,
            height,
            options,
            grid_z,
        };
        renderer.warm_up()?;
        Ok(renderer)
    }

    /// Draws one frame of the model's initial state and discards it: the first frame of a
    /// fresh MuJoCo context differs from later ones of the same state in a few pixels at the
    /// horizon, and videos should not start with that.
    fn warm_up(&mut self) -> Result<()> {
        let cam = Camera::fixed([0.0; 3]);
        self.inner.set_camera(cam.to_mjv([0.0; 3]));
        self.inner.sync_data(&mut self.scratch).map_err(draw_err)?;
        self.inner.render().map_err(draw_err)
    }

    /// Image size \[pixels\].
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Draws the state in `data` from `camera`. `data`'s model is the renderer's model or one
    /// with its joints and other geoms: the lean training model drawn on its visual copy
    /// (`ahc_sim::build_g1_visual`), whose pose is then recomputed from `qpos`.
    pub fn render<M: ModelType>(&mut self, data: &MjData<M>, camera: &Camera) -> Result<Frame> {
        camera.validate()?;
        if data.model().ngeom() == self.scratch.model().ngeom() {
            data.copy_visual_to(&mut self.scratch)
                .map_err(|e| RenderError::ModelMismatch { reason: chain(&e) })?;
        } else {
            let (nq, want) = (data.qpos().len(), self.scratch.qpos().len());
            if nq != want {
                return Err(RenderError::ModelMismatch {
                    reason: format!(
                        "the state has {nq} positions, the renderer's model {want}: not the \
                         same robot"
                    ),
                });
            }
            self.scratch.qpos_mut().copy_from_slice(data.qpos());
            self.scratch.forward(); // kinematics and the body-attached light
        }
        let lookat = camera.lookat(&self.scratch)?;
        if let (Some(spacing), Some(z)) = (self.options.floor_grid, self.grid_z) {
            let rgba = self.options.grid_rgba;
            grid::draw(self.inner.user_scene_mut(), lookat, spacing, z, rgba)?;
        }
        self.inner.set_camera(camera.to_mjv(lookat));
        self.inner.sync_data(&mut self.scratch).map_err(draw_err)?;
        self.inner.render().map_err(draw_err)?;
        let rgb = self
            .inner
            .rgb_flat()
            .ok_or_else(|| RenderError::Draw {
                reason: "RGB read-back is disabled".to_string(),
            })?
            .to_vec();
        Frame::new(self.width, self.height, rgb)
    }
}

/// MuJoCo's default visualization options with every geom group shown (mjlab's collision
/// geoms are in group 3, hidden by MuJoCo's defaults), or all but group 3.
fn visible_groups(collision: bool) -> MjvOption {
    let mut opt = MjvOption::default();
    opt.geomgroup.fill(1);
    if !collision {
        opt.geomgroup[COLLISION_GROUP] = 0;
    }
    opt
}

/// mjlab's geom group of the G1's collision geoms.
const COLLISION_GROUP: usize = 3;

//! What a renderer draws and how: effects (shadows, multisampling, reflection; all off by
//! default, they cost time on a software rasterizer), the colours of the robot and the ground,
//! and a floor grid on planes so that motion under a tracking camera shows.

/// Rendering options (colours are linear RGBA in [0, 1]).
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Shadow maps (MuJoCo's `vis.quality.shadowsize` 4096 when on, none when off). The G1's
    /// only light does not cast shadows, so on the plain G1 scene this changes nothing.
    pub shadows: bool,
    /// Offscreen multisamples (`vis.quality.offsamples`), 0 = off; at most [`MAX_SAMPLES`].
    pub multisample: u32,
    /// Keep the materials' reflectance (off: every material's reflectance is set to 0).
    pub reflection: bool,
    /// Colour of every geom that is not the ground (mjlab's collision geoms are translucent
    /// green at alpha 0.3); `None` keeps the model's colours.
    pub robot_rgba: Option<[f32; 4]>,
    /// Colour of the ground geoms (planes and height fields); `None` keeps the model's.
    pub ground_rgba: Option<[f32; 4]>,
    /// Spacing \[m\] of grid lines drawn just above planes, centred under the camera; `None`:
    /// no grid. Height fields get none (their 0.1 m cells already show motion).
    pub floor_grid: Option<f64>,
    /// Colour of the grid lines.
    pub grid_rgba: [f32; 4],
    /// Draw mjlab's collision geoms (group 3). Off for a model with visual meshes
    /// (`ahc_sim::build_g1_visual`), where the meshes are the robot's shape.
    pub collision_geoms: bool,
}

/// Upper bound on [`RenderOptions::multisample`] (OpenGL implementations clamp lower).
pub const MAX_SAMPLES: u32 = 16;
/// Shadow-map size used when shadows are on \[texels\].
pub const SHADOW_SIZE: i32 = 4096;
/// Half the side of the floor grid \[lines each way from the centre\].
pub const GRID_HALF_LINES: usize = 12;

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            shadows: false,
            multisample: 0,
            reflection: false,
            robot_rgba: Some([0.72, 0.75, 0.80, 1.0]),
            ground_rgba: Some([0.30, 0.36, 0.42, 1.0]),
            floor_grid: Some(1.0),
            grid_rgba: [0.42, 0.47, 0.53, 1.0],
            collision_geoms: true,
        }
    }
}

impl RenderOptions {
    /// For a model with the G1's visual meshes and scenery (`ahc_sim::build_g1_visual`):
    /// the model's own materials (silver and black robot, checker ground, sky), the collision
    /// geoms hidden, no drawn grid (the checker shows motion).
    pub fn meshes() -> Self {
        Self {
            robot_rgba: None,
            ground_rgba: None,
            floor_grid: None,
            collision_geoms: false,
            ..Self::default()
        }
    }
}

impl RenderOptions {
    /// The number of user geoms the grid needs (lines in x and in y).
    pub(crate) fn grid_geoms(&self) -> usize {
        if self.floor_grid.is_some() {
            2 * (2 * GRID_HALF_LINES + 1)
        } else {
            0
        }
    }
}

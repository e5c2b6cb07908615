//! ahc-render: headless videos and snapshots of the simulated G1.
//!
//! - [`Renderer`]: an offscreen EGL/OpenGL context (Mesa's llvmpipe without a GPU) and MuJoCo's
//!   renderer over a styled copy of the model; `render(&data, &camera)` gives a [`Frame`]
//!   (`width x height` RGB bytes, top row first). Every geom group is drawn (ahc-sim's G1 keeps
//!   only its collision geoms); shadows, multisampling and reflection are off unless
//!   [`RenderOptions`] turns them on.
//! - [`Camera`]: a free camera looking at a body (followed) or a fixed point, from a distance
//!   \[m\], azimuth and elevation \[deg\].
//! - [`VideoWriter`]: MP4 through `ffmpeg` (libx264, yuv420p) or GIF through the `gif` crate,
//!   chosen by extension; [`write_png`] for one frame. All files are written atomically.
//! - [`LiveViewer`]: MuJoCo's interactive viewer on a live trial (orbit camera, mouse
//!   perturbation, pause and slow motion), where a display exists.
//!
//! System packages (EGL, Mesa, ffmpeg): `scripts/setup-render.sh`.

pub mod camera;
pub mod error;
pub mod frame;
mod grid;
pub mod options;
mod png;
pub mod renderer;
mod style;
pub mod text;
pub mod video;
pub mod viewer;

pub use camera::{Camera, Target};
pub use error::{RenderError, Result};
pub use frame::Frame;
pub use options::RenderOptions;
pub use png::write_png;
pub use renderer::Renderer;
pub use video::{GifWriter, Mp4Writer, VideoWriter};
pub use viewer::{Controls, LiveViewer};

//! The errors of rendering and encoding; each names what failed and, where a system package
//! is missing, the script that installs it.

use std::path::PathBuf;

/// What the set-up hint says wherever a system package is the likely cause.
pub const SETUP_HINT: &str = "run scripts/setup-render.sh";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No EGL offscreen OpenGL context could be created (libEGL, Mesa's EGL vendor or its GL
    /// drivers are missing, or no device works).
    #[error(
        "could not create a headless EGL/OpenGL context for a {width}x{height} renderer: {reason} \
         (EGL and Mesa's GL drivers are needed: {SETUP_HINT})"
    )]
    Context {
        width: u32,
        height: u32,
        reason: String,
    },
    #[error("the image size {width}x{height} is invalid: both sides must be in 1..={max}")]
    BadSize { width: u32, height: u32, max: u32 },
    #[error("render options: {field} = {value} is invalid ({expected})")]
    BadOption {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("multisample count {samples} is invalid: use 0 (off) or 1..={max}")]
    BadSamples { samples: u32, max: u32 },
    /// The data handed to `render` belongs to a model of another layout than the renderer's.
    #[error(
        "the MjData to render belongs to another model than the renderer's ({reason}); \
         make a renderer for that model"
    )]
    ModelMismatch { reason: String },
    #[error("camera target: the model has no body '{name}'")]
    UnknownBody { name: String },
    #[error("camera target: body id {id} is out of range (the model has {nbody} bodies)")]
    BodyOutOfRange { id: usize, nbody: usize },
    #[error("camera: {field} = {value} is invalid ({expected})")]
    BadCamera {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The interactive viewer needs a window, and there is no display to open one on.
    #[error(
        "the viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set): write a video with \
         --video FILE.mp4 instead, or run under Xvfb (xvfb-run ahc play ... --view)"
    )]
    NoDisplay,
    /// MuJoCo's interactive viewer failed to open its window or to draw.
    #[error("viewer: {reason} (X11's client libraries and Mesa are needed: {SETUP_HINT})")]
    Viewer { reason: String },
    /// MuJoCo's renderer failed while drawing or reading the pixels back.
    #[error("rendering failed: {reason}")]
    Draw { reason: String },
    /// A frame's buffer does not hold width x height x 3 bytes.
    #[error("a {width}x{height} frame needs {expected} rgb bytes, got {got}")]
    FrameBuffer {
        width: u32,
        height: u32,
        expected: usize,
        got: usize,
    },
    /// A video's frames must all have the size of its first frame.
    #[error("{path}: frame {index} is {got_w}x{got_h}, the video is {want_w}x{want_h}", path = .path.display())]
    FrameSize {
        path: PathBuf,
        index: usize,
        got_w: u32,
        got_h: u32,
        want_w: u32,
        want_h: u32,
    },
    #[error("{path}: frame rate {fps} is invalid (must be finite and in (0, 1000])", path = .path.display())]
    BadFps { path: PathBuf, fps: f64 },
    #[error(
        "{path}: unknown video format (extension must be .mp4 or .gif)",
        path = .path.display()
    )]
    UnknownFormat { path: PathBuf },
    #[error("{path}: the video has no frames", path = .path.display())]
    NoFrames { path: PathBuf },
    /// An external program (ffmpeg) is not installed.
    #[error("{tool} was not found on PATH (needed to write {path}): {SETUP_HINT}", path = .path.display())]
    ToolMissing { tool: &'static str, path: PathBuf },
    /// An external encoder failed.
    #[error("{tool} failed writing {path}: {reason}", path = .path.display())]
    Encoder {
        tool: &'static str,
        path: PathBuf,
        reason: String,
    },
    #[error(transparent)]
    Write(#[from] ahc_atomic::WriteError),
    #[error("{path}: {what}: {source}", path = .path.display())]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
}

impl RenderError {
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        what: &'static str,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, what, source }
    }
}

pub type Result<T> = std::result::Result<T, RenderError>;

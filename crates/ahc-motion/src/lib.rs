//! ahc-motion: reference motions for AMP (the paper's discriminator sees 5-frame windows
//! `t-3 .. t+1` of the 20 joint positions [rad] of reference motions, at the 50 Hz policy rate).
//!
//! - [`clip`]: [`MotionClip`] (root pose + 20 joints per frame at a fixed fps), resampling,
//!   flattened joint windows, limit clamping and validation.
//! - [`csv`]: Unitree's retargeted LAFAN1 G1 CSV (36 columns, 29 motors, 30 fps): load (29 -> 20
//!   joints) and atomic write.
//! - [`generate`]: kinematic clips in that format: a periodic walk at a few speeds
//!   ([`generate::walk`]) and supine / prone stand-ups ([`generate::standup`]); the default
//!   library and its CSV files.
//! - [`dataset`]: [`MotionDataset`], clips at the policy rate, uniform window sampling.
//! - [`plot`]: one PNG of a clip's 20 joint curves.
//! - [`limits`]: joint ranges (URDF) and the standing pose; [`quat`]: `[x, y, z, w]` quaternion
//!   helpers; [`spline`]: the monotone cubic that joins keyframes; [`error`]: [`MotionError`].

pub mod clip;
pub mod csv;
pub mod dataset;
pub mod error;
pub mod generate;
pub mod limits;
pub mod plot;
pub mod quat;
pub mod spline;

pub use clip::MotionClip;
pub use csv::{LAFAN_FPS, load_csv, load_dir, write_csv};
pub use dataset::{MotionDataset, POLICY_HZ};
pub use error::MotionError;
pub use generate::{Posture, default_library, stand_up, walk_gait, write_library};
pub use limits::{JOINT_RANGES, LIMIT_TOLERANCE};
pub use plot::plot_clip;

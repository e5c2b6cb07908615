//! Kinematic reference clips, made here because real motion capture is not available: a
//! periodic walk at a few speeds ([`walk`]) and stand-ups from lying on the back or the front
//! ([`standup`]). They are written in the retargeted LAFAN1 CSV format ([`crate::csv`]) so that
//! they and real data load the same way.
//!
//! Every clip keeps the joints inside their URDF ranges (tested) and the root quaternion unit
//! `[x, y, z, w]`. Heights are of the pelvis above flat ground [m]; the standing pose and its
//! height (0.76 m) are ahc-sim's defaults ([`crate::limits::default_pose`]).

pub mod standup;
pub mod walk;

use std::path::{Path, PathBuf};

use ahc_sim::robot::NUM_JOINTS;

use crate::clip::MotionClip;
use crate::csv::{LAFAN_FPS, write_csv};
use crate::error::MotionError;

pub use standup::{Posture, stand_up};
pub use walk::{GaitParams, walk_gait};

/// Walking speeds [m/s] of [`default_library`].
pub const LIBRARY_WALK_SPEEDS: [f64; 3] = [0.3, 0.6, 1.0];
/// Length [s] of each walking clip of [`default_library`].
pub const LIBRARY_WALK_SECONDS: f64 = 4.0;

/// One sampled instant of a generated motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Root position [m].
    pub root_pos: [f64; 3],
    /// Root orientation `[x, y, z, w]`.
    pub root_quat_xyzw: [f64; 4],
    /// Joint angles [rad], paper order.
    pub joints: [f64; NUM_JOINTS],
}

/// Samples `pose(t)` at `t = k / fps` for every `k` with `t <= duration` (to 1e-6 of a frame).
///
/// # Panics
/// When `fps` or `duration` is not finite and positive.
pub fn sample_clip(
    name: impl Into<String>,
    fps: f64,
    duration: f64,
    pose: impl Fn(f64) -> Frame,
) -> MotionClip {
    assert!(
        fps.is_finite() && fps > 0.0,
        "fps must be positive, got {fps}"
    );
    assert!(
        duration.is_finite() && duration > 0.0,
        "duration must be positive, got {duration}"
    );
    let n = (duration * fps + 1e-6).floor() as usize + 1;
    let frames: Vec<Frame> = (0..n).map(|k| pose(k as f64 / fps)).collect();
    MotionClip {
        name: name.into(),
        fps,
        root_pos: frames.iter().map(|f| f.root_pos).collect(),
        root_quat_xyzw: frames.iter().map(|f| f.root_quat_xyzw).collect(),
        joints: frames.iter().map(|f| f.joints).collect(),
    }
}

/// The generated reference library at `fps` [Hz]: walks at [`LIBRARY_WALK_SPEEDS`]
/// ([`LIBRARY_WALK_SECONDS`] each), then the supine and the prone stand-up.
pub fn default_library(fps: f64) -> Vec<MotionClip> {
    let mut clips: Vec<MotionClip> = LIBRARY_WALK_SPEEDS
        .iter()
        .map(|&v| walk_gait(v, LIBRARY_WALK_SECONDS, fps))
        .collect();
    clips.push(stand_up(Posture::Supine, fps));
    clips.push(stand_up(Posture::Prone, fps));
    clips
}

/// Writes [`default_library`] at the LAFAN1 rate (30 fps) into `dir` (created if missing), one
/// `<name>.csv` per clip (`walk_0.6mps.csv`, `standup_supine.csv`, ...). Returns the paths.
pub fn write_library(dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, MotionError> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| MotionError::io("create", dir, e))?;
    default_library(LAFAN_FPS)
        .iter()
        .map(|clip| {
            let path = dir.join(format!("{}.csv", clip.name));
            write_csv(clip, &path).map(|()| path)
        })
        .collect()
}

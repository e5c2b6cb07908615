//! [`MotionClip`]: one kinematic reference motion sampled at a fixed rate.
//!
//! Frame `i` is at time `i / fps` [s]; the duration is `(len - 1) / fps` [s] (first to last
//! frame). Per frame: root position [m] (world), root orientation as a unit quaternion
//! `[x, y, z, w]` (scalar last, body -> world) and the 20 joint angles [rad] in paper order.
//!
//! A window of `len` frames starting at frame `s` is the flat `f32` vector
//! `[q(s)[0..20], q(s+1)[0..20], ..., q(s+len-1)[0..20]]` (`len * 20` values, frame-major). The
//! AMP discriminator's window `(t-3, ..., t+1)` is the 5-frame window starting at `s = t - 3`.

use ahc_sim::robot::{JOINTS, NUM_JOINTS};
use serde::{Deserialize, Serialize};

use crate::error::MotionError;
use crate::limits::{LIMIT_TOLERANCE, range};
use crate::quat;

/// How far a root quaternion's norm may be from 1 before [`MotionClip::validate`] rejects it.
pub const QUAT_NORM_TOLERANCE: f64 = 1e-3;

/// One reference motion at a fixed frame rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionClip {
    /// Name, e.g. the file stem (`walk_0.6mps`).
    pub name: String,
    /// Frame rate [Hz].
    pub fps: f64,
    /// Root (pelvis) position per frame [m], world frame.
    pub root_pos: Vec<[f64; 3]>,
    /// Root orientation per frame, unit quaternion `[x, y, z, w]`.
    pub root_quat_xyzw: Vec<[f64; 4]>,
    /// Joint angles per frame [rad], paper order.
    pub joints: Vec<[f64; NUM_JOINTS]>,
}

/// What [`MotionClip::clamp_to_limits`] changed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clamped {
    /// Joint values moved into their range.
    pub values: usize,
    /// The largest move [rad].
    pub worst: f64,
    /// Frame and joint (paper order) of the largest move.
    pub worst_at: Option<(usize, usize)>,
}

impl MotionClip {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when the clip has no frame.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Time from the first to the last frame [s]; 0 for fewer than two frames.
    pub fn duration(&self) -> f64 {
        self.len().saturating_sub(1) as f64 / self.fps
    }

    /// Frame position `t * fps` split into a frame index and a fraction in [0, 1); `t` is
    /// clamped to `[0, duration]`. The last frame is returned with fraction 0.
    fn locate(&self, t: f64) -> (usize, f64) {
        let last = self.len().saturating_sub(1);
        let x = (t * self.fps).clamp(0.0, last as f64);
        let i = (x.floor() as usize).min(last);
        if i >= last {
            (last, 0.0)
        } else {
            (i, x - i as f64)
        }
    }

    /// Joint angles [rad] at time `t` [s], linearly interpolated (clamped to the clip).
    ///
    /// # Panics
    /// On an empty clip.
    pub fn joints_at(&self, t: f64) -> [f64; NUM_JOINTS] {
        let (i, u) = self.locate(t);
        if u == 0.0 {
            return self.joints[i];
        }
        let (a, b) = (&self.joints[i], &self.joints[i + 1]);
        std::array::from_fn(|j| a[j] + (b[j] - a[j]) * u)
    }

    /// Root position [m] at time `t` [s], linearly interpolated.
    ///
    /// # Panics
    /// On an empty clip.
    pub fn root_pos_at(&self, t: f64) -> [f64; 3] {
        let (i, u) = self.locate(t);
        if u == 0.0 {
            return self.root_pos[i];
        }
        let (a, b) = (&self.root_pos[i], &self.root_pos[i + 1]);
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u)
    }

    /// Root orientation at time `t` [s], spherically interpolated.
    ///
    /// # Panics
    /// On an empty clip.
    pub fn root_quat_at(&self, t: f64) -> [f64; 4] {
        let (i, u) = self.locate(t);
        if u == 0.0 {
            return self.root_quat_xyzw[i];
        }
        quat::slerp(&self.root_quat_xyzw[i], &self.root_quat_xyzw[i + 1], u)
    }

    /// The frame interval `[i, i + 1]` whose slope is the velocity at `t` [s]: the one
    /// holding `t` (clamped to the clip), the last one at the clip's end; None for a clip of
    /// fewer than two frames.
    fn slope_interval(&self, t: f64) -> Option<usize> {
        let last = self.len().checked_sub(1).filter(|l| *l > 0)?;
        Some(self.locate(t).0.min(last - 1))
    }

    /// Joint velocities [rad/s] at time `t` [s]: the derivative of
    /// [`MotionClip::joints_at`], the slope of the frame interval holding `t` (the last
    /// interval at the clip's end; zero for a clip of one frame).
    pub fn joint_vel_at(&self, t: f64) -> [f64; NUM_JOINTS] {
        let Some(i) = self.slope_interval(t) else {
            return [0.0; NUM_JOINTS];
        };
        let (a, b) = (&self.joints[i], &self.joints[i + 1]);
        std::array::from_fn(|j| (b[j] - a[j]) * self.fps)
    }

    /// Root linear velocity [m/s] in the clip's world frame at time `t` [s]: the derivative
    /// of [`MotionClip::root_pos_at`], as [`MotionClip::joint_vel_at`].
    pub fn root_lin_vel_at(&self, t: f64) -> [f64; 3] {
        let Some(i) = self.slope_interval(t) else {
            return [0.0; 3];
        };
        let (a, b) = (&self.root_pos[i], &self.root_pos[i + 1]);
        std::array::from_fn(|k| (b[k] - a[k]) * self.fps)
    }

    /// Root angular velocity [rad/s] in the root's own frame at time `t` [s] (MuJoCo's
    /// free-joint convention): the rotation from frame `i` to `i + 1` of the interval holding
    /// `t`, `conj(q_i) * q_(i+1)`, as its axis times its angle times `fps`.
    pub fn root_ang_vel_at(&self, t: f64) -> [f64; 3] {
        let Some(i) = self.slope_interval(t) else {
            return [0.0; 3];
        };
        let a = &self.root_quat_xyzw[i];
        let conj = [-a[0], -a[1], -a[2], a[3]];
        let mut d = quat::mul(&conj, &self.root_quat_xyzw[i + 1]);
        if d[3] < 0.0 {
            d = d.map(|c| -c);
        }
        let s = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if s < 1e-12 {
            return [0.0; 3];
        }
        let rate = 2.0 * s.atan2(d[3]) * self.fps / s;
        [d[0] * rate, d[1] * rate, d[2] * rate]
    }

    /// The clip at `target_fps` [Hz]: frames at `k / target_fps` for every `k` with
    /// `k / target_fps <= duration` (up to 1e-6 of a frame), joints and root position linearly
    /// interpolated, orientation slerped. The duration is kept when `duration * target_fps` is
    /// an integer (e.g. 1 s at 30 -> 50 fps), otherwise it shrinks by less than one target frame.
    ///
    /// # Panics
    /// When `target_fps` is not finite and positive.
    pub fn resample(&self, target_fps: f64) -> MotionClip {
        assert!(
            target_fps.is_finite() && target_fps > 0.0,
            "resample: target fps must be finite and positive, got {target_fps}"
        );
        let n = if self.is_empty() {
            0
        } else {
            (self.duration() * target_fps + 1e-6).floor() as usize + 1
        };
        let times = (0..n).map(|k| k as f64 / target_fps);
        MotionClip {
            name: self.name.clone(),
            fps: target_fps,
            root_pos: times.clone().map(|t| self.root_pos_at(t)).collect(),
            root_quat_xyzw: times.clone().map(|t| self.root_quat_at(t)).collect(),
            joints: times.map(|t| self.joints_at(t)).collect(),
        }
    }

    /// Number of windows of `len` frames (valid starts `0..=self.len() - len`).
    pub fn num_windows(&self, len: usize) -> usize {
        if len == 0 {
            0
        } else {
            (self.len() + 1).saturating_sub(len)
        }
    }

    /// Appends the window of `len` frames starting at frame `start` to `out` (`len * 20`
    /// values, frame-major, see the module doc). Returns false, appending nothing, when the
    /// window does not fit.
    pub fn extend_window(&self, start: usize, len: usize, out: &mut Vec<f32>) -> bool {
        if len == 0 || start + len > self.len() {
            return false;
        }
        for frame in &self.joints[start..start + len] {
            out.extend(frame.iter().map(|&q| q as f32));
        }
        true
    }

    /// The window of `len` frames starting at frame `start`, or `None` when it does not fit.
    pub fn window_at(&self, start: usize, len: usize) -> Option<Vec<f32>> {
        let mut out = Vec::with_capacity(len * NUM_JOINTS);
        self.extend_window(start, len, &mut out).then_some(out)
    }

    /// Every window of `len` frames, in order of their start frame.
    pub fn windows(&self, len: usize) -> impl Iterator<Item = Vec<f32>> + '_ {
        (0..self.num_windows(len)).filter_map(move |s| self.window_at(s, len))
    }

    /// Clamps every joint angle into its URDF range; says how many values moved and the
    /// largest move (real retargeted data leaves the ranges by a little).
    pub fn clamp_to_limits(&mut self) -> Clamped {
        let mut out = Clamped::default();
        for (f, frame) in self.joints.iter_mut().enumerate() {
            for (j, q) in frame.iter_mut().enumerate() {
                let (lo, hi) = range(j);
                let c = q.clamp(lo, hi);
                let moved = (c - *q).abs();
                if moved > 0.0 {
                    out.values += 1;
                    if moved > out.worst {
                        out.worst = moved;
                        out.worst_at = Some((f, j));
                    }
                }
                *q = c;
            }
        }
        out
    }

    /// Errors unless the root positions, root quaternions and joint frames are equally many.
    pub fn check_frame_counts(&self) -> Result<(), MotionError> {
        let n = self.len();
        if self.root_pos.len() == n && self.root_quat_xyzw.len() == n {
            return Ok(());
        }
        Err(MotionError::InvalidClip {
            clip: self.name.clone(),
            reason: format!(
                "{} joint frames, {} root positions, {} root quaternions",
                n,
                self.root_pos.len(),
                self.root_quat_xyzw.len()
            ),
        })
    }

    /// Checks the clip: positive finite fps, equal frame counts, finite values, unit root
    /// quaternions (to [`QUAT_NORM_TOLERANCE`]) and joints within their ranges plus
    /// [`LIMIT_TOLERANCE`]. The error names the frame and the field.
    pub fn validate(&self) -> Result<(), MotionError> {
        let name = self.name.as_str();
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(MotionError::InvalidClip {
                clip: name.to_string(),
                reason: format!("fps {} is not a positive frame rate", self.fps),
            });
        }
        self.check_frame_counts()?;
        let n = self.len();
        for f in 0..n {
            if let Some(k) = self.root_pos[f].iter().position(|v| !v.is_finite()) {
                let v = self.root_pos[f][k];
                return Err(MotionError::invalid(name, f, ROOT_POS[k], not_finite(v)));
            }
            let q = &self.root_quat_xyzw[f];
            if let Some(k) = q.iter().position(|v| !v.is_finite()) {
                return Err(MotionError::invalid(
                    name,
                    f,
                    ROOT_QUAT[k],
                    not_finite(q[k]),
                ));
            }
            let norm = quat::norm(q);
            if (norm - 1.0).abs() > QUAT_NORM_TOLERANCE {
                return Err(MotionError::invalid(
                    name,
                    f,
                    "root quaternion (columns 4-7)",
                    format!("norm {norm} is not 1"),
                ));
            }
            for (j, &v) in self.joints[f].iter().enumerate() {
                let field = joint_field(j);
                if !v.is_finite() {
                    return Err(MotionError::invalid(name, f, field, not_finite(v)));
                }
                let (lo, hi) = range(j);
                if v < lo - LIMIT_TOLERANCE || v > hi + LIMIT_TOLERANCE {
                    return Err(MotionError::invalid(
                        name,
                        f,
                        field,
                        format!(
                            "{v:.4} rad is outside [{lo}, {hi}] (+- {LIMIT_TOLERANCE} tolerance)"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

const ROOT_POS: [&str; 3] = [
    "root x (column 1)",
    "root y (column 2)",
    "root z (column 3)",
];
const ROOT_QUAT: [&str; 4] = [
    "root quaternion x (column 4)",
    "root quaternion y (column 5)",
    "root quaternion z (column 6)",
    "root quaternion w (column 7)",
];

fn not_finite(v: f64) -> String {
    format!("{v} is not finite")
}

/// Joint name and its CSV column (1-based) in the 36-column format.
fn joint_field(j: usize) -> String {
    format!(
        "{} (column {})",
        JOINTS[j].name,
        crate::csv::FIRST_JOINT_COLUMN + JOINTS[j].motor_index
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clip whose joint `j` at frame `f` is `0.01 * f + 0.001 * j` (all within range).
    fn ramp_clip(frames: usize, fps: f64) -> MotionClip {
        MotionClip {
            name: "ramp".into(),
            fps,
            root_pos: (0..frames).map(|f| [f as f64, 0.0, 0.7]).collect(),
            root_quat_xyzw: vec![quat::IDENTITY; frames],
            joints: (0..frames)
                .map(|f| std::array::from_fn(|j| 0.01 * f as f64 + 0.001 * j as f64))
                .collect(),
        }
    }

    /// The velocities are the slopes of the interpolation: a joint ramp of 0.01 rad per frame
    /// at 50 fps is 0.5 rad/s, a root moving 1 m per frame 50 m/s, a root turning about its own
    /// pitched-over x axis at 0.02 rad per frame 1 rad/s about x in the root's frame (whatever
    /// the root's heading), and a one-frame clip is at rest.
    #[test]
    fn velocities_are_the_slopes_of_the_interpolation() {
        let mut clip = ramp_clip(10, 50.0);
        let heading = quat::from_axis_angle([0.0, 0.0, 1.0], 0.7);
        clip.root_quat_xyzw = (0..10)
            .map(|f| {
                quat::mul(
                    &heading,
                    &quat::from_axis_angle([1.0, 0.0, 0.0], 0.02 * f as f64),
                )
            })
            .collect();
        for t in [0.0, 0.031, 0.1, clip.duration(), 5.0] {
            let qd = clip.joint_vel_at(t);
            assert!(qd.iter().all(|v| (v - 0.5).abs() < 1e-9), "{qd:?} at {t}");
            let v = clip.root_lin_vel_at(t);
            assert!(
                (v[0] - 50.0).abs() < 1e-9 && v[1] == 0.0 && v[2] == 0.0,
                "{v:?}"
            );
            let w = clip.root_ang_vel_at(t);
            assert!((w[0] - 1.0).abs() < 1e-9, "{w:?} at {t}");
            assert!(w[1].abs() < 1e-9 && w[2].abs() < 1e-9, "{w:?} at {t}");
        }
        // Against a central difference of the positions inside an interval.
        let (t, h) = (0.05, 1e-6);
        let (a, b) = (clip.joints_at(t - h), clip.joints_at(t + h));
        assert!(((b[3] - a[3]) / (2.0 * h) - clip.joint_vel_at(t)[3]).abs() < 1e-6);
        let one = ramp_clip(1, 50.0);
        assert_eq!(one.joint_vel_at(0.0), [0.0; NUM_JOINTS]);
        assert_eq!(one.root_lin_vel_at(0.0), [0.0; 3]);
        assert_eq!(one.root_ang_vel_at(0.0), [0.0; 3]);
    }

    #[test]
    fn windows_are_consecutive_frames_flattened() {
        let clip = ramp_clip(10, 50.0);
        let w = clip.window_at(3, 5).unwrap();
        assert_eq!(w.len(), 100);
        for k in 0..5 {
            for j in 0..NUM_JOINTS {
                assert_eq!(w[k * NUM_JOINTS + j], clip.joints[3 + k][j] as f32);
            }
        }
        assert_eq!(clip.num_windows(5), 6);
        assert_eq!(clip.windows(5).count(), 6);
        assert_eq!(
            clip.windows(5).last().unwrap(),
            clip.window_at(5, 5).unwrap()
        );
        assert!(clip.window_at(6, 5).is_none());
        assert!(clip.window_at(0, 0).is_none());
        assert_eq!(ramp_clip(3, 50.0).num_windows(5), 0);
    }

    #[test]
    fn validate_names_frame_and_joint() {
        let mut clip = ramp_clip(4, 30.0);
        clip.validate().unwrap();
        clip.joints[2][3] = 3.5; // left knee, upper limit 2.8798
        let e = clip.validate().unwrap_err().to_string();
        assert!(e.contains("frame 2 (row 3)"), "{e}");
        assert!(e.contains("left_knee_joint (column 11)"), "{e}");
        let c = clip.clamp_to_limits();
        assert_eq!(clip.joints[2][3], 2.8798);
        assert_eq!((c.values, c.worst_at), (1, Some((2, 3))));
        assert!((c.worst - (3.5 - 2.8798)).abs() < 1e-12);
        clip.validate().unwrap();
        clip.root_quat_xyzw[1] = [0.0, 0.0, 0.0, 2.0];
        assert!(clip.validate().unwrap_err().to_string().contains("norm 2"));
        clip.root_quat_xyzw[1] = quat::IDENTITY;
        clip.root_pos[0][2] = f64::NAN;
        let e = clip.validate().unwrap_err().to_string();
        assert!(e.contains("frame 0") && e.contains("root z"), "{e}");
    }

    #[test]
    fn interpolation_at_a_time_between_frames() {
        let clip = ramp_clip(3, 10.0);
        let q = clip.joints_at(0.15);
        assert!((q[0] - 0.015).abs() < 1e-12);
        assert_eq!(clip.joints_at(-1.0), clip.joints[0]);
        assert_eq!(clip.joints_at(9.0), clip.joints[2]);
        assert!((clip.root_pos_at(0.05)[0] - 0.5).abs() < 1e-12);
    }
}

//! Kinematic stand-ups from lying on the back ([`Posture::Supine`]) or the front
//! ([`Posture::Prone`]) to the ahc standing pose: 3.4 s (supine) and 4.0 s (prone) long.
//!
//! A few keyframes (time [s], pelvis pitch [rad], root x and z [m], a left/right mirrored joint
//! pose [rad]) are joined by monotone cubics ([`crate::spline`]): smooth, at rest at both ends,
//! and inside the joint ranges because every keyframe is. The pelvis only pitches (positive
//! pitch tips the chest down; HoST's supine start `(0, -1, 0, 1)` is pitch -90 deg, its prone
//! start `(0, 1, 0, 1)` +90 deg). While a foot is planted its sole stays flat:
//! `pitch + hip pitch + knee + ankle pitch = 0` (all pitch axes are parallel).
//!
//! - supine: lying flat -> knees bent, feet planted, hands reaching for the floor -> sitting up
//!   on the hands behind the back -> squat over the feet -> stand;
//! - prone: lying face down -> hands under the shoulders -> arms push the chest up -> knees
//!   drawn under the hips (all fours) -> squat -> stand.
//!
//! The last keyframe is exactly [`crate::limits::default_pose`] at 0.76 m, held for 0.3 s.

use std::f64::consts::FRAC_PI_2;

use ahc_sim::robot::{NUM_JOINTS, joint_index};
use serde::{Deserialize, Serialize};

use super::{Frame, sample_clip};
use crate::clip::MotionClip;
use crate::limits::{default_pose, standing_height};
use crate::quat;
use crate::spline::MonotoneCubic;

/// Root height [m] of the pelvis lying on the floor.
pub const LYING_HEIGHT: f64 = 0.12;
/// How long [s] the first and the last pose are held.
const HOLD_START: f64 = 0.2;
const HOLD_END: f64 = 0.3;

/// Where a stand-up starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Posture {
    /// Lying on the back, chest up.
    Supine,
    /// Lying on the front, face down.
    Prone,
}

impl Posture {
    /// Lower-case name used in clip names (`standup_supine`).
    pub fn name(self) -> &'static str {
        match self {
            Posture::Supine => "supine",
            Posture::Prone => "prone",
        }
    }
}

/// A symmetric pose [rad]; rolls are abductions (applied + on the left, - on the right).
#[derive(Clone, Copy, Debug)]
struct Pose {
    hip_pitch: f64,
    hip_roll: f64,
    knee: f64,
    ankle_pitch: f64,
    shoulder_pitch: f64,
    shoulder_roll: f64,
    elbow: f64,
}

impl Pose {
    /// A pose whose ankle keeps the sole flat on the floor under a pelvis at `pitch`.
    fn planted(pitch: f64, hip_pitch: f64, knee: f64, arms: [f64; 3]) -> Self {
        Self {
            hip_pitch,
            hip_roll: 0.0,
            knee,
            ankle_pitch: -(pitch + hip_pitch + knee),
            shoulder_pitch: arms[0],
            shoulder_roll: arms[1],
            elbow: arms[2],
        }
    }

    fn joints(&self) -> [f64; NUM_JOINTS] {
        let mut q = [0.0; NUM_JOINTS];
        for (side, sign) in [("left", 1.0), ("right", -1.0)] {
            let mut set = |joint: &str, v: f64| {
                q[joint_index(&format!("{side}_{joint}_joint")).unwrap()] = v;
            };
            set("hip_pitch", self.hip_pitch);
            set("hip_roll", sign * self.hip_roll);
            set("knee", self.knee);
            set("ankle_pitch", self.ankle_pitch);
            set("shoulder_pitch", self.shoulder_pitch);
            set("shoulder_roll", sign * self.shoulder_roll);
            set("elbow", self.elbow);
        }
        q
    }
}

/// One keyframe: time [s], pelvis pitch [rad], root x, z [m], joints [rad].
struct Key {
    t: f64,
    pitch: f64,
    x: f64,
    z: f64,
    q: [f64; NUM_JOINTS],
}

fn key(t: f64, pitch: f64, x: f64, z: f64, pose: Pose) -> Key {
    Key {
        t,
        pitch,
        x,
        z,
        q: pose.joints(),
    }
}

/// Lying with straight legs, arms along the body; `ankle` points the toes (prone: into the floor).
fn lying(ankle: f64) -> Pose {
    Pose {
        hip_pitch: 0.0,
        hip_roll: 0.05,
        knee: 0.05,
        ankle_pitch: ankle,
        shoulder_pitch: 0.0,
        shoulder_roll: 0.15,
        elbow: 0.3,
    }
}

/// Keyframes from lying to standing, before the final holds are added.
fn keys(posture: Posture) -> Vec<Key> {
    match posture {
        Posture::Supine => {
            let p = -FRAC_PI_2;
            vec![
                key(0.0, p, 0.0, LYING_HEIGHT, lying(0.0)),
                // Knees up, feet flat near the hips; hands reach for the floor at the sides.
                key(
                    0.8,
                    p,
                    0.0,
                    LYING_HEIGHT,
                    Pose::planted(p, -1.05, 2.3, [0.6, 0.35, 0.9]),
                ),
                // Sitting up on the hands behind the back (arm points down and back).
                key(
                    1.4,
                    -0.75,
                    0.02,
                    0.15,
                    Pose::planted(-0.75, -1.87, 2.3, [1.3, 0.3, 0.2]),
                ),
                // Weight over the feet in a deep squat, arms forward for balance.
                key(
                    2.1,
                    0.45,
                    0.13,
                    0.38,
                    Pose::planted(0.45, -2.05, 2.25, [-0.5, 0.2, 0.5]),
                ),
            ]
        }
        Posture::Prone => {
            let p = FRAC_PI_2;
            vec![
                key(0.0, p, 0.0, LYING_HEIGHT, lying(0.3)),
                // Hands under the shoulders, elbows bent (arm pitch -p points it at the floor).
                key(
                    0.8,
                    p,
                    0.0,
                    LYING_HEIGHT,
                    Pose {
                        shoulder_pitch: -1.3,
                        shoulder_roll: 0.35,
                        elbow: 1.4,
                        knee: 0.1,
                        ..lying(0.3)
                    },
                ),
                // Arms straight, chest up; the legs stay on the floor (hips extended).
                key(
                    1.4,
                    1.15,
                    0.0,
                    0.25,
                    Pose {
                        hip_pitch: p - 1.15,
                        shoulder_pitch: -1.15,
                        shoulder_roll: 0.3,
                        elbow: 0.15,
                        knee: 0.1,
                        ..lying(0.3)
                    },
                ),
                // All fours: thighs vertical, shins on the floor, hands under the shoulders.
                key(
                    2.0,
                    1.3,
                    -0.2,
                    0.38,
                    Pose {
                        hip_pitch: -1.3,
                        hip_roll: 0.0,
                        knee: FRAC_PI_2,
                        ankle_pitch: 0.5,
                        shoulder_pitch: -1.3,
                        shoulder_roll: 0.25,
                        elbow: 0.1,
                    },
                ),
                // Feet planted under the hips in a deep squat.
                key(
                    2.7,
                    0.5,
                    -0.3,
                    0.38,
                    Pose::planted(0.5, -2.05, 2.25, [-0.6, 0.2, 0.5]),
                ),
            ]
        }
    }
}

/// Time [s] from the last keyframe before standing to standing.
const RISE_SECONDS: f64 = 0.8;
/// Root x [m] gained from the squat to standing (the pelvis moves over the feet).
const RISE_FORWARD: f64 = 0.12;

/// The full keyframe list: the start held, the posture's keys, standing, standing held.
fn all_keys(posture: Posture) -> Vec<Key> {
    let mut keys = keys(posture);
    let first = &keys[0];
    let held = Key {
        t: HOLD_START,
        pitch: first.pitch,
        x: first.x,
        z: first.z,
        q: first.q,
    };
    for k in &mut keys[1..] {
        k.t += HOLD_START;
    }
    keys.insert(1, held);
    let last = keys.last().unwrap();
    let t_stand = last.t + RISE_SECONDS;
    let x_stand = last.x + RISE_FORWARD;
    for t in [t_stand, t_stand + HOLD_END] {
        keys.push(Key {
            t,
            pitch: 0.0,
            x: x_stand,
            z: standing_height(),
            q: default_pose(),
        });
    }
    keys
}

/// A stand-up from `from` to the standing pose at `fps` [Hz], named `standup_<posture>`.
///
/// # Panics
/// When `fps` is not finite and positive.
pub fn stand_up(from: Posture, fps: f64) -> MotionClip {
    let keys = all_keys(from);
    let times: Vec<f64> = keys.iter().map(|k| k.t).collect();
    let curve = |value: &dyn Fn(&Key) -> f64| {
        MonotoneCubic::new(times.clone(), keys.iter().map(value).collect())
    };
    let pitch = curve(&|k| k.pitch);
    let x = curve(&|k| k.x);
    let z = curve(&|k| k.z);
    let joints: Vec<MonotoneCubic> = (0..NUM_JOINTS).map(|j| curve(&|k| k.q[j])).collect();
    let duration = *times.last().unwrap();
    sample_clip(format!("standup_{}", from.name()), fps, duration, |t| {
        Frame {
            root_pos: [x.eval(t), 0.0, z.eval(t)],
            root_quat_xyzw: quat::from_pitch(pitch.eval(t)),
            joints: std::array::from_fn(|j| joints[j].eval(t)),
        }
    })
}

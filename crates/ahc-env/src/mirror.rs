//! The G1's left-right mirror (reflection in the base's x-z plane) of every observation and of
//! the action, for symmetry augmentation (`ppo.symmetry`; Mittal et al. 2024, "Symmetry
//! considerations for learning task symmetric robot policies").
//!
//! Each map is a list of `(source, sign)` pairs, one per entry of the mirrored row:
//! `mirrored[i] = sign_i * row[source_i]`. Every map is its own inverse.
//!
//! # What a reflection does (base frame: x forward, y left, z up)
//! - a vector (gravity, linear velocity, CoM shift): y changes sign;
//! - an angular velocity (a pseudovector): x and z change sign, y stays;
//! - the command (vx, vy, yaw rate): vy and the yaw rate change sign;
//! - a joint: it trades places with its partner on the other side (`left_*` <-> `right_*`);
//!   rolls and yaws change sign, pitches, knees and elbows do not (the G1's joint axes and
//!   limits are mirror images: left hip roll [-0.52, 2.97] rad, right [-2.97, 0.52]). The
//!   default pose is mirror-symmetric (shoulder rolls +-0.2), so `q - q_default` mirrors as `q`
//!   does; the action (an offset from the default pose, or from the current position, times a
//!   scale that depends only on side-symmetric measures of the posture) mirrors as a joint;
//! - per-joint gains swap with their partners; left and right foot contacts swap.

use crate::obs::{PRIVILEGED_DIM, PROPRIO_DIM};
use ahc_sim::{JOINTS, NUM_JOINTS};

/// One mirrored entry: the source index in the row and its sign.
pub type MirrorEntry = (usize, f32);

/// Joint `i`'s partner on the other side (paper order) and the sign of its mirror image.
pub fn joint_partner(i: usize) -> MirrorEntry {
    let name = JOINTS[i].name;
    let other = if let Some(rest) = name.strip_prefix("left_") {
        format!("right_{rest}")
    } else if let Some(rest) = name.strip_prefix("right_") {
        format!("left_{rest}")
    } else {
        name.to_string()
    };
    let j = ahc_sim::robot::joint_index(&other)
        .unwrap_or_else(|| panic!("joint {name} has no partner {other}"));
    let sign = if name.contains("_roll_") || name.contains("_yaw_") {
        -1.0
    } else {
        1.0
    };
    (j, sign)
}

/// The mirror of the action `[20]` (and of any per-joint row of positions or velocities).
pub fn action_mirror() -> Vec<MirrorEntry> {
    (0..NUM_JOINTS).map(joint_partner).collect()
}

/// The mirror of the proprioception `[69]` (`obs.rs`'s layout).
pub fn proprio_mirror() -> Vec<MirrorEntry> {
    let mut m = vec![
        (0, -1.0), // angular velocity x
        (1, 1.0),
        (2, -1.0), // z
        (3, 1.0),  // gravity x
        (4, -1.0), // y
        (5, 1.0),
        (6, 1.0),  // command vx
        (7, -1.0), // vy
        (8, -1.0), // yaw rate
    ];
    for at in [9, 29, 49] {
        m.extend(action_mirror().into_iter().map(|(j, s)| (at + j, s)));
    }
    debug_assert_eq!(m.len(), PROPRIO_DIM);
    m
}

/// The mirror of the privileged observation `[51]` (`obs.rs`'s layout).
pub fn privileged_mirror() -> Vec<MirrorEntry> {
    let gains = |at: usize| (0..NUM_JOINTS).map(move |i| (at + joint_partner(i).0, 1.0));
    let mut m = vec![(0, 1.0)]; // friction
    m.extend(gains(1)); // Kp scales
    m.extend(gains(21)); // Kd scales
    m.push((41, 1.0)); // payload
    m.extend([(42, 1.0), (43, -1.0), (44, 1.0)]); // CoM shift
    m.extend([(45, 1.0), (46, -1.0), (47, 1.0)]); // base linear velocity
    m.push((48, 1.0)); // base height
    m.extend([(50, 1.0), (49, 1.0)]); // foot contacts, left <-> right
    debug_assert_eq!(m.len(), PRIVILEGED_DIM);
    m
}

/// `blocks` proprioceptions one after the other (a history, oldest first, then the current
/// one) followed by `privileged` entries when true: the rows of a teacher's actor
/// (`blocks = H + 1`) and critic (`blocks = 1`).
pub fn rows_mirror(blocks: usize, privileged: bool) -> Vec<MirrorEntry> {
    let mut m = Vec::new();
    for b in 0..blocks {
        let at = b * PROPRIO_DIM;
        m.extend(proprio_mirror().into_iter().map(|(j, s)| (at + j, s)));
    }
    if privileged {
        let at = blocks * PROPRIO_DIM;
        m.extend(privileged_mirror().into_iter().map(|(j, s)| (at + j, s)));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(m: &[MirrorEntry], row: &[f32]) -> Vec<f32> {
        m.iter().map(|&(j, s)| s * row[j]).collect()
    }

    #[test]
    fn every_map_is_a_signed_permutation_and_its_own_inverse() {
        for m in [
            action_mirror(),
            proprio_mirror(),
            privileged_mirror(),
            rows_mirror(11, true),
        ] {
            let mut seen = vec![false; m.len()];
            for &(j, s) in &m {
                assert!(!seen[j], "source {j} used twice");
                seen[j] = true;
                assert!(s == 1.0 || s == -1.0);
            }
            let row: Vec<f32> = (0..m.len()).map(|i| i as f32 + 1.0).collect();
            assert_eq!(apply(&m, &apply(&m, &row)), row);
        }
    }

    #[test]
    fn partners_and_signs_by_name() {
        let idx = |n: &str| ahc_sim::robot::joint_index(n).unwrap();
        let l_roll = idx("left_hip_roll_joint");
        assert_eq!(joint_partner(l_roll), (idx("right_hip_roll_joint"), -1.0));
        let r_knee = idx("right_knee_joint");
        assert_eq!(joint_partner(r_knee), (idx("left_knee_joint"), 1.0));
        let l_sy = idx("left_shoulder_yaw_joint");
        assert_eq!(joint_partner(l_sy), (idx("right_shoulder_yaw_joint"), -1.0));
        let l_ap = idx("left_ankle_pitch_joint");
        assert_eq!(joint_partner(l_ap), (idx("right_ankle_pitch_joint"), 1.0));
    }
}

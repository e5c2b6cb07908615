//! Resampling 30 -> 50 fps: duration and endpoints kept, values linearly interpolated.

use ahc_motion::{MotionClip, quat};
use ahc_sim::robot::NUM_JOINTS;

/// 1 s at 30 fps (31 frames): the left knee alternates 0, 1, 0, ...; root x = 0.1 per frame;
/// the pelvis pitch alternates 0, 0.2.
fn zigzag() -> MotionClip {
    let frames = 31;
    MotionClip {
        name: "zigzag".into(),
        fps: 30.0,
        root_pos: (0..frames).map(|f| [0.1 * f as f64, 0.0, 0.7]).collect(),
        root_quat_xyzw: (0..frames)
            .map(|f| quat::from_pitch(0.2 * (f % 2) as f64))
            .collect(),
        joints: (0..frames)
            .map(|f| {
                let mut q = [0.0; NUM_JOINTS];
                q[3] = (f % 2) as f64;
                q[15] = 0.5 + 0.01 * f as f64;
                q
            })
            .collect(),
    }
}

#[test]
fn thirty_to_fifty_fps_keeps_duration_and_endpoints() {
    let clip = zigzag();
    let out = clip.resample(50.0);
    assert_eq!(out.fps, 50.0);
    assert_eq!(out.len(), 51);
    assert!((out.duration() - clip.duration()).abs() < 1e-12);
    assert!((out.duration() - 1.0).abs() < 1e-12);
    assert_eq!(out.joints[0], clip.joints[0]);
    for j in 0..NUM_JOINTS {
        assert!(
            (out.joints[50][j] - clip.joints[30][j]).abs() < 1e-9,
            "joint {j}"
        );
    }
    assert!((out.root_pos[50][0] - 3.0).abs() < 1e-9);
    assert!(quat::dot(&out.root_quat_xyzw[50], &clip.root_quat_xyzw[30]) > 1.0 - 1e-12);
}

#[test]
fn values_between_frames_are_linear() {
    let out = zigzag().resample(50.0);
    // Frame 1 is at 0.02 s = 0.6 of the way from source frame 0 (knee 0) to frame 1 (knee 1).
    assert!((out.joints[1][3] - 0.6).abs() < 1e-12);
    // Frame 2 is at 0.04 s = source 1.2: 0.2 of the way from 1 back to 0.
    assert!((out.joints[2][3] - 0.8).abs() < 1e-12);
    // Frame 5 is at 0.1 s = source frame 3 exactly.
    assert!((out.joints[5][3] - 1.0).abs() < 1e-12);
    assert!((out.joints[1][15] - 0.506).abs() < 1e-12);
    assert!((out.root_pos[1][0] - 0.06).abs() < 1e-12);
    // Orientation: 0.6 of the way from pitch 0 to pitch 0.2.
    let q = out.root_quat_xyzw[1];
    assert!(
        quat::dot(&q, &quat::from_pitch(0.12)) > 1.0 - 1e-12,
        "{q:?}"
    );
}

#[test]
fn downsampling_and_non_integer_durations() {
    let clip = zigzag();
    let slow = clip.resample(10.0);
    assert_eq!(slow.len(), 11);
    assert_eq!(slow.joints[1][3], clip.joints[3][3]);
    // 1 s at 7.5 Hz: frames at k / 7.5 s up to 1 s, i.e. 8 of them (the last at 0.933 s).
    let odd = clip.resample(7.5);
    assert_eq!(odd.len(), 8);
    assert!(odd.duration() < clip.duration() && odd.duration() > clip.duration() - 1.0 / 7.5);
}

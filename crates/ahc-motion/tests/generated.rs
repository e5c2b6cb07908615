//! The generated reference clips: inside the joint ranges, starting and ending where stated,
//! a periodic walk with alternating legs, and the library files.

use ahc_motion::generate::{GaitParams, LIBRARY_WALK_SPEEDS};
use ahc_motion::limits::{default_pose, range, standing_height};
use ahc_motion::{
    MotionClip, Posture, default_library, load_dir, quat, stand_up, walk_gait, write_library,
};
use ahc_sim::robot::{JOINTS, NUM_JOINTS, joint_index};

fn idx(name: &str) -> usize {
    joint_index(name).unwrap()
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

fn series(clip: &MotionClip, joint: usize) -> Vec<f64> {
    clip.joints.iter().map(|q| q[joint]).collect()
}

#[test]
fn every_library_clip_stays_inside_the_joint_ranges() {
    for fps in [30.0, 50.0] {
        let library = default_library(fps);
        assert_eq!(library.len(), 5);
        for clip in &library {
            clip.validate().unwrap();
            for (f, q) in clip.joints.iter().enumerate() {
                for j in 0..NUM_JOINTS {
                    let (lo, hi) = range(j);
                    assert!(
                        (lo..=hi).contains(&q[j]),
                        "{} frame {f}: {} = {} outside [{lo}, {hi}]",
                        clip.name,
                        JOINTS[j].name,
                        q[j]
                    );
                }
            }
            for q in &clip.root_quat_xyzw {
                assert!((quat::norm(q) - 1.0).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn stand_ups_start_lying_and_end_in_the_default_pose() {
    for posture in [Posture::Supine, Posture::Prone] {
        let clip = stand_up(posture, 50.0);
        let name = &clip.name;
        assert_eq!(*name, format!("standup_{}", posture.name()));
        assert!(
            (2.0..=4.0).contains(&clip.duration()),
            "{name}: {} s",
            clip.duration()
        );

        // Start: pelvis low, body lying (its z axis horizontal), chest up or down.
        let q0 = clip.root_quat_xyzw[0];
        assert!(
            clip.root_pos[0][2] < 0.3,
            "{name} starts at {}",
            clip.root_pos[0][2]
        );
        assert!(
            quat::rotate(&q0, &[0.0, 0.0, 1.0])[2].abs() < 1e-9,
            "{name}: not lying"
        );
        let chest = quat::rotate(&q0, &[1.0, 0.0, 0.0])[2];
        match posture {
            Posture::Supine => assert!(chest > 0.999, "supine: chest up, got {chest}"),
            Posture::Prone => assert!(chest < -0.999, "prone: chest down, got {chest}"),
        }
        assert!(
            clip.joints[0][idx("left_knee_joint")] < 0.2,
            "{name}: legs straight"
        );

        // End: the standing pose at the standing height, upright.
        let last = clip.len() - 1;
        let pose = default_pose();
        for j in 0..NUM_JOINTS {
            assert!(
                (clip.joints[last][j] - pose[j]).abs() < 1e-9,
                "{name}: {}",
                JOINTS[j].name
            );
        }
        assert!((clip.root_pos[last][2] - standing_height()).abs() < 1e-9);
        assert!((clip.root_pos[last][2] - 0.76).abs() < 1e-9);
        assert!(quat::dot(&clip.root_quat_xyzw[last], &quat::IDENTITY) > 1.0 - 1e-12);

        // Smooth: no joint moves more than 0.2 rad between 50 Hz frames (10 rad/s).
        for f in 1..clip.len() {
            for j in 0..NUM_JOINTS {
                let step = (clip.joints[f][j] - clip.joints[f - 1][j]).abs();
                assert!(
                    step < 0.2,
                    "{name} frame {f} {}: {step} rad",
                    JOINTS[j].name
                );
            }
        }
        // The height rises overall: the middle is above the start and below standing.
        let mid = clip.root_pos[clip.len() / 2][2];
        assert!(
            mid > clip.root_pos[0][2] && mid < standing_height(),
            "{name}: {mid}"
        );
    }
}

#[test]
fn supine_stand_up_plants_the_feet_and_prone_pushes_with_the_arms() {
    let supine = stand_up(Posture::Supine, 50.0);
    let knee_max = series(&supine, idx("left_knee_joint"))
        .into_iter()
        .fold(f64::MIN, f64::max);
    assert!(knee_max > 2.0, "supine knees fold: {knee_max}");
    let prone = stand_up(Posture::Prone, 50.0);
    let shoulder_min = series(&prone, idx("right_shoulder_pitch_joint"))
        .into_iter()
        .fold(f64::MAX, f64::min);
    assert!(
        shoulder_min < -1.0,
        "prone arms reach under the shoulders: {shoulder_min}"
    );
}

#[test]
fn walk_is_periodic_with_alternating_legs() {
    for speed in LIBRARY_WALK_SPEEDS {
        let gait = GaitParams::for_speed(speed);
        let period = gait.period();
        let clip = walk_gait(speed, 4.0, 50.0);
        assert_eq!(clip.name, format!("walk_{speed:.1}mps"));
        assert_eq!(clip.len(), 201);
        for k in 0..40 {
            let t = 0.05 * k as f64;
            let (a, b) = (gait.frame_at(t), gait.frame_at(t + period));
            for j in 0..NUM_JOINTS {
                assert!(
                    (a.joints[j] - b.joints[j]).abs() < 1e-9,
                    "{speed} m/s joint {j}"
                );
            }
            // The sampled clip too, up to the error of interpolating between 50 Hz frames.
            let (qa, qb) = (clip.joints_at(t), clip.joints_at(t + period));
            for j in 0..NUM_JOINTS {
                assert!(
                    (qa[j] - qb[j]).abs() < 5e-3,
                    "{speed} m/s clip joint {j} at {t} s"
                );
            }
        }
        let left_hip = series(&clip, idx("left_hip_pitch_joint"));
        let right_hip = series(&clip, idx("right_hip_pitch_joint"));
        let r = correlation(&left_hip, &right_hip);
        assert!(r < -0.95, "{speed} m/s: hips correlate {r}");
        let left_arm = series(&clip, idx("left_shoulder_pitch_joint"));
        let r = correlation(&left_arm, &right_hip);
        assert!(
            r > 0.95,
            "{speed} m/s: left arm swings with the right leg ({r})"
        );
        // Knees stay at least as bent as standing; the root walks at the speed.
        let knee_min = series(&clip, idx("right_knee_joint"))
            .into_iter()
            .fold(f64::MAX, f64::min);
        assert!(knee_min >= default_pose()[idx("right_knee_joint")] - 1e-12);
        let vx = (clip.root_pos[200][0] - clip.root_pos[0][0]) / clip.duration();
        assert!((vx - speed).abs() < 1e-9, "{vx}");
    }
    let (slow, fast) = (GaitParams::for_speed(0.3), GaitParams::for_speed(1.0));
    assert!(fast.stride_hz > slow.stride_hz);
    assert!(fast.hip_pitch > slow.hip_pitch);
}

#[test]
fn library_files_are_named_and_load_back() {
    let dir = std::env::temp_dir().join(format!("ahc-motion-library-{}", std::process::id()));
    let paths = write_library(&dir).unwrap();
    let names: Vec<String> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for expected in [
        "walk_0.3mps.csv",
        "walk_0.6mps.csv",
        "walk_1.0mps.csv",
        "standup_supine.csv",
        "standup_prone.csv",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} not in {names:?}"
        );
    }
    let clips = load_dir(&dir, 30.0).unwrap();
    assert_eq!(clips.len(), 5);
    let supine = clips.iter().find(|c| c.name == "standup_supine").unwrap();
    let made = stand_up(Posture::Supine, 30.0);
    assert_eq!(supine.len(), made.len());
    assert!((supine.joints[10][3] - made.joints[10][3]).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).unwrap();
}

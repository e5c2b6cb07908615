//! Window sampling: shape, determinism per seed, uniform over all valid starts.

use ahc_motion::dataset::AMP_WINDOW;
use ahc_motion::{MotionClip, MotionDataset, default_library, quat};
use ahc_sim::robot::NUM_JOINTS;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn clip(frames: usize, base: f64) -> MotionClip {
    MotionClip {
        name: format!("c{frames}"),
        fps: 50.0,
        root_pos: vec![[0.0, 0.0, 0.7]; frames],
        root_quat_xyzw: vec![quat::IDENTITY; frames],
        joints: (0..frames)
            .map(|f| [base + 0.001 * f as f64; NUM_JOINTS])
            .collect(),
    }
}

#[test]
fn library_resampled_to_the_policy_rate() {
    let data = MotionDataset::at_policy_rate(default_library(30.0)).unwrap();
    assert_eq!(data.fps(), 50.0);
    for c in data.clips() {
        assert_eq!(c.fps, 50.0);
    }
    let walk = &data.clips()[0];
    assert_eq!(walk.len(), 201, "4 s at 50 Hz");
}

#[test]
fn sampling_is_deterministic_per_seed_and_matches_the_clips() {
    let data = MotionDataset::at_policy_rate(default_library(30.0)).unwrap();
    let n = 256;
    let draw = |seed: u64| {
        data.sample_windows(n, AMP_WINDOW, &mut Pcg64Mcg::seed_from_u64(seed))
            .unwrap()
    };
    let a = draw(7);
    assert_eq!(a.len(), n * AMP_WINDOW * NUM_JOINTS);
    assert_eq!(a, draw(7));
    assert_ne!(a, draw(8));
    let starts = data
        .sample_starts(n, AMP_WINDOW, &mut Pcg64Mcg::seed_from_u64(7))
        .unwrap();
    let row = AMP_WINDOW * NUM_JOINTS;
    for (k, (c, s)) in starts.into_iter().enumerate() {
        let expected = data.clips()[c].window_at(s, AMP_WINDOW).unwrap();
        assert_eq!(&a[k * row..(k + 1) * row], &expected[..], "sample {k}");
    }
}

#[test]
fn every_start_of_every_clip_is_equally_likely() {
    // 10 + 30 valid starts of 5 frames.
    let data = MotionDataset::at_policy_rate(vec![clip(14, 0.0), clip(34, 0.1)]).unwrap();
    assert_eq!(data.num_windows(5), 40);
    let n = 40_000;
    let starts = data
        .sample_starts(n, 5, &mut Pcg64Mcg::seed_from_u64(3))
        .unwrap();
    let mut hits = [[0usize; 30]; 2];
    for (c, s) in starts {
        assert!(s + 5 <= data.clips()[c].len());
        hits[c][s] += 1;
    }
    let first: usize = hits[0].iter().sum();
    let share = first as f64 / n as f64;
    assert!(
        (share - 0.25).abs() < 0.015,
        "clip 0 drew {share} of the samples"
    );
    // 1000 expected per start; binomial sd ~31.
    for (c, h) in hits.iter().enumerate() {
        let valid = if c == 0 { 10 } else { 30 };
        for (s, &k) in h.iter().enumerate().take(valid) {
            assert!((850..1150).contains(&k), "clip {c} start {s}: {k} draws");
        }
        assert!(h[valid..].iter().all(|&k| k == 0));
    }
}

#[test]
fn an_invalid_clip_is_refused() {
    let mut bad = clip(10, 0.0);
    bad.joints[4][3] = 9.0;
    let e = MotionDataset::at_policy_rate(vec![clip(10, 0.0), bad]).unwrap_err();
    assert!(e.to_string().contains("frame 4"), "{e}");
}

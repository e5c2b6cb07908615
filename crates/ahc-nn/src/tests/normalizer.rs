//! RunningNorm against numpy-style (ddof = 0) statistics computed by hand.

use crate::normalizer::RunningNorm;

#[test]
fn merged_batches_give_population_mean_and_var() {
    // rows [1,10] [2,20] [3,30] [4,40]: mean [2.5, 25];
    // var feature 0: (2.25 + 0.25 + 0.25 + 2.25) / 4 = 1.25; feature 1: 100 x = 125.
    let mut a = RunningNorm::new(2);
    a.update(&[1.0, 10.0, 2.0, 20.0, 3.0, 30.0]);
    a.update(&[4.0, 40.0]);
    let mut b = RunningNorm::new(2);
    b.update(&[1.0, 10.0, 2.0, 20.0, 3.0, 30.0, 4.0, 40.0]);
    for n in [&a, &b] {
        assert_eq!(n.count, 4.0);
        assert!((n.mean[0] - 2.5).abs() < 1e-12 && (n.mean[1] - 25.0).abs() < 1e-12);
        assert!((n.var[0] - 1.25).abs() < 1e-12, "var0 {}", n.var[0]);
        assert!((n.var[1] - 125.0).abs() < 1e-9, "var1 {}", n.var[1]);
    }
    a.update(&[]); // no rows: no change
    assert_eq!(a.count, 4.0);
}

#[test]
fn normalize_divides_by_std_plus_eps_and_clips() {
    let mut n = RunningNorm::new(2);
    n.update(&[1.0, 10.0, 2.0, 20.0, 3.0, 30.0, 4.0, 40.0]);
    // (4 - 2.5) / (sqrt(1.25) + 0.01) = 1.5 / 1.1280340 = 1.3297472
    // (10 - 25) / (sqrt(125) + 0.01) = -15 / 11.1903399 = -1.3404418
    // row 2: 100 -> (97.5 / 1.128) = 86.4 -> clipped to 5; -1000 -> clipped to -5
    let mut x = [4.0, 10.0, 100.0, -1000.0];
    n.normalize(&mut x);
    assert!((x[0] - 1.329_747_2).abs() < 1e-5, "{}", x[0]);
    assert!((x[1] + 1.340_441_8).abs() < 1e-5, "{}", x[1]);
    assert_eq!(x[2], 5.0);
    assert_eq!(x[3], -5.0);
}

#[test]
fn a_floor_keeps_a_feature_that_was_constant_from_exploding() {
    // Feature 0 constant at 1.0 (a gain scale at the nominal robot), feature 1 varied.
    let mut n = RunningNorm::new(2);
    n.update(&[1.0, 10.0, 1.0, 20.0, 1.0, 30.0, 1.0, 40.0]);
    let row = [1.05f32, 10.0];
    // Without a floor a 5 % deviation is divided by epsilon: 0.05 / 0.01 = 5 (the clip).
    let mut x = row;
    n.normalize(&mut x);
    assert!((x[0] - 5.0).abs() < 1e-4, "{}", x[0]);
    // With a floor of 0.13 it reads 0.05 / (0.13 + 0.01) = 0.357; a floor below the std
    // (feature 1: sqrt(125) = 11.2) changes nothing, and an empty floor is `normalize`.
    let mut y = row;
    n.normalize_floored(&mut y, &[0.13, 1.0]);
    assert!((y[0] - 0.357_142_9).abs() < 1e-5, "{}", y[0]);
    assert_eq!(y[1], x[1]);
    let mut z = row;
    n.normalize_floored(&mut z, &[]);
    assert_eq!(z, x);
}

#[test]
fn vec_round_trip_and_length_error() {
    let mut n = RunningNorm::new(3);
    n.update(&[1.0, 2.0, 3.0, -1.0, 0.5, 7.0]);
    let v = n.to_vec();
    assert_eq!(v.len(), 7);
    let m = RunningNorm::from_vec(3, &v).unwrap();
    assert_eq!(m, n);
    let err = RunningNorm::from_vec(4, &v).unwrap_err().to_string();
    assert!(
        err.contains("expected 9") && err.contains("found 7"),
        "{err}"
    );
}

#[test]
#[should_panic(expected = "whole number of rows")]
fn ragged_batch_panics() {
    RunningNorm::new(3).update(&[1.0, 2.0]);
}

#[test]
fn scaled_features_normalize_as_before() {
    let mut n = RunningNorm::new(3);
    n.update(&[1.0, 2.0, 3.0, -1.0, 0.5, 7.0, 0.2, -0.4, 5.0]);
    let x = [0.7f32, -0.3, 4.0];
    let mut before = x;
    n.normalize(&mut before);
    // Features 1 and 2 come 3.5 times larger, feature 0 as it was.
    let mut m = n.clone();
    m.scale_features([1, 2], 3.5);
    let mut after = [x[0], x[1] * 3.5, x[2] * 3.5];
    m.normalize(&mut after);
    for (a, b) in after.iter().zip(&before) {
        assert!((a - b).abs() < 1e-5, "{after:?} vs {before:?}");
    }
    assert_eq!(m.mean[0], n.mean[0]);
    assert_eq!(m.var[0], n.var[0]);
    assert!((m.mean[2] - 3.5 * n.mean[2]).abs() < 1e-12);
    // Shrinking a feature whose std is below epsilon cannot be exact: the std floors at 0.
    let mut c = RunningNorm::new(1);
    c.update(&[1.0, 1.0]);
    c.scale_features([0], 0.5);
    assert_eq!(c.var[0], 0.0);
    assert_eq!(c.mean[0], 0.5);
}

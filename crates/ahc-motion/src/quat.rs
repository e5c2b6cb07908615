//! Quaternion helpers in the motion files' convention: `[x, y, z, w]` (scalar last), unit
//! length, body -> world. Angles in rad. The rotation arithmetic is ahc-sim's (`ahc_sim::math`,
//! scalar first); these wrappers only reorder.

use ahc_sim::math;

/// The identity rotation.
pub const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

/// Dot product of two quaternions.
pub fn dot(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Euclidean norm.
pub fn norm(q: &[f64; 4]) -> f64 {
    dot(q, q).sqrt()
}

/// `q / |q|`; the identity for a zero quaternion.
pub fn normalize(q: [f64; 4]) -> [f64; 4] {
    let n = norm(&q);
    if n > 0.0 { q.map(|c| c / n) } else { IDENTITY }
}

/// Rotation by `angle` about the unit `axis`.
pub fn from_axis_angle(axis: [f64; 3], angle: f64) -> [f64; 4] {
    from_wxyz(math::quat_from_axis_angle(axis, angle))
}

/// Rotation by `pitch` about the world y axis (positive pitch tips the body's x axis down).
pub fn from_pitch(pitch: f64) -> [f64; 4] {
    from_axis_angle([0.0, 1.0, 0.0], pitch)
}

/// Hamilton product `a * b` (apply `b` first, then `a`).
pub fn mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    from_wxyz(math::quat_mul(&to_wxyz(a), &to_wxyz(b)))
}

/// Rotates the body-frame vector `v` into the world frame.
pub fn rotate(q: &[f64; 4], v: &[f64; 3]) -> [f64; 3] {
    math::quat_rotate(&to_wxyz(q), v)
}

/// (x, y, z, w) -> ahc-sim's (w, x, y, z).
pub fn to_wxyz(q: &[f64; 4]) -> [f64; 4] {
    [q[3], q[0], q[1], q[2]]
}

/// ahc-sim's (w, x, y, z) -> (x, y, z, w).
pub fn from_wxyz(q: [f64; 4]) -> [f64; 4] {
    [q[1], q[2], q[3], q[0]]
}

/// Spherical interpolation from `a` (u = 0) to `b` (u = 1) along the shorter arc; falls back to
/// a normalized lerp when the two are nearly equal.
pub fn slerp(a: &[f64; 4], b: &[f64; 4], u: f64) -> [f64; 4] {
    let mut d = dot(a, b);
    let mut b = *b;
    if d < 0.0 {
        b = b.map(|c| -c);
        d = -d;
    }
    if d > 0.9995 {
        return normalize(std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u));
    }
    let theta = d.min(1.0).acos();
    let s = theta.sin();
    let wa = ((1.0 - u) * theta).sin() / s;
    let wb = (u * theta).sin() / s;
    normalize(std::array::from_fn(|k| wa * a[k] + wb * b[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < tol)
    }

    #[test]
    fn supine_pitch_points_the_chest_up() {
        // HoST's supine start (0, -1, 0, 1) / sqrt 2 is a pitch of -90 deg.
        let q = from_pitch(-FRAC_PI_2);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(&q, &[0.0, -s, 0.0, s], 1e-12));
        assert!(close(
            &rotate(&q, &[1.0, 0.0, 0.0]),
            &[0.0, 0.0, 1.0],
            1e-12
        ));
    }

    #[test]
    fn slerp_halves_the_angle_and_takes_the_short_arc() {
        let a = IDENTITY;
        let b = from_pitch(1.0);
        assert!(close(&slerp(&a, &b, 0.5), &from_pitch(0.5), 1e-12));
        let neg_b = b.map(|c| -c);
        assert!(close(&slerp(&a, &neg_b, 0.5), &from_pitch(0.5), 1e-12));
        assert!(close(&slerp(&a, &b, 1.0), &b, 1e-12));
    }

    #[test]
    fn product_composes_rotations() {
        let q = mul(&from_pitch(0.3), &from_pitch(0.4));
        assert!(close(&q, &from_pitch(0.7), 1e-12));
    }
}

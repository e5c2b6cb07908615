//! Small rotation helpers on MuJoCo's quaternion convention (w, x, y, z), no allocation.

/// Rotates `v` by the unit quaternion `q` (body -> world).
#[inline]
pub fn quat_rotate(q: &[f64; 4], v: &[f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = *q;
    // t = 2 * (q_vec x v); v' = v + w t + q_vec x t
    let t = [
        2.0 * (y * v[2] - z * v[1]),
        2.0 * (z * v[0] - x * v[2]),
        2.0 * (x * v[1] - y * v[0]),
    ];
    [
        v[0] + w * t[0] + (y * t[2] - z * t[1]),
        v[1] + w * t[1] + (z * t[0] - x * t[2]),
        v[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
}

/// Rotates `v` by the inverse of the unit quaternion `q` (world -> body).
#[inline]
pub fn quat_rotate_inverse(q: &[f64; 4], v: &[f64; 3]) -> [f64; 3] {
    quat_rotate(&[q[0], -q[1], -q[2], -q[3]], v)
}

/// Normalizes a quaternion; returns the identity for a zero one.
pub fn quat_normalize(q: [f64; 4]) -> [f64; 4] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n > 0.0 {
        [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

/// Where `x` lies in `band = [lo, hi]`: 0 at `lo` or below, 1 at `hi` or above, linear
/// between (`lo < hi`). The posture-dependent action scale and the lift's fade use it.
#[inline]
pub fn band_ramp(x: f64, [lo, hi]: [f64; 2]) -> f64 {
    ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// Quaternion of a rotation by `angle` [rad] about the unit `axis`.
pub fn quat_from_axis_angle(axis: [f64; 3], angle: f64) -> [f64; 4] {
    let (s, c) = (0.5 * angle).sin_cos();
    [c, axis[0] * s, axis[1] * s, axis[2] * s]
}

/// Hamilton product `a * b` of (w, x, y, z) quaternions (apply `b` first, then `a`).
pub fn quat_mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Yaw [rad] of a quaternion (heading of the body x axis in the world xy plane).
pub fn yaw(q: &[f64; 4]) -> f64 {
    let [w, x, y, z] = *q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn rotation_about_z_by_90_degrees_maps_x_to_y() {
        let q = quat_from_axis_angle([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        assert!(close(quat_rotate(&q, &[1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(
            quat_rotate_inverse(&q, &[0.0, 1.0, 0.0]),
            [1.0, 0.0, 0.0]
        ));
        assert!((yaw(&q) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn gravity_in_base_frame_of_a_robot_on_its_back() {
        // Pitched +90 deg about y: the body x axis points down, so gravity (0,0,-1) in the world
        // is +x in the body frame.
        let q = quat_from_axis_angle([0.0, 1.0, 0.0], std::f64::consts::FRAC_PI_2);
        assert!(close(
            quat_rotate_inverse(&q, &[0.0, 0.0, -1.0]),
            [1.0, 0.0, 0.0]
        ));
    }
}

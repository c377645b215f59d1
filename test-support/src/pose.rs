//! Rotations and displaced poses, written out here so that no test helper borrows the
//! implementation under test.

/// Rotation matrix (row-major) about the unit `axis` by `angle` (Rodrigues' formula).
pub fn rotation(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

/// Rotation matrix of a rotation vector (axis times angle, rad); the identity for zero.
pub fn rotation_from_vector(r: [f64; 3]) -> [[f64; 3]; 3] {
    let angle = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    if angle == 0.0 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    rotation(r.map(|x| x / angle), angle)
}

/// `a b` for 3 x 3 matrices.
pub fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The position and rotation of a 4 x 4 `pose` displaced by `dp` (m, base frame) and turned by
/// the rotation vector `dr` (rad, base frame, applied on the left).
pub fn displace(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let position = std::array::from_fn(|i| pose[i][3] + dp[i]);
    let rotation: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| pose[i][j]));
    (position, mat3_mul(&rotation_from_vector(dr), &rotation))
}

/// A random positive definite inertia `R diag(d) R^T` (row-major), `d` in [lo, hi)^3, `R` a
/// random rotation.
pub fn random_inertia_matrix(rng: &mut crate::Rng, lo: f64, hi: f64) -> [[f64; 3]; 3] {
    let d = [rng.range(lo, hi), rng.range(lo, hi), rng.range(lo, hi)];
    let r = rotation(
        rng.unit3(),
        rng.range(-std::f64::consts::PI, std::f64::consts::PI),
    );
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthonormal_and_turns_the_right_way() {
        let r = rotation([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        // x goes to y about z.
        assert!((r[1][0] - 1.0).abs() < 1e-15 && r[0][0].abs() < 1e-15);
        let mut rng = crate::Rng::new(5);
        for _ in 0..100 {
            let r = rotation(rng.unit3(), rng.range(-3.0, 3.0));
            let rrt = mat3_mul(
                &r,
                &std::array::from_fn(|i| std::array::from_fn(|j| r[j][i])),
            );
            for (i, row) in rrt.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
            }
        }
    }
}

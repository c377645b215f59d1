//! 3 x 3 rotations: axis-angle (Rodrigues), rotation vectors and the orientation error of
//! the controllers (the last two from `vjoint_kernel::rotation`, which the generated control
//! step shares).
//!
//! Rotation matrices are 3 x 3 row-major (`[[f64; 3]; 3]`), vectors `[f64; 3]`, angles in rad.

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation of `angle` (rad) about `axis` (3, normalised here; a zero or non-finite axis gives
/// the identity), by Rodrigues' formula `R = c I + s [n]x + (1 - c) n n^T` with
/// `c = cos(angle)`, `s = sin(angle)`.
pub fn rotation_about(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let n = libm::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if !(n > 0.0) {
        return IDENTITY;
    }
    let [x, y, z] = [axis[0] / n, axis[1] / n, axis[2] / n];
    let (s, c) = (libm::sin(angle), libm::cos(angle));
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

/// Rotation matrix of a rotation vector `phi` (3: axis times angle, rad): the exponential map
/// `exp([phi]x)`, through [`rotation_about`] with angle `|phi|`.
pub fn rotation_from_vector(phi: [f64; 3]) -> [[f64; 3]; 3] {
    let angle = libm::sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
    if angle == 0.0 {
        return IDENTITY;
    }
    rotation_about(phi, angle)
}

pub use vjoint_kernel::rotation::{orientation_error, rotation_vector};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{mat_mul, mat3_mul, transpose};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn rodrigues_gives_a_rotation_that_fixes_its_axis() {
        let axis = [0.3, -0.5, 0.8];
        let r = rotation_about(axis, 0.7);
        let rrt = mat_mul(&r, &transpose(&r));
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(rrt[i][j], IDENTITY[i][j], 1e-15));
            }
            let ri: f64 = (0..3).map(|k| r[i][k] * axis[k]).sum();
            assert!(close(ri, axis[i], 1e-15));
        }
        // The trace is 1 + 2 cos(angle).
        assert!(close(
            r[0][0] + r[1][1] + r[2][2],
            1.0 + 2.0 * 0.7_f64.cos(),
            1e-15
        ));
        assert_eq!(rotation_about([0.0; 3], 1.0), IDENTITY);
        assert_eq!(rotation_about([f64::NAN, 0.0, 0.0], 1.0), IDENTITY);
    }

    #[test]
    fn rotation_vector_round_trips() {
        for phi in [
            [0.0, 0.0, 0.0],
            [1e-9, -2e-9, 0.5e-9],
            [0.3, -0.2, 0.1],
            [1.0, 2.0, -0.5],
            [0.0, 0.0, core::f64::consts::PI - 1e-7],
            [2.0, 0.0, 0.0],
            [-1.2, 1.5, 1.1],
        ] {
            let r = rotation_from_vector(phi);
            let back = rotation_vector(&r);
            for k in 0..3 {
                assert!(close(back[k], phi[k], 1e-9), "{phi:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn orientation_error_is_base_frame_displacement() {
        let r = rotation_from_vector([0.2, -0.4, 0.7]);
        let delta = [0.01, 0.02, -0.03];
        let r_d = mat3_mul(&rotation_from_vector(delta), &r);
        let e = orientation_error(&r_d, &r);
        for k in 0..3 {
            assert!(close(e[k], delta[k], 1e-14));
        }
        assert_eq!(orientation_error(&r, &r), [0.0; 3]);
    }
}

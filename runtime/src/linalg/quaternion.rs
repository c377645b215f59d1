//! Unit quaternions of rotation matrices.
//!
//! A quaternion is `[w, x, y, z]` (scalar first), a rotation matrix 3 x 3 row-major.

/// Unit quaternion `[w, x, y, z]` of a rotation matrix `r` (3 x 3), with `w >= 0`.
///
/// Shepperd's method (S. W. Shepperd, "Quaternion from rotation matrix", *Journal of Guidance
/// and Control* 1(3), 1978): the largest of `4w^2 = 1 + tr R` and `4x^2 = 1 + r_00 - r_11 -
/// r_22` (and its `y`, `z` twins) is taken from the diagonal, the other three components from
/// the off-diagonal sums and differences divided by it, so that no square root of a small
/// number is taken. The result is normalised against a slightly non-orthogonal `r`.
pub fn quaternion_from_rotation(r: &[[f64; 3]; 3]) -> [f64; 4] {
    let tr = r[0][0] + r[1][1] + r[2][2];
    let mut q = if tr >= r[0][0] && tr >= r[1][1] && tr >= r[2][2] {
        let s = 2.0 * libm::sqrt((1.0 + tr).max(0.0));
        let s = if s > 0.0 { s } else { 1.0 };
        [
            0.25 * s,
            (r[2][1] - r[1][2]) / s,
            (r[0][2] - r[2][0]) / s,
            (r[1][0] - r[0][1]) / s,
        ]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        let s = 2.0 * libm::sqrt((1.0 + r[0][0] - r[1][1] - r[2][2]).max(0.0));
        let s = if s > 0.0 { s } else { 1.0 };
        [
            (r[2][1] - r[1][2]) / s,
            0.25 * s,
            (r[0][1] + r[1][0]) / s,
            (r[0][2] + r[2][0]) / s,
        ]
    } else if r[1][1] >= r[2][2] {
        let s = 2.0 * libm::sqrt((1.0 + r[1][1] - r[0][0] - r[2][2]).max(0.0));
        let s = if s > 0.0 { s } else { 1.0 };
        [
            (r[0][2] - r[2][0]) / s,
            (r[0][1] + r[1][0]) / s,
            0.25 * s,
            (r[1][2] + r[2][1]) / s,
        ]
    } else {
        let s = 2.0 * libm::sqrt((1.0 + r[2][2] - r[0][0] - r[1][1]).max(0.0));
        let s = if s > 0.0 { s } else { 1.0 };
        [
            (r[1][0] - r[0][1]) / s,
            (r[0][2] + r[2][0]) / s,
            (r[1][2] + r[2][1]) / s,
            0.25 * s,
        ]
    };
    let n = libm::sqrt(q.iter().map(|x| x * x).sum::<f64>());
    if n > 0.0 {
        for x in q.iter_mut() {
            *x /= n;
        }
    }
    if q[0] < 0.0 {
        for x in q.iter_mut() {
            *x = -*x;
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::rotation_about;

    #[test]
    fn quaternion_matches_axis_angle() {
        // q = [cos(angle/2), sin(angle/2) axis], on each branch of Shepperd's choice: small
        // angles (trace largest) and angles near pi about each axis (one diagonal entry
        // largest).
        let cases = [
            ([1.0 / 3.0_f64.sqrt(); 3], 1.1_f64),
            ([1.0, 0.0, 0.0], 3.0),
            ([0.0, 1.0, 0.0], 3.0),
            ([0.0, 0.0, 1.0], 3.0),
            ([0.6, 0.0, 0.8], 2.9),
        ];
        for (axis, angle) in cases {
            let q = quaternion_from_rotation(&rotation_about(axis, angle));
            assert!(
                ((q[0] - (angle / 2.0).cos()).abs()) <= 1e-14,
                "{axis:?} {angle}"
            );
            for k in 0..3 {
                let want = axis[k] * (angle / 2.0).sin();
                assert!((q[k + 1] - want).abs() <= 1e-14, "{axis:?} {angle}: {q:?}");
            }
        }
    }
}

//! The orientation error of the operational-space controllers, here so that the generated
//! control step (which depends on this crate and `libm` only) and the runtime compute it with
//! the same code, bit for bit: the rotation vector of `R_d R^T` through Shepperd's quaternion.
//!
//! Rotation matrices are 3 x 3 row-major (`[[f64; 3]; 3]`), vectors `[f64; 3]`, angles in rad,
//! quaternions `[w, x, y, z]` (scalar first). `vjoint_runtime::linalg` re-exports these.

// Rotations index rows and columns on purpose (3 x 3).
#![allow(clippy::needless_range_loop)]

/// Unit quaternion `[w, x, y, z]` of a rotation matrix `r` (3 x 3), with `w >= 0`.
///
/// Shepperd's method (S. W. Shepperd, "Quaternion from rotation matrix", *Journal of Guidance
/// and Control* 1(3), 1978): the largest of `4w^2 = 1 + tr R` and `4x^2 = 1 + r_00 - r_11 -
/// r_22` (and its `y`, `z` twins) is taken from the diagonal, the other three components from
/// the off-diagonal sums and differences divided by it, so that no square root of a small
/// number is taken. The result is normalised against a slightly non-orthogonal `r`.
#[inline]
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

/// Rotation vector (3: axis times angle, angle in `[0, pi]`) of a rotation matrix `r`
/// (3 x 3): the logarithm map `log(R)^vee`, through the quaternion `[w, v]`
/// (`phi = 2 atan2(|v|, w) v / |v|`), accurate near both 0 and pi.
///
/// The quaternion is Shepperd's ([`quaternion_from_rotation`]: the same branch, the same sums
/// and differences of `r`) times `4 c`, `c` the component taken from the diagonal: `4 c^2` is
/// the diagonal sum itself and the other three are the off-diagonal sums and differences, so
/// neither its square root nor the divisions nor the normalisation are needed. Both `atan2(|v|,
/// w)` and `v / |v|` are invariant under a positive scale of `[w, v]`, so the result is the
/// normalised quaternion's, to rounding (one square root and one division fewer than three).
#[inline]
pub fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let tr = r[0][0] + r[1][1] + r[2][2];
    // [w, x, y, z] times 4 c (c >= 0 the diagonal component; `max(0)` as Shepperd's square
    // root, for a matrix slightly off a rotation).
    let q = if tr >= r[0][0] && tr >= r[1][1] && tr >= r[2][2] {
        [
            (1.0 + tr).max(0.0),
            r[2][1] - r[1][2],
            r[0][2] - r[2][0],
            r[1][0] - r[0][1],
        ]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        [
            r[2][1] - r[1][2],
            (1.0 + r[0][0] - r[1][1] - r[2][2]).max(0.0),
            r[0][1] + r[1][0],
            r[0][2] + r[2][0],
        ]
    } else if r[1][1] >= r[2][2] {
        [
            r[0][2] - r[2][0],
            r[0][1] + r[1][0],
            (1.0 + r[1][1] - r[0][0] - r[2][2]).max(0.0),
            r[1][2] + r[2][1],
        ]
    } else {
        [
            r[1][0] - r[0][1],
            r[0][2] + r[2][0],
            r[1][2] + r[2][1],
            (1.0 + r[2][2] - r[0][0] - r[1][1]).max(0.0),
        ]
    };
    // w >= 0 (the angle in [0, pi]).
    let q = if q[0] < 0.0 { q.map(|x| -x) } else { q };
    let sn = libm::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    // (The normalised quaternion's `|v| < 1e-300` to a factor: `|q| = 4 c` is within [2, 4].)
    if sn < 1e-300 {
        return [0.0; 3];
    }
    let k = 2.0 * libm::atan2(sn, q[0]) / sn;
    [k * q[1], k * q[2], k * q[3]]
}

/// Orientation error (3) of the actual rotation `r` with respect to the desired `r_d` (both
/// 3 x 3, base frame): the rotation vector of `R_d R^T`, i.e. the base-frame angular
/// displacement that takes `r` onto `r_d`. For small errors it is the integral of the
/// angular-velocity error, so it is the right quantity to multiply by a proportional gain
/// next to `w_d - w`.
#[inline]
pub fn orientation_error(r_d: &[[f64; 3]; 3], r: &[[f64; 3]; 3]) -> [f64; 3] {
    let mut rel = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            rel[i][j] = r_d[i][0] * r[j][0] + r_d[i][1] * r[j][1] + r_d[i][2] * r[j][2];
        }
    }
    rotation_vector(&rel)
}

/// The 6-D pose error `[p_d - p; log(R_d R^T)]` of a 4 x 4 homogeneous `pose` with respect to
/// the desired position `p_d` (3) and rotation `r_d` (3 x 3), restricted to the task `rows`
/// (`M`, task order): the error the operational-space controllers multiply by `kp`.
#[inline]
pub fn pose_error<const M: usize>(
    pose: &[[f64; 4]; 4],
    p_d: &[f64; 3],
    r_d: &[[f64; 3]; 3],
    rows: &[crate::TwistRow; M],
) -> [f64; M] {
    let mut r = [[0.0; 3]; 3];
    let mut e = [0.0; 6];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = pose[i][j];
        }
        e[i] = p_d[i] - pose[i][3];
    }
    let eo = orientation_error(r_d, &r);
    e[3] = eo[0];
    e[4] = eo[1];
    e[5] = eo[2];
    let mut out = [0.0; M];
    for (o, row) in out.iter_mut().zip(rows.iter()) {
        *o = e[row.index()];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rodrigues' `exp([angle n]x)` for a unit `n`.
    fn rotation(n: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
        let (s, c) = (libm::sin(angle), libm::cos(angle));
        let t = 1.0 - c;
        let [x, y, z] = n;
        [
            [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
            [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
            [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
        ]
    }

    /// The rotation vector through the normalised quaternion (Shepperd's, then `2 atan2(|v|, w)
    /// v / |v|`): the route `rotation_vector` took before it dropped the normalisation.
    fn through_unit_quaternion(r: &[[f64; 3]; 3]) -> [f64; 3] {
        let q = quaternion_from_rotation(r);
        let sn = libm::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if sn < 1e-300 {
            return [0.0; 3];
        }
        let k = 2.0 * libm::atan2(sn, q[0]) / sn;
        [k * q[1], k * q[2], k * q[3]]
    }

    #[test]
    fn the_unnormalised_quaternion_gives_the_unit_quaternions_rotation_vector() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let pi = core::f64::consts::PI;
        let mut worst = 0.0f64;
        for k in 0..4000 {
            let n = [next() - 0.5, next() - 0.5, next() - 0.5];
            let len = libm::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            let n = n.map(|x| x / len);
            // Every branch: small angles, any angle, and angles near pi.
            let angle = match k % 4 {
                0 => 1e-6 * next(),
                1 => pi * next(),
                2 => pi - 1e-6 * next(),
                _ => pi - 1e-3 * next(),
            };
            let r = rotation(n, angle);
            let (a, b) = (rotation_vector(&r), through_unit_quaternion(&r));
            for i in 0..3 {
                // The expected vector itself: angle times the axis, to the rounding of `r`.
                assert!((a[i] - angle * n[i]).abs() < 1e-8, "{a:?} vs {angle} {n:?}");
                worst = worst.max((a[i] - b[i]).abs() / angle.max(1e-300));
            }
        }
        assert!(worst < 1e-13, "relative difference {worst:e}");
        assert_eq!(rotation_vector(&rotation([0.0, 0.0, 1.0], 0.0)), [0.0; 3]);
    }
}

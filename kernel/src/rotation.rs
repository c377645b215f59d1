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
pub fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let q = quaternion_from_rotation(r);
    let v = [q[1], q[2], q[3]];
    let sn = libm::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if sn < 1e-300 {
        return [0.0; 3];
    }
    let angle = 2.0 * libm::atan2(sn, q[0]);
    let k = angle / sn;
    [k * v[0], k * v[1], k * v[2]]
}

/// Orientation error (3) of the actual rotation `r` with respect to the desired `r_d` (both
/// 3 x 3, base frame): the rotation vector of `R_d R^T`, i.e. the base-frame angular
/// displacement that takes `r` onto `r_d`. For small errors it is the integral of the
/// angular-velocity error, so it is the right quantity to multiply by a proportional gain
/// next to `w_d - w`.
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

//! Small fixed-size linear algebra on row-major const-generic arrays: products, an `L D L^T`
//! factorisation of symmetric positive definite matrices with a relative pivot test, 3 x 3
//! rotation helpers, the rotation-vector orientation error, and cyclic Jacobi eigenvalues of a
//! small symmetric matrix (for singular values of `J`).
//!
//! Everything here is `no_std`, allocation-free and panic-free: loops run over the const
//! dimensions only, so no index can fall out of range.

/// Matrix-vector product `A x`; `a`: `R x C`, `x`: `C`, result `R`.
pub fn mat_vec<const R: usize, const C: usize>(a: &[[f64; C]; R], x: &[f64; C]) -> [f64; R] {
    let mut out = [0.0; R];
    for (o, row) in out.iter_mut().zip(a.iter()) {
        *o = dot(row, x);
    }
    out
}

/// Transposed matrix-vector product `A^T x`; `a`: `R x C`, `x`: `R`, result `C`.
pub fn mat_t_vec<const R: usize, const C: usize>(a: &[[f64; C]; R], x: &[f64; R]) -> [f64; C] {
    let mut out = [0.0; C];
    for (row, &xi) in a.iter().zip(x.iter()) {
        for (o, &aij) in out.iter_mut().zip(row.iter()) {
            *o += aij * xi;
        }
    }
    out
}

/// Matrix product `A B`; `a`: `R x K`, `b`: `K x C`, result `R x C`.
pub fn mat_mul<const R: usize, const K: usize, const C: usize>(
    a: &[[f64; K]; R],
    b: &[[f64; C]; K],
) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (orow, arow) in out.iter_mut().zip(a.iter()) {
        for (&aik, brow) in arow.iter().zip(b.iter()) {
            for (o, &bkj) in orow.iter_mut().zip(brow.iter()) {
                *o += aik * bkj;
            }
        }
    }
    out
}

/// Transpose; `a`: `R x C`, result `C x R`.
pub fn transpose<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> [[f64; R]; C] {
    let mut out = [[0.0; R]; C];
    for (i, row) in a.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            if let Some(o) = out.get_mut(j).and_then(|r| r.get_mut(i)) {
                *o = v;
            }
        }
    }
    out
}

/// `A A^T`; `a`: `R x C`, result `R x R` (symmetric).
pub fn mat_mat_t<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> [[f64; R]; R] {
    let mut out = [[0.0; R]; R];
    for (i, ai) in a.iter().enumerate() {
        for (j, aj) in a.iter().enumerate() {
            if let Some(o) = out.get_mut(i).and_then(|r| r.get_mut(j)) {
                *o = dot(ai, aj);
            }
        }
    }
    out
}

/// Dot product of two `K`-vectors.
pub fn dot<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| x * y).sum()
}

/// Largest absolute entry of a vector (0 for an empty one; NaN entries are ignored).
pub fn max_abs<const K: usize>(a: &[f64; K]) -> f64 {
    a.iter().fold(0.0_f64, |m, &x| m.max(libm::fabs(x)))
}

/// Euclidean norm of a vector.
pub fn norm<const K: usize>(a: &[f64; K]) -> f64 {
    libm::sqrt(dot(a, a))
}

/// Whether every entry of a vector is finite.
pub fn all_finite<const K: usize>(a: &[f64; K]) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// Whether every entry of a matrix is finite.
pub fn all_finite_mat<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> bool {
    a.iter().all(all_finite)
}

/// Failure of [`Ldlt::factor`]: pivot `index` was not above `tolerance * max_i A_ii`
/// (or was NaN).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PivotError {
    /// Index of the first failing pivot.
    pub index: usize,
}

/// `A = L D L^T` of a symmetric positive definite `K x K` matrix (unit lower-triangular `L`,
/// diagonal `D`), without pivoting.
///
/// Only the lower triangle of `A` is read. A pivot `d_i <= tolerance * max_i A_ii` (or NaN)
/// fails the factorisation: a rank-deficient `J M^-1 J^T` at a singularity gives pivots at the
/// rounding level, not exact zeros.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const K: usize> {
    /// Strictly lower part of `L` (the unit diagonal and upper part are not stored/used).
    pub l: [[f64; K]; K],
    /// The pivots `D`.
    pub d: [f64; K],
}

impl<const K: usize> Ldlt<K> {
    /// Factor `a` (symmetric, lower triangle read) with the relative pivot `tolerance`.
    ///
    /// # Errors
    /// [`PivotError`] at the first pivot not above `tolerance * max_i a_ii`.
    pub fn factor(a: &[[f64; K]; K], tolerance: f64) -> Result<Self, PivotError> {
        let mut scale = 0.0_f64;
        for (i, row) in a.iter().enumerate() {
            if let Some(&x) = row.get(i) {
                scale = scale.max(x);
            }
        }
        let threshold = tolerance * scale;
        let mut l = [[0.0; K]; K];
        let mut d = [0.0; K];
        for j in 0..K {
            // d_j = a_jj - sum_k l_jk^2 d_k
            let mut dj = a[j][j];
            for k in 0..j {
                dj -= l[j][k] * l[j][k] * d[k];
            }
            if dj.is_nan() || dj <= threshold || dj <= 0.0 {
                return Err(PivotError { index: j });
            }
            d[j] = dj;
            for i in (j + 1)..K {
                let mut v = a[i][j];
                for k in 0..j {
                    v -= l[i][k] * l[j][k] * d[k];
                }
                l[i][j] = v / dj;
            }
        }
        Ok(Ldlt { l, d })
    }

    /// Solve `A x = b`.
    pub fn solve(&self, b: &[f64; K]) -> [f64; K] {
        let mut x = *b;
        // L y = b
        for i in 0..K {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
        }
        // D z = y
        for i in 0..K {
            x[i] /= self.d[i];
        }
        // L^T x = z
        for i in (0..K).rev() {
            for k in (i + 1)..K {
                x[i] -= self.l[k][i] * x[k];
            }
        }
        x
    }

    /// `A^-1 B^T` for `b`: `C x K` (each row of `b` is a right-hand side); result `K x C`.
    /// With `b = J` (`M x D`) and `A = M(q)` this is `M^-1 J^T`.
    pub fn solve_transposed<const C: usize>(&self, b: &[[f64; K]; C]) -> [[f64; C]; K] {
        let mut out = [[0.0; C]; K];
        for (c, rhs) in b.iter().enumerate() {
            let x = self.solve(rhs);
            for (orow, &xi) in out.iter_mut().zip(x.iter()) {
                if let Some(o) = orow.get_mut(c) {
                    *o = xi;
                }
            }
        }
        out
    }

    /// The inverse `A^-1` (symmetric).
    pub fn inverse(&self) -> [[f64; K]; K] {
        let mut out = [[0.0; K]; K];
        for c in 0..K {
            let mut e = [0.0; K];
            e[c] = 1.0;
            let x = self.solve(&e);
            for r in 0..K {
                out[r][c] = x[r];
            }
        }
        // Symmetrise against rounding.
        for r in 0..K {
            for c in (r + 1)..K {
                let v = 0.5 * (out[r][c] + out[c][r]);
                out[r][c] = v;
                out[c][r] = v;
            }
        }
        out
    }
}

/// 3 x 3 matrix product.
pub fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    mat_mul(a, b)
}

/// `A B^T` for 3 x 3 matrices (with rotations: the relative rotation `R_a R_b^T`).
pub fn mat3_mul_t(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2];
        }
    }
    out
}

/// Rotation of `angle` (rad) about the unit `axis` (Rodrigues).
pub fn rotation_about(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let n = libm::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if !(n > 0.0) {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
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

/// Rotation matrix of a rotation vector `phi` (axis times angle, rad).
pub fn rotation_from_vector(phi: [f64; 3]) -> [[f64; 3]; 3] {
    let angle = libm::sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
    if angle == 0.0 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    rotation_about(phi, angle)
}

/// Unit quaternion `[w, x, y, z]` of a rotation matrix (Shepperd's method: the largest of the
/// four squared components is taken from the diagonal, the others from off-diagonal sums, so
/// that no square root of a small number is taken). `w >= 0`.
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

/// Rotation vector (axis times angle, angle in `[0, pi]`) of a rotation matrix: the logarithm
/// map `log(R)^vee`, through the quaternion (`phi = 2 atan2(|v|, w) v / |v|`), accurate near
/// both 0 and pi.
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

/// Orientation error of the actual rotation `r` with respect to the desired `r_d` (both base
/// frame): the rotation vector of `R_d R^T`, i.e. the base-frame angular displacement that
/// takes `r` onto `r_d`. For small errors it is the integral of the angular-velocity error, so
/// it is the right quantity to multiply by a proportional gain next to `w_d - w`.
pub fn orientation_error(r_d: &[[f64; 3]; 3], r: &[[f64; 3]; 3]) -> [f64; 3] {
    rotation_vector(&mat3_mul_t(r_d, r))
}

/// Eigenvalues and eigenvectors of a symmetric `K x K` matrix by the cyclic Jacobi method
/// (Golub & Van Loan, section 8.5). Returns `(lambda, v)` with `A v_k = lambda_k v_k` where
/// `v_k` is COLUMN `k` of `v`; unsorted. At most 64 sweeps; converges quadratically, to the
/// rounding level in a handful of sweeps for the sizes here (`K <= 6`).
pub fn jacobi_eigen<const K: usize>(a: &[[f64; K]; K]) -> ([f64; K], [[f64; K]; K]) {
    let mut a = *a;
    let mut v = [[0.0; K]; K];
    for (i, row) in v.iter_mut().enumerate() {
        if let Some(x) = row.get_mut(i) {
            *x = 1.0;
        }
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..K {
            diag += a[i][i] * a[i][i];
            for j in (i + 1)..K {
                off += a[i][j] * a[i][j];
            }
        }
        if !(off > 1e-32 * diag) {
            break;
        }
        for p in 0..K {
            for q in (p + 1)..K {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                // Rotation that zeroes a[p][q] (Golub & Van Loan, Algorithm 8.5.1).
                let tau = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = if tau >= 0.0 {
                    1.0 / (tau + libm::sqrt(1.0 + tau * tau))
                } else {
                    -1.0 / (-tau + libm::sqrt(1.0 + tau * tau))
                };
                let c = 1.0 / libm::sqrt(1.0 + t * t);
                let s = t * c;
                for k in 0..K {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..K {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let vkp = row[p];
                    let vkq = row[q];
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut lambda = [0.0; K];
    for (i, l) in lambda.iter_mut().enumerate() {
        *l = a[i][i];
    }
    (lambda, v)
}

/// Singular values of `J` (`R x C`), as the square roots of the eigenvalues of `J J^T`
/// (`R x R`; negative rounding-level eigenvalues clamp to 0); unsorted, with the left singular
/// vectors `u_k` as the columns of the second result.
pub fn singular_values<const R: usize, const C: usize>(
    j: &[[f64; C]; R],
) -> ([f64; R], [[f64; R]; R]) {
    let (l, u) = jacobi_eigen(&mat_mat_t(j));
    let mut s = [0.0; R];
    for (si, &li) in s.iter_mut().zip(l.iter()) {
        *si = libm::sqrt(li.max(0.0));
    }
    (s, u)
}

/// Smallest singular value of `J` (`R x C`, `R <= C`), from the eigenvalues of `J J^T`.
/// Resolution: about `sqrt(eps) * sigma_max` (the squaring), ample for damping schedules.
pub fn smallest_singular_value<const R: usize, const C: usize>(j: &[[f64; C]; R]) -> f64 {
    let (s, _) = singular_values(j);
    s.iter().fold(f64::INFINITY, |m, &x| m.min(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn products_match_index_formulas() {
        let a = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let b = [[1.0, -1.0], [0.5, 2.0], [-3.0, 0.25]];
        let ab = mat_mul(&a, &b);
        for i in 0..2 {
            for j in 0..2 {
                let s: f64 = (0..3).map(|k| a[i][k] * b[k][j]).sum();
                assert!(close(ab[i][j], s, 1e-15));
            }
        }
        let x = [1.0, -2.0, 0.5];
        assert_eq!(mat_vec(&a, &x), [1.0 - 4.0 + 1.5, 4.0 - 10.0 + 3.0]);
        let y = [2.0, -1.0];
        assert_eq!(mat_t_vec(&a, &y), [2.0 - 4.0, 4.0 - 5.0, 6.0 - 6.0]);
        let at = transpose(&a);
        assert_eq!(at, [[1.0, 4.0], [2.0, 5.0], [3.0, 6.0]]);
        assert_eq!(mat_mat_t(&a), mat_mul(&a, &at));
        assert!(close(norm(&[3.0, 4.0]), 5.0, 1e-15));
        assert_eq!(max_abs(&[1.0, -7.0, 3.0]), 7.0);
    }

    fn spd4() -> [[f64; 4]; 4] {
        // B^T B + I for a fixed B.
        let b = [
            [1.0, 2.0, 0.0, -1.0],
            [0.5, -1.0, 3.0, 0.0],
            [2.0, 0.0, 1.0, 1.0],
            [0.0, 1.5, -0.5, 2.0],
        ];
        let mut a = mat_mul(&transpose(&b), &b);
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1.0;
        }
        a
    }

    #[test]
    fn ldlt_solves_and_inverts() {
        let a = spd4();
        let f = Ldlt::factor(&a, 1e-12).unwrap();
        let b = [1.0, -2.0, 3.0, 0.5];
        let x = f.solve(&b);
        let r = mat_vec(&a, &x);
        for i in 0..4 {
            assert!(close(r[i], b[i], 1e-12));
        }
        let inv = f.inverse();
        let id = mat_mul(&a, &inv);
        for i in 0..4 {
            for j in 0..4 {
                assert!(close(id[i][j], if i == j { 1.0 } else { 0.0 }, 1e-12));
            }
        }
        // L D L^T reproduces A.
        for i in 0..4 {
            for j in 0..=i {
                let mut s = 0.0;
                for k in 0..=j {
                    let lik = if i == k { 1.0 } else { f.l[i][k] };
                    let ljk = if j == k { 1.0 } else { f.l[j][k] };
                    s += lik * f.d[k] * ljk;
                }
                assert!(close(s, a[i][j], 1e-12));
            }
        }
        // Multiple right-hand sides as rows.
        let rhs = [[1.0, 0.0, 0.0, 0.0], b];
        let xs = f.solve_transposed(&rhs);
        for i in 0..4 {
            assert!(close(xs[i][0], inv[i][0], 1e-12));
            assert!(close(xs[i][1], x[i], 1e-12));
        }
    }

    #[test]
    fn ldlt_rejects_singular_and_indefinite() {
        // Rank one: second pivot is zero.
        let a = [[1.0, 2.0], [2.0, 4.0]];
        assert_eq!(Ldlt::factor(&a, 1e-10), Err(PivotError { index: 1 }));
        // Near-singular at the rounding level fails the relative test.
        let a = [[1.0, 1.0], [1.0, 1.0 + 1e-14]];
        assert_eq!(Ldlt::factor(&a, 1e-10), Err(PivotError { index: 1 }));
        let a = [[-1.0, 0.0], [0.0, 1.0]];
        assert_eq!(Ldlt::factor(&a, 1e-10), Err(PivotError { index: 0 }));
        let a = [[f64::NAN, 0.0], [0.0, 1.0]];
        assert!(Ldlt::factor(&a, 1e-10).is_err());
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
    fn quaternion_matches_axis_angle() {
        let axis = [1.0 / 3.0_f64.sqrt(); 3];
        let angle = 1.1_f64;
        let q = quaternion_from_rotation(&rotation_about(axis, angle));
        assert!(close(q[0], (angle / 2.0).cos(), 1e-14));
        for k in 0..3 {
            assert!(close(q[k + 1], axis[k] * (angle / 2.0).sin(), 1e-14));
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

    #[test]
    fn jacobi_matches_closed_form_and_reconstructs() {
        // 2 x 2: lambda = (a + c)/2 +- sqrt(((a - c)/2)^2 + b^2).
        let (a, b, c) = (3.0, 1.5, -1.0);
        let (l, _) = jacobi_eigen(&[[a, b], [b, c]]);
        let m = 0.5 * (a + c);
        let r = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        let (lo, hi) = (l[0].min(l[1]), l[0].max(l[1]));
        assert!(close(lo, m - r, 1e-14) && close(hi, m + r, 1e-14));
        // 4 x 4: A = V diag(l) V^T.
        let a4 = spd4();
        let (l, v) = jacobi_eigen(&a4);
        for i in 0..4 {
            for j in 0..4 {
                let s: f64 = (0..4).map(|k| v[i][k] * l[k] * v[j][k]).sum();
                assert!(close(s, a4[i][j], 1e-12));
            }
        }
    }

    #[test]
    fn singular_values_of_known_matrix() {
        // diag(3, 0.5) rotated on both sides has singular values 3 and 0.5.
        let u = rotation_about([0.0, 0.0, 1.0], 0.4);
        let v = rotation_about([1.0, 1.0, 0.0], -0.9);
        let s = [[3.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1e-3]];
        let j = mat_mul(&mat_mul(&u, &s), &transpose(&v));
        assert!(close(smallest_singular_value(&j), 1e-3, 1e-9));
        let (sv, _) = singular_values(&j);
        let mut sorted = sv;
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!(close(sorted[1], 0.5, 1e-12) && close(sorted[2], 3.0, 1e-12));
        // A wide 2 x 3 rank-one matrix.
        assert!(smallest_singular_value(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]]) < 1e-7);
    }
}

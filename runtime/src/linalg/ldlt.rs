//! `A = L D L^T` of a symmetric positive definite matrix, without pivoting, with a relative
//! pivot test: the factorisation behind every `M^-1` and `Lambda = (J M^-1 J^T)^-1` of the
//! controllers (Golub & Van Loan, *Matrix Computations*, section 4.1, the `L D L^T`
//! factorisation, column by column).
//!
//! Matrices are `K x K`, row-major `[[f64; K]; K]`; only the lower triangle is read.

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
/// `d_j = a_jj - sum_{k<j} l_jk^2 d_k`, `l_ij = (a_ij - sum_{k<j} l_ik l_jk d_k) / d_j` for
/// `i > j`. Only the lower triangle of `A` is read. A pivot `d_i <= tolerance * max_i A_ii`
/// (or NaN) fails the factorisation: a rank-deficient `J M^-1 J^T` at a singularity gives
/// pivots at the rounding level, not exact zeros.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const K: usize> {
    /// Strictly lower part of `L` (`K x K`; the unit diagonal and upper part are not
    /// stored/used).
    pub l: [[f64; K]; K],
    /// The pivots `D` (`K`).
    pub d: [f64; K],
}

impl<const K: usize> Ldlt<K> {
    /// Factor `a` (`K x K`, symmetric, lower triangle read) with the relative pivot
    /// `tolerance`.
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

    /// Solve `A x = b` (`b`: `K`, result `K`): `L y = b` forward, `z = D^-1 y`, `L^T x = z`
    /// backward.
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

    /// The inverse `A^-1` (`K x K`, symmetric): one solve per unit vector, then symmetrised,
    /// `(X + X^T) / 2`, against rounding.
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

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::linalg::{mat_mul, mat_vec, transpose};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// `B^T B + I` for a fixed `B`: symmetric positive definite, 4 x 4.
    pub(in crate::linalg) fn spd4() -> [[f64; 4]; 4] {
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
}

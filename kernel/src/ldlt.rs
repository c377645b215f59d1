//! A tiny fixed-size `L D L^T` for the [`Robot`](crate::Robot) trait's default `M^-1` and
//! forward dynamics: no allocation, no panic, the pivot test of the generated kernels.
//!
//! Generated robots override those methods with unrolled kernels; this is the fallback for a
//! hand-written `Robot` (and the independent route the tests compare the generated factors
//! with). Dense `D^3 / 6` work, row-major arrays.

// Factorisations index by row and column on purpose; every loop runs over const dimensions.
#![allow(clippy::needless_range_loop)]

use crate::{KernelError, RELATIVE_PIVOT_TOLERANCE};

/// `A = L D L^T` of a symmetric `D x D` matrix (its lower triangle is read), `L` unit lower
/// triangular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const D: usize> {
    /// `L` below the diagonal (`l[i][k]`, `k < i`); the diagonal and above are not used.
    pub l: [[f64; D]; D],
    /// The pivots `d_i`.
    pub d: [f64; D],
}

impl<const D: usize> Ldlt<D> {
    /// Factor `a`, reading its lower triangle.
    ///
    /// # Errors
    /// [`KernelError::NotPositiveDefinite`] `{ index }` for the first pivot that is NaN or at
    /// or below [`RELATIVE_PIVOT_TOLERANCE`] times the largest pivot (the test of the generated
    /// Lambda, `M^-1` and forward-dynamics kernels).
    pub fn factor(a: &[[f64; D]; D]) -> Result<Ldlt<D>, KernelError> {
        let mut l = [[0.0; D]; D];
        let mut d = [0.0; D];
        // w[i][k] = l[i][k] d[k]
        let mut w = [[0.0; D]; D];
        for j in 0..D {
            let mut djj = a[j][j];
            for k in 0..j {
                djj -= w[j][k] * l[j][k];
            }
            d[j] = djj;
            let inv = 1.0 / djj;
            for i in j + 1..D {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= w[i][k] * l[j][k];
                }
                w[i][j] = s;
                l[i][j] = s * inv;
            }
        }
        let scale = d.iter().fold(0.0_f64, |m, &x| m.max(x));
        for (index, &p) in d.iter().enumerate() {
            if p.is_nan() || p <= RELATIVE_PIVOT_TOLERANCE * scale {
                return Err(KernelError::NotPositiveDefinite { index });
            }
        }
        Ok(Ldlt { l, d })
    }

    /// `A^-1 b`.
    pub fn solve(&self, b: &[f64; D]) -> [f64; D] {
        let mut x = *b;
        for i in 0..D {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
        }
        for i in 0..D {
            x[i] /= self.d[i];
        }
        for i in (0..D).rev() {
            for k in i + 1..D {
                x[i] -= self.l[k][i] * x[k];
            }
        }
        x
    }

    /// `A^-1 = L^-T D^-1 L^-1`, symmetric (the upper triangle computed, mirrored).
    pub fn inverse(&self) -> [[f64; D]; D] {
        // X = L^-1, unit lower triangular, by forward substitution on the identity.
        let mut x = [[0.0; D]; D];
        for c in 0..D {
            x[c][c] = 1.0;
            for i in c + 1..D {
                let mut s = 0.0;
                for k in c..i {
                    s -= self.l[i][k] * x[k][c];
                }
                x[i][c] = s;
            }
        }
        let mut inv = [[0.0; D]; D];
        for r in 0..D {
            for c in r..D {
                let mut s = 0.0;
                for k in c..D {
                    s += x[k][r] / self.d[k] * x[k][c];
                }
                inv[r][c] = s;
                inv[c][r] = s;
            }
        }
        inv
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: [[f64; 3]; 3] = [[4.0, 2.0, 0.4], [2.0, 5.0, 1.0], [0.4, 1.0, 3.0]];

    #[test]
    fn inverse_times_matrix_is_the_identity_and_solve_agrees() {
        let f = Ldlt::factor(&A).unwrap();
        let inv = f.inverse();
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3).map(|k| A[i][k] * inv[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-14, "({i},{j}) {p}");
            }
        }
        let b = [1.0, -2.0, 0.5];
        let x = f.solve(&b);
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| A[i][k] * x[k]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn singular_indefinite_and_nan_matrices_are_refused() {
        let singular = [[1.0, 1.0], [1.0, 1.0]];
        assert_eq!(
            Ldlt::factor(&singular),
            Err(KernelError::NotPositiveDefinite { index: 1 })
        );
        let indefinite = [[-1.0, 0.0], [0.0, 1.0]];
        assert_eq!(
            Ldlt::factor(&indefinite),
            Err(KernelError::NotPositiveDefinite { index: 0 })
        );
        let nan = [[f64::NAN, 0.0], [0.0, 1.0]];
        assert!(Ldlt::factor(&nan).is_err());
    }
}

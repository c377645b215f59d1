//! Symmetric eigen-decomposition by the cyclic Jacobi method, and singular values through it:
//! the one eigen-solver of the project (the controllers' `sigma_min(J)` for damping schedules
//! and singular-direction removal; `vjoint check`'s singularity search on runtime-sized
//! matrices through [`jacobi_eigen_in_place`]). One algorithm, written once over a small
//! storage trait, so that fixed sizes keep const loops and run-time sizes use slices.
//!
//! Golub & Van Loan, *Matrix Computations*, section 8.5 (the symmetric Jacobi method; the
//! rotation of Algorithm 8.5.1, swept row by row as in the cyclic-by-row Algorithm 8.5.3).
//! Each rotation in the `(p, q)` plane zeroes `a_pq` with `tau = (a_qq - a_pp) / (2 a_pq)`,
//! `t = sign(tau) / (|tau| + sqrt(1 + tau^2))` (the smaller root, so `|theta| <= pi/4`),
//! `c = 1 / sqrt(1 + t^2)`, `s = t c`; `A <- J^T A J`, `V <- V J`. Convergence is quadratic.
//!
//! One stopping rule: a sweep starts only while `off(A)^2 > JACOBI_STOP * diag(A)^2`, with
//! `off(A)^2 = sum_{i<j} a_ij^2` and `diag(A)^2 = sum_i a_ii^2` (relative, so the result does
//! not depend on the matrix's scale), at most [`JACOBI_MAX_SWEEPS`] sweeps.

use super::products::mat_mat_t;

/// The stopping ratio: sweeps stop once `sum_{i<j} a_ij^2 <= JACOBI_STOP * sum_i a_ii^2`, i.e.
/// the strict upper triangle's Frobenius norm is at most `1e-16` times the diagonal's (the
/// rounding level: the next sweep could not reduce it).
pub const JACOBI_STOP: f64 = 1e-32;

/// The most sweeps [`jacobi_eigen_in_place`] makes (a handful suffice at the rounding level
/// for `n <= 10`; the bound only ends a loop on a pathological input).
pub const JACOBI_MAX_SWEEPS: usize = 64;

/// The slices given to [`jacobi_eigen_in_place`] do not hold `n x n` entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShapeMismatch {
    /// The dimension asked for.
    pub n: usize,
    /// Length of the matrix slice.
    pub a_len: usize,
    /// Length of the eigenvector slice.
    pub v_len: usize,
}

/// Square storage the one Jacobi algorithm ([`cyclic_jacobi`]) runs on: const-size arrays
/// (the controllers; the dimension is a constant after monomorphisation, so loops unroll and
/// indices need no checks) and row-major slices (sizes known only at run time).
trait Square {
    /// The dimension `n` of the `n x n` matrix.
    fn dim(&self) -> usize;
    /// Entry `(i, j)`, `i, j < n`.
    fn at(&self, i: usize, j: usize) -> f64;
    /// Set entry `(i, j)`, `i, j < n`.
    fn set(&mut self, i: usize, j: usize, x: f64);
}

impl<const K: usize> Square for [[f64; K]; K] {
    #[inline(always)]
    fn dim(&self) -> usize {
        K
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[i][j]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, x: f64) {
        self[i][j] = x;
    }
}

/// A row-major `n x n` slice (`data.len() == n * n`, checked by the constructor's caller).
struct RowMajor<'a> {
    n: usize,
    data: &'a mut [f64],
}

impl Square for RowMajor<'_> {
    #[inline(always)]
    fn dim(&self) -> usize {
        self.n
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.n + j]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, x: f64) {
        self.data[i * self.n + j] = x;
    }
}

/// The cyclic Jacobi method on `a` (`n x n`, symmetric, both triangles), eigenvectors into
/// `v` (`n x n`, same `n`; set to the identity first). Returns the sweeps made.
#[inline(always)]
fn cyclic_jacobi<S: Square>(a: &mut S, v: &mut S) -> usize {
    let n = a.dim();
    for i in 0..n {
        for j in 0..n {
            v.set(i, j, if i == j { 1.0 } else { 0.0 });
        }
    }
    let mut sweeps = 0;
    while sweeps < JACOBI_MAX_SWEEPS {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += a.at(i, i) * a.at(i, i);
            for j in (i + 1)..n {
                off += a.at(i, j) * a.at(i, j);
            }
        }
        if !(off > JACOBI_STOP * diag) {
            break;
        }
        sweeps += 1;
        for p in 0..n {
            for q in (p + 1)..n {
                rotate(a, v, p, q);
            }
        }
    }
    sweeps
}

/// One Jacobi rotation in the `(p, q)` plane, zeroing `a_pq` (Golub & Van Loan, Algorithm
/// 8.5.1): `A <- J^T A J` (columns, then rows), `V <- V J`.
#[inline(always)]
fn rotate<S: Square>(a: &mut S, v: &mut S, p: usize, q: usize) {
    let n = a.dim();
    let apq = a.at(p, q);
    if apq == 0.0 {
        return;
    }
    let tau = (a.at(q, q) - a.at(p, p)) / (2.0 * apq);
    let t = if tau >= 0.0 {
        1.0 / (tau + libm::sqrt(1.0 + tau * tau))
    } else {
        -1.0 / (-tau + libm::sqrt(1.0 + tau * tau))
    };
    let c = 1.0 / libm::sqrt(1.0 + t * t);
    let s = t * c;
    for k in 0..n {
        let akp = a.at(k, p);
        let akq = a.at(k, q);
        a.set(k, p, c * akp - s * akq);
        a.set(k, q, s * akp + c * akq);
    }
    for k in 0..n {
        let apk = a.at(p, k);
        let aqk = a.at(q, k);
        a.set(p, k, c * apk - s * aqk);
        a.set(q, k, s * apk + c * aqk);
    }
    for k in 0..n {
        let vkp = v.at(k, p);
        let vkq = v.at(k, q);
        v.set(k, p, c * vkp - s * vkq);
        v.set(k, q, s * vkp + c * vkq);
    }
}

/// Cyclic Jacobi on a symmetric `n x n` matrix held row-major in `a` (`n * n` entries, both
/// triangles, kept symmetric by the sweeps), with the eigenvectors written to `v` (`n * n`,
/// row-major; its previous content is overwritten with the identity first): the same
/// algorithm and stopping rule as [`jacobi_eigen`], for sizes known only at run time.
///
/// On return the diagonal of `a` holds the eigenvalues (`lambda_k = a[k * n + k]`, unsorted)
/// and column `k` of `v` the matching unit eigenvector: `A v_k = lambda_k v_k`. Returns the
/// sweeps made. Allocation-free and panic-free (`no_std`). A NaN entry stops the sweeps at
/// once (the stopping test fails on NaN).
///
/// # Errors
/// [`ShapeMismatch`] unless `a` and `v` both hold exactly `n * n` entries (nothing is changed).
pub fn jacobi_eigen_in_place(
    n: usize,
    a: &mut [f64],
    v: &mut [f64],
) -> Result<usize, ShapeMismatch> {
    match n.checked_mul(n) {
        Some(nn) if nn == a.len() && nn == v.len() => {}
        _ => {
            return Err(ShapeMismatch {
                n,
                a_len: a.len(),
                v_len: v.len(),
            });
        }
    }
    let mut a = RowMajor { n, data: a };
    let mut v = RowMajor { n, data: v };
    Ok(cyclic_jacobi(&mut a, &mut v))
}

/// Eigenvalues and eigenvectors of a symmetric `K x K` matrix (both triangles read) by the
/// cyclic Jacobi method (the algorithm of [`jacobi_eigen_in_place`], on a copy). Returns
/// `(lambda, v)`: `lambda` (`K`, unsorted) and `v` (`K x K`) with `A v_k = lambda_k v_k`
/// where `v_k` is COLUMN `k` of `v`.
pub fn jacobi_eigen<const K: usize>(a: &[[f64; K]; K]) -> ([f64; K], [[f64; K]; K]) {
    let mut a = *a;
    let mut v = [[0.0; K]; K];
    cyclic_jacobi(&mut a, &mut v);
    let mut lambda = [0.0; K];
    for (i, l) in lambda.iter_mut().enumerate() {
        *l = a[i][i];
    }
    (lambda, v)
}

/// Singular values of `J` (`R x C`), as the square roots of the eigenvalues of `J J^T`
/// (`R x R`; negative rounding-level eigenvalues clamp to 0): `(sigma, u)` with `sigma` (`R`,
/// unsorted) and the left singular vectors `u_k` as the columns of `u` (`R x R`).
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
    use crate::linalg::ldlt::tests::spd4;
    use crate::linalg::{mat_mul, rotation_about, transpose};
    use std::vec;
    use std::vec::Vec;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    fn sorted<const K: usize>(mut l: [f64; K]) -> [f64; K] {
        l.sort_by(f64::total_cmp);
        l
    }

    /// An orthogonal 6 x 6 matrix: a product of Givens rotations in every plane.
    fn orthogonal6() -> [[f64; 6]; 6] {
        let mut q = [[0.0; 6]; 6];
        for (i, row) in q.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        let mut angle = 0.3_f64;
        for p in 0..6 {
            for r in (p + 1)..6 {
                let mut g = [[0.0; 6]; 6];
                for (i, row) in g.iter_mut().enumerate() {
                    row[i] = 1.0;
                }
                let (s, c) = angle.sin_cos();
                g[p][p] = c;
                g[r][r] = c;
                g[p][r] = -s;
                g[r][p] = s;
                q = mat_mul(&q, &g);
                angle += 0.37;
            }
        }
        q
    }

    /// `Q diag(spectrum) Q^T`.
    fn with_spectrum(spectrum: [f64; 6]) -> [[f64; 6]; 6] {
        let q = orthogonal6();
        let mut qd = q;
        for row in qd.iter_mut() {
            for (x, &l) in row.iter_mut().zip(spectrum.iter()) {
                *x *= l;
            }
        }
        mat_mul(&qd, &transpose(&q))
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
    fn jacobi_recovers_a_known_spectrum_with_repeats_and_zeros() {
        // Spread over eight orders of magnitude, a double eigenvalue, a zero and a negative one.
        let spectrum = [4.0, 2.5, 2.5, 1e-8, 0.0, -0.75];
        let a = with_spectrum(spectrum);
        let (l, v) = jacobi_eigen(&a);
        let (got, want) = (sorted(l), sorted(spectrum));
        for k in 0..6 {
            assert!(close(got[k], want[k], 1e-14), "{got:?} vs {want:?}");
        }
        // Orthonormal eigenvectors, A v_k = lambda_k v_k.
        let vtv = mat_mul(&transpose(&v), &v);
        for i in 0..6 {
            for j in 0..6 {
                assert!(close(vtv[i][j], if i == j { 1.0 } else { 0.0 }, 1e-14));
            }
            for k in 0..6 {
                let av: f64 = (0..6).map(|c| a[i][c] * v[c][k]).sum();
                assert!(close(av, l[k] * v[i][k], 1e-14));
            }
        }
    }

    #[test]
    fn slice_core_is_the_const_solver_and_stops_by_its_rule() {
        let spectrum = [3.0, 1.0, 0.5, 0.25, 1e-3, 1e-6];
        let a = with_spectrum(spectrum);
        let (l, v) = jacobi_eigen(&a);
        // The runtime-sized route (a Vec of n * n, as `vjoint check` uses it) gives the same
        // numbers bit for bit: one solver.
        let n = 6;
        let mut flat: Vec<f64> = a.iter().flatten().copied().collect();
        let mut vecs = vec![7.0; n * n];
        let sweeps = jacobi_eigen_in_place(n, &mut flat, &mut vecs).unwrap();
        for k in 0..n {
            assert_eq!(flat[k * n + k], l[k]);
            for r in 0..n {
                assert_eq!(vecs[r * n + k], v[r][k]);
            }
        }
        // Quadratic convergence: a handful of sweeps, and the stopping rule holds on return.
        assert!((2..=10).contains(&sweeps), "{sweeps} sweeps");
        let off: f64 = (0..n)
            .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
            .map(|(i, j)| flat[i * n + j] * flat[i * n + j])
            .sum();
        let diag: f64 = (0..n).map(|i| flat[i * n + i] * flat[i * n + i]).sum();
        assert!(off <= JACOBI_STOP * diag);
        // Scale invariance of the rule: 1e6 A takes the same sweeps, eigenvalues scale.
        let mut big: Vec<f64> = a.iter().flatten().map(|x| 1e6 * x).collect();
        assert_eq!(jacobi_eigen_in_place(n, &mut big, &mut vecs), Ok(sweeps));
        for k in 0..n {
            assert!(close(big[k * n + k], 1e6 * l[k], 1e-8));
        }
    }

    #[test]
    fn slice_core_refuses_wrong_shapes_and_stops_on_nan_or_zero() {
        let mut a = [1.0, 2.0, 2.0];
        let mut v = [0.0; 4];
        let before = a;
        assert_eq!(
            jacobi_eigen_in_place(2, &mut a, &mut v),
            Err(ShapeMismatch {
                n: 2,
                a_len: 3,
                v_len: 4
            })
        );
        assert_eq!(a, before);
        assert_eq!(jacobi_eigen_in_place(0, &mut [], &mut []), Ok(0));
        assert!(jacobi_eigen_in_place(usize::MAX, &mut [], &mut []).is_err());
        let mut zero = [0.0; 9];
        let mut v = [0.0; 9];
        assert_eq!(jacobi_eigen_in_place(3, &mut zero, &mut v), Ok(0));
        assert_eq!(v, [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let mut nan = [1.0, f64::NAN, f64::NAN, 1.0];
        let mut v = [0.0; 4];
        assert_eq!(jacobi_eigen_in_place(2, &mut nan, &mut v), Ok(0));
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
        let sorted = sorted(sv);
        assert!(close(sorted[1], 0.5, 1e-12) && close(sorted[2], 3.0, 1e-12));
        // A wide 2 x 3 rank-one matrix.
        assert!(smallest_singular_value(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]]) < 1e-7);
    }
}

//! Vector norms and finiteness checks (the controllers' input and output tests).
//!
//! A vector of length `K` is `[f64; K]`, a matrix `R x C` is `[[f64; C]; R]`.

use super::products::dot;

/// Largest absolute entry, the infinity norm `max_k |a_k|`, of a `K`-vector (0 for an empty
/// one; NaN entries are ignored).
pub fn max_abs<const K: usize>(a: &[f64; K]) -> f64 {
    a.iter().fold(0.0_f64, |m, &x| m.max(libm::fabs(x)))
}

/// Euclidean norm `sqrt(a . a)` of a `K`-vector (no scaling against overflow: the entries
/// here are joint and task quantities of order one).
pub fn norm<const K: usize>(a: &[f64; K]) -> f64 {
    libm::sqrt(dot(a, a))
}

/// Whether every entry of a `K`-vector is finite (neither NaN nor infinite), by
/// [`finite_residue`] in one branch-free pass.
pub fn all_finite<const K: usize>(a: &[f64; K]) -> bool {
    finite_residue(a) == 0.0
}

/// Whether every entry of an `R x C` matrix is finite.
pub fn all_finite_mat<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> bool {
    a.iter().fold(0.0, |s, row| s + finite_residue(row)) == 0.0
}

/// [`vjoint_kernel::finite_residue`] of an array: zero when every entry is finite, NaN
/// otherwise (the generated steps check their inputs with the same function).
#[inline]
pub fn finite_residue<const K: usize>(a: &[f64; K]) -> f64 {
    vjoint_kernel::finite_residue(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_of_known_vectors() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        assert_eq!(max_abs(&[1.0, -7.0, 3.0]), 7.0);
        assert_eq!(max_abs(&[f64::NAN, -2.0]), 2.0);
        assert_eq!(max_abs::<0>(&[]), 0.0);
    }

    #[test]
    fn finiteness_rejects_nan_and_infinity() {
        assert!(all_finite(&[0.0, -1e300, 5.0]));
        assert!(!all_finite(&[0.0, f64::NAN]));
        assert!(!all_finite(&[f64::NEG_INFINITY]));
        assert!(all_finite_mat(&[[1.0, 2.0], [3.0, 4.0]]));
        assert!(!all_finite_mat(&[[1.0, 2.0], [f64::INFINITY, 4.0]]));
    }
}

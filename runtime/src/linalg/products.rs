//! Products of row-major const-generic matrices and vectors.
//!
//! A matrix `R x C` is `[[f64; C]; R]` (`R` rows of `C` entries), a vector of length `K` is
//! `[f64; K]`. Every product is the textbook sum `(A B)_ij = sum_k A_ik B_kj`, accumulated in
//! index order (no blocking, no fused multiply-add), so results are reproducible bit for bit.

/// Matrix-vector product `y = A x`, `y_i = sum_j A_ij x_j`; `a`: `R x C`, `x`: `C`, result `R`.
pub fn mat_vec<const R: usize, const C: usize>(a: &[[f64; C]; R], x: &[f64; C]) -> [f64; R] {
    let mut out = [0.0; R];
    for (o, row) in out.iter_mut().zip(a.iter()) {
        *o = dot(row, x);
    }
    out
}

/// Transposed matrix-vector product `y = A^T x`, `y_j = sum_i A_ij x_i`; `a`: `R x C`, `x`:
/// `R`, result `C`.
pub fn mat_t_vec<const R: usize, const C: usize>(a: &[[f64; C]; R], x: &[f64; R]) -> [f64; C] {
    let mut out = [0.0; C];
    for (row, &xi) in a.iter().zip(x.iter()) {
        for (o, &aij) in out.iter_mut().zip(row.iter()) {
            *o += aij * xi;
        }
    }
    out
}

/// Matrix product `A B`, `(A B)_ij = sum_k A_ik B_kj`; `a`: `R x K`, `b`: `K x C`, result
/// `R x C`.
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

/// Transpose, `(A^T)_ji = A_ij`; `a`: `R x C`, result `C x R`.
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

/// Gram matrix `A A^T`, `(A A^T)_ij = a_i . a_j` over the rows `a_i` of `a`; `a`: `R x C`,
/// result `R x R` (symmetric positive semi-definite).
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

/// Dot product `a . b = sum_k a_k b_k` of two `K`-vectors.
pub fn dot<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| x * y).sum()
}

/// 3 x 3 matrix product `A B` (with rotations: the composition, `b` applied first).
pub fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    mat_mul(a, b)
}

/// `A B^T` for 3 x 3 matrices, `(A B^T)_ij = sum_k A_ik B_jk` (with rotations: the relative
/// rotation `R_a R_b^T`).
pub fn mat3_mul_t(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_index_formulas() {
        let a = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let b = [[1.0, -1.0], [0.5, 2.0], [-3.0, 0.25]];
        let ab = mat_mul(&a, &b);
        for i in 0..2 {
            for j in 0..2 {
                let s: f64 = (0..3).map(|k| a[i][k] * b[k][j]).sum();
                assert!((ab[i][j] - s).abs() <= 1e-15);
            }
        }
        let x = [1.0, -2.0, 0.5];
        assert_eq!(mat_vec(&a, &x), [1.0 - 4.0 + 1.5, 4.0 - 10.0 + 3.0]);
        let y = [2.0, -1.0];
        assert_eq!(mat_t_vec(&a, &y), [2.0 - 4.0, 4.0 - 5.0, 6.0 - 6.0]);
        let at = transpose(&a);
        assert_eq!(at, [[1.0, 4.0], [2.0, 5.0], [3.0, 6.0]]);
        assert_eq!(mat_mat_t(&a), mat_mul(&a, &at));
    }

    #[test]
    fn mat3_mul_t_is_the_product_with_the_transpose() {
        let a = [[1.0, 2.0, -1.0], [0.5, 0.0, 3.0], [2.0, -2.0, 1.0]];
        let b = [[0.0, 1.0, 4.0], [-1.0, 2.0, 0.5], [3.0, 1.0, -2.0]];
        assert_eq!(mat3_mul_t(&a, &b), mat_mul(&a, &transpose(&b)));
        assert_eq!(mat3_mul(&a, &b), mat_mul(&a, &b));
    }
}

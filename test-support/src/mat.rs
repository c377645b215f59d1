//! Comparisons of faer matrices (feature `faer`), for the reference's tests and the kernels'
//! comparisons with it.

use faer::Mat;

/// Largest absolute entry difference of two equally sized matrices.
pub fn max_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!(
        (a.nrows(), a.ncols()),
        (b.nrows(), b.ncols()),
        "shape mismatch"
    );
    let mut worst = 0.0_f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    worst
}

/// Largest absolute entry of a matrix.
pub fn max_abs(a: &Mat<f64>) -> f64 {
    max_diff(a, &Mat::zeros(a.nrows(), a.ncols()))
}

/// Smallest singular value (faer's SVD).
pub fn min_singular_value(a: &Mat<f64>) -> f64 {
    let s = a.singular_values().expect("svd converges");
    s.into_iter().fold(f64::INFINITY, f64::min)
}

/// The infinity norm (largest absolute row sum); with the norm of the inverse, a condition
/// number bound (`cond(A) <= |A| |A^-1|`).
pub fn norm_inf(a: &Mat<f64>) -> f64 {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

//! Conversions between faer matrices and row-major nested `Vec`s (the CLI's JSON form).

use faer::Mat;

/// Row-major copy of `m`: `out[i][j] = m[(i, j)]`.
pub fn to_rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Matrix from row-major rows (all of equal length; an empty slice gives a 0 x 0 matrix).
///
/// # Panics
/// If the rows have different lengths.
pub fn from_rows(rows: &[Vec<f64>]) -> Mat<f64> {
    let ncols = rows.first().map_or(0, Vec::len);
    assert!(rows.iter().all(|r| r.len() == ncols), "ragged rows");
    Mat::from_fn(rows.len(), ncols, |i, j| rows[i][j])
}

/// Column vector (`v.len()` x 1) from a slice.
pub fn column(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}

/// The entries of a column vector (`m.ncols()` must be 1).
pub fn to_vec(m: &Mat<f64>) -> Vec<f64> {
    assert_eq!(m.ncols(), 1, "not a column vector");
    (0..m.nrows()).map(|i| m[(i, 0)]).collect()
}

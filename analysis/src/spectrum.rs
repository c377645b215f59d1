//! Singular values of small runtime-sized matrices, for the singularity analysis and the
//! coverage check: `J J^T`, its symmetric eigendecomposition by the project's one Jacobi solver,
//! and the extreme singular values. Kept apart so that the analysis (`crate::singular`) and the
//! coverage verdict (`crate::coverage`, which runs the analysis) both read it without importing
//! each other.

use vjoint_runtime::linalg;

/// Relative threshold below which a singular value counts as zero.
pub const RANK_TOLERANCE: f64 = 1e-6;

/// Eigenvalues (ascending) and eigenvectors (columns, in the same order) of a small symmetric
/// matrix (`n` rows of `n`, both triangles read): the runtime's cyclic Jacobi solver
/// ([`linalg::jacobi_eigen_in_place`], the project's one eigen-solver, with its relative
/// stopping rule) on a runtime-sized copy. A ragged input (a row not of length `n`) gives
/// empty results.
pub fn symmetric_eigen(a: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let mut flat: Vec<f64> = a.iter().flatten().copied().collect();
    let mut v = vec![0.0; n * n];
    if a.iter().any(|row| row.len() != n)
        || linalg::jacobi_eigen_in_place(n, &mut flat, &mut v).is_err()
    {
        return (Vec::new(), Vec::new());
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| flat[i * n + i].total_cmp(&flat[j * n + j]));
    let values = order.iter().map(|&i| flat[i * n + i]).collect();
    let vectors = (0..n)
        .map(|r| order.iter().map(|&i| v[r * n + i]).collect())
        .collect();
    (values, vectors)
}

/// `J J^T` (rows x rows) of `j` (rows x cols).
pub fn gram(j: &[Vec<f64>]) -> Vec<Vec<f64>> {
    j.iter()
        .map(|a| {
            j.iter()
                .map(|b| a.iter().zip(b).map(|(x, y)| x * y).sum())
                .collect()
        })
        .collect()
}

/// Smallest singular value of `j` (rows x cols) and the matching left singular vector.
pub fn smallest_singular(j: &[Vec<f64>]) -> (f64, Vec<f64>) {
    let (values, vectors) = symmetric_eigen(&gram(j));
    let u = vectors.iter().map(|row| row[0]).collect();
    (values.first().copied().unwrap_or(0.0).max(0.0).sqrt(), u)
}

/// Largest singular value of `j` (rows x cols).
pub fn largest_singular(j: &[Vec<f64>]) -> f64 {
    let (values, _) = symmetric_eigen(&gram(j));
    values.last().copied().unwrap_or(0.0).max(0.0).sqrt()
}

//! Operational-space quantities (Khatib, "A unified approach for motion and force control of
//! robot manipulators: the operational space formulation", IEEE J. Robotics and Automation,
//! 1987): the task-space inertia `Lambda = (J M^-1 J^T)^-1`, the dynamically consistent
//! inverse `Jbar = M^-1 J^T Lambda`, the null-space projector `N = I - Jbar J`, and the
//! weighted inverse `W^-1 J^T (J W^-1 J^T)^-1` of resolved-rate control.
//!
//! Every inverse goes through faer's Cholesky (`LL^T`) factorisation. A symmetric matrix `A`
//! counts as singular when a pivot `L_ii^2` is at most
//! `vjoint_kernel::RELATIVE_PIVOT_TOLERANCE * max_i A_ii` (the project's one tolerance): a plain arm at an exact singularity gives
//! rounding-level pivots, not exact zeros.

use std::fmt;

use faer::linalg::solvers::Llt;
use faer::prelude::*;
use faer::{Mat, Side};
use vjoint_model::Model;

use crate::crba::mass_matrix;
use crate::jacobian::task_jacobian;

// A pivot `L_ii^2` of the Cholesky factor at most this fraction of the largest diagonal entry
// counts as zero: the project's one tolerance, shared with the generated kernels and the
// runtime's solves.
use vjoint_kernel::RELATIVE_PIVOT_TOLERANCE;

/// Failure of an inverse, in the style of faer's `LltError`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InverseError {
    /// The joint-space matrix (`M`, or the weight `W`) is not positive definite: Cholesky
    /// failed at pivot `index` (a non-positive weight for the diagonal variant).
    NotPositiveDefinite {
        /// Index of the failing pivot / weight.
        index: usize,
    },
    /// `J M^-1 J^T` (or `J W^-1 J^T`) is not numerically positive definite: the task Jacobian
    /// has lost rank. `row` is the index of the first pivot at or below the relative tolerance.
    RankDeficient {
        /// Index of the first (numerically) zero pivot, in task-row order.
        row: usize,
    },
}

impl fmt::Display for InverseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InverseError::NotPositiveDefinite { index } => {
                write!(f, "matrix is not positive definite (pivot {index})")
            }
            InverseError::RankDeficient { row } => write!(
                f,
                "J M^-1 J^T is not numerically positive definite (pivot {row}): the task \
                 Jacobian is rank deficient"
            ),
        }
    }
}

impl std::error::Error for InverseError {}

/// Cholesky of a symmetric matrix with the relative pivot test; `on_fail` builds the error.
fn checked_llt(a: &Mat<f64>, on_fail: fn(usize) -> InverseError) -> Result<Llt<f64>, InverseError> {
    let n = a.nrows();
    let sym = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let max_diag = (0..n).map(|i| sym[(i, i)]).fold(0.0_f64, f64::max);
    // The first pivot at or below the tolerance among the leading `k` of a factor.
    let first_small = |llt: &Llt<f64>, k: usize| {
        let l = llt.L();
        (0..k).find(|&i| l[(i, i)] * l[(i, i)] <= RELATIVE_PIVOT_TOLERANCE * max_diag)
    };
    match sym.llt(Side::Lower) {
        Ok(llt) => match first_small(&llt, n) {
            Some(i) => Err(on_fail(i)),
            None => Ok(llt),
        },
        Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
            // Pivots before `index` were positive, but one of them may already be below the
            // tolerance: report the first such pivot (its leading block factors), as the
            // error's doc promises.
            let lead = sym.as_ref().submatrix(0, 0, index, index).to_owned();
            let earlier = lead
                .llt(Side::Lower)
                .ok()
                .and_then(|l| first_small(&l, index));
            Err(on_fail(earlier.unwrap_or(index)))
        }
    }
}

/// Inverse of a symmetric positive definite matrix by Cholesky, with the relative pivot test;
/// a singular matrix gives [`InverseError::RankDeficient`]. Result symmetrised.
pub fn spd_inverse(a: &Mat<f64>) -> Result<Mat<f64>, InverseError> {
    let n = a.nrows();
    let llt = checked_llt(a, |row| InverseError::RankDeficient { row })?;
    let inv = llt.solve(Mat::<f64>::identity(n, n));
    Ok(Mat::from_fn(n, n, |i, j| 0.5 * (inv[(i, j)] + inv[(j, i)])))
}

/// `M^-1 J^T` ((n+v) x m) by a Cholesky solve; `j`: m x (n+v), `m`: (n+v) x (n+v).
fn mass_inverse_jt(j: &Mat<f64>, m: &Mat<f64>) -> Result<Mat<f64>, InverseError> {
    let llt = checked_llt(m, |index| InverseError::NotPositiveDefinite { index })?;
    Ok(llt.solve(j.transpose()))
}

/// Task-space inertia `Lambda = (J M^-1 J^T)^-1`, m x m, from a task Jacobian `j`
/// (m x (n+v)) and a mass matrix `m` ((n+v) x (n+v)).
pub fn lambda_from(j: &Mat<f64>, m: &Mat<f64>) -> Result<Mat<f64>, InverseError> {
    let minv_jt = mass_inverse_jt(j, m)?;
    spd_inverse(&(j * &minv_jt))
}

/// Task-space inertia `Lambda(q) = (J M^-1 J^T)^-1` (m x m) of the model's task rows at `q`
/// (length `n + v`). Errors with [`InverseError::RankDeficient`] at a singularity of the
/// (augmented) task Jacobian.
pub fn lambda(model: &Model, q: &[f64]) -> Result<Mat<f64>, InverseError> {
    lambda_from(&task_jacobian(model, q), &mass_matrix(model, q))
}

/// The dynamically consistent inverse and its companions at one configuration.
#[derive(Debug, Clone)]
pub struct OperationalSpace {
    /// Task Jacobian `J`, m x (n+v).
    pub jacobian: Mat<f64>,
    /// Mass matrix `M`, (n+v) x (n+v).
    pub mass: Mat<f64>,
    /// `Lambda = (J M^-1 J^T)^-1`, m x m.
    pub lambda: Mat<f64>,
    /// `Jbar = M^-1 J^T Lambda`, (n+v) x m.
    pub jbar: Mat<f64>,
    /// `N = I - Jbar J`, (n+v) x (n+v).
    pub nullspace: Mat<f64>,
}

/// `Lambda`, `Jbar = M^-1 J^T Lambda` and `N = I - Jbar J` from `j` (m x (n+v)) and `m`.
pub fn operational_space_from(
    j: &Mat<f64>,
    m: &Mat<f64>,
) -> Result<OperationalSpace, InverseError> {
    let minv_jt = mass_inverse_jt(j, m)?;
    let lambda = spd_inverse(&(j * &minv_jt))?;
    let jbar = &minv_jt * &lambda;
    let nullspace = nullspace_projector(&jbar, j);
    Ok(OperationalSpace {
        jacobian: j.clone(),
        mass: m.clone(),
        lambda,
        jbar,
        nullspace,
    })
}

/// [`OperationalSpace`] of the model's task at `q` (length `n + v`).
pub fn operational_space(model: &Model, q: &[f64]) -> Result<OperationalSpace, InverseError> {
    operational_space_from(&task_jacobian(model, q), &mass_matrix(model, q))
}

/// Null-space projector `N = I - Jbar J`, (n+v) x (n+v); `jbar`: (n+v) x m, `j`: m x (n+v).
pub fn nullspace_projector(jbar: &Mat<f64>, j: &Mat<f64>) -> Mat<f64> {
    let n = jbar.nrows();
    Mat::<f64>::identity(n, n) - jbar * j
}

/// Weighted right inverse `Jbar_W = W^-1 J^T (J W^-1 J^T)^-1`, (n+v) x m, for a dense
/// symmetric positive definite weight `w` ((n+v) x (n+v)); `j`: m x (n+v).
pub fn weighted_inverse(j: &Mat<f64>, w: &Mat<f64>) -> Result<Mat<f64>, InverseError> {
    let llt = checked_llt(w, |index| InverseError::NotPositiveDefinite { index })?;
    let winv_jt = llt.solve(j.transpose());
    let inner = spd_inverse(&(j * &winv_jt))?;
    Ok(&winv_jt * &inner)
}

/// Weighted right inverse `W^-1 J^T (J W^-1 J^T)^-1` for a diagonal weight `W = diag(w)`
/// (`w`: length n+v, all > 0); `j`: m x (n+v); result (n+v) x m.
pub fn weighted_inverse_diag(j: &Mat<f64>, w: &[f64]) -> Result<Mat<f64>, InverseError> {
    assert_eq!(w.len(), j.ncols(), "one weight per Jacobian column");
    if let Some(index) = w.iter().position(|&x| x.is_nan() || x <= 0.0) {
        return Err(InverseError::NotPositiveDefinite { index });
    }
    let winv_jt = Mat::from_fn(j.ncols(), j.nrows(), |r, c| j[(c, r)] / w[r]);
    let inner = spd_inverse(&(j * &winv_jt))?;
    Ok(&winv_jt * &inner)
}

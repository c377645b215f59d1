//! Geometric Jacobians (Siciliano et al., "Robotics: Modelling, Planning and Control" 2009,
//! section 3.1.3; Spong et al. 2006, section 4.6).
//!
//! Rows are the twist `[v; w]` in the base frame: `v` the linear velocity of the point, `w` the
//! angular velocity. Column `j` (chain order) is zero if chain joint `j` does not move the
//! point, otherwise revolute `[a x (p - o); a]`, prismatic `[a; 0]`, with `a` the joint axis in
//! the base frame, `o` a point on it and `p` the point.

use faer::Mat;
use vjoint_model::{JointKind, Model};

use crate::kinematics::{Kinematics, chain_index_of_real, forward_kinematics};
use crate::math::{V3, cross, sub};

/// 6 x (n+v) Jacobian of the point `p` (base frame) moved by the first `moving` chain joints.
pub(crate) fn point_jacobian(kin: &Kinematics, moving: usize, p: V3) -> Mat<f64> {
    let dof = kin.axes.len();
    let mut jac = Mat::<f64>::zeros(6, dof);
    for (j, ax) in kin.axes.iter().enumerate().take(moving) {
        let (lin, ang) = match ax.kind {
            JointKind::Revolute => (cross(ax.axis, sub(p, ax.point)), ax.axis),
            JointKind::Prismatic => (ax.axis, [0.0; 3]),
        };
        for r in 0..3 {
            jac[(r, j)] = lin[r];
            jac[(r + 3, j)] = ang[r];
        }
    }
    jac
}

/// Geometric Jacobian of the control point, 6 x (n+v), rows `[v; w]` in the base frame,
/// columns in chain order. `q`: length `n + v`.
pub fn jacobian(model: &Model, q: &[f64]) -> Mat<f64> {
    let kin = forward_kinematics(model, q);
    point_jacobian(&kin, kin.control_chain_len, kin.control_point)
}

/// The task rows of a 6-row twist matrix: row `r` of the result is row
/// `model.task_rows[r].index()` of `full`. `full`: 6 x c; result: m x c.
pub fn select_task_rows(model: &Model, full: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(model.task_dim(), full.ncols(), |r, c| {
        full[(model.task_rows[r].index(), c)]
    })
}

/// Task Jacobian `J`, m x (n+v): the rows `model.task_rows` of [`jacobian`].
pub fn task_jacobian(model: &Model, q: &[f64]) -> Mat<f64> {
    select_task_rows(model, &jacobian(model, q))
}

/// Geometric Jacobian, 6 x (n+v), of a point fixed in link `link` (real joint index),
/// given by `point` in link frame `link`. Chain joints after real joint `link` (including the
/// virtual joints riding on it) do not move the link; their columns are zero. Used for the
/// link centre-of-mass Jacobians of the mass matrix `M = sum_i Jv_i^T m_i Jv_i + Jw_i^T I_i Jw_i`.
pub fn link_jacobian(model: &Model, q: &[f64], link: usize, point: [f64; 3]) -> Mat<f64> {
    let kin = forward_kinematics(model, q);
    let p = kin.link_frames[link].transform_point(point);
    point_jacobian(&kin, chain_index_of_real(model, link) + 1, p)
}

//! Joint-space mass matrix by the composite-rigid-body algorithm (Featherstone, "Rigid Body
//! Dynamics Algorithms" 2008, section 6.2, here written in base coordinates).
//!
//! For a serial chain, the composite inertia of chain entry `k` is the sum of the spatial
//! inertias of all bodies at or beyond `k`: `Ic_k = sum_{l >= k} I_l` (virtual joints carry no
//! body). Then `M_ij = S_i^T Ic_{max(i,j)} S_j` with `S` the joint motion subspaces. To that the
//! diagonal gets `rotor_inertia` for real joints and the virtual joint's own `inertia` for
//! virtual joints.

use faer::Mat;
use vjoint_model::{ChainJoint, Model};

use crate::kinematics::forward_kinematics;
use crate::math::{M6, add_mat6, dot6, mat6_vec};
use crate::spatial::{body_inertias, motion_subspaces};

/// Mass matrix `M(q)`, (n+v) x (n+v), symmetric positive definite, chain order.
/// `q`: length `n + v`.
pub fn mass_matrix(model: &Model, q: &[f64]) -> Mat<f64> {
    let kin = forward_kinematics(model, q);
    let s = motion_subspaces(&kin);
    let bodies = body_inertias(model, &kin);
    let dof = model.dof();
    // Composite inertias, tip to base.
    let mut composite: Vec<M6> = vec![[[0.0; 6]; 6]; dof];
    let mut acc: M6 = [[0.0; 6]; 6];
    for k in (0..dof).rev() {
        if let Some(body) = &bodies[k] {
            acc = add_mat6(&acc, body);
        }
        composite[k] = acc;
    }
    let mut m = Mat::<f64>::zeros(dof, dof);
    for i in 0..dof {
        // F = Ic_i S_i is the spatial force that accelerating joint i alone needs.
        let f = mat6_vec(&composite[i], s[i]);
        for j in 0..=i {
            let mij = dot6(s[j], f);
            m[(i, j)] = mij;
            m[(j, i)] = mij;
        }
    }
    for (k, c) in model.chain.iter().enumerate() {
        m[(k, k)] += match *c {
            ChainJoint::Real(i) => model.joints[i].rotor_inertia,
            ChainJoint::Virtual(v) => model.virtual_joints[v].inertia,
        };
    }
    m
}

//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone, "Rigid Body
//! Dynamics Algorithms" 2008, section 5.3, table 5.1), here in base coordinates, and the
//! gravity and Coriolis/centrifugal torques derived from it.
//!
//! Forward pass (chain order), with `S_k` the motion subspace of chain joint `k`:
//! `v_k = v_{k-1} + S_k qd_k`, `a_k = a_{k-1} + S_k qdd_k + v_k x S_k qd_k`, starting from
//! `v = 0` and `a = [0; -gravity]` (gravity as a fictitious upward acceleration of the base).
//! Each link body `i` needs the net force `f_i = I_i a_i + v_i x* I_i v_i`.
//! Backward pass: `tau_k = S_k^T sum_{l >= k} f_l`, plus `d_k qdd_k` with `d_k` the rotor
//! inertia (real) or the virtual joint's own inertia (virtual), consistent with
//! [`crate::mass_matrix`].

use vjoint_model::{ChainJoint, Model};

use crate::kinematics::forward_kinematics;
use crate::math::{V6, add6, crf, crm, dot6, mat6_vec, scale6};
use crate::spatial::{body_inertias, motion_subspaces};

/// Inverse dynamics with an explicit gravity vector `gravity` (base frame, m/s^2):
/// `tau = M(q) qdd + C(q, qd) qd + g(q)`. All vectors have length `n + v`, chain order.
///
/// # Panics
/// If a slice does not have `n + v` entries.
pub fn rnea_with_gravity(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    gravity: [f64; 3],
) -> Vec<f64> {
    let dof = model.dof();
    assert_eq!(qd.len(), dof, "qd must have n + v entries (chain order)");
    assert_eq!(qdd.len(), dof, "qdd must have n + v entries (chain order)");
    let kin = forward_kinematics(model, q);
    let s = motion_subspaces(&kin);
    let bodies = body_inertias(model, &kin);
    let mut v: V6 = [0.0; 6];
    let mut a: V6 = [0.0, 0.0, 0.0, -gravity[0], -gravity[1], -gravity[2]];
    let mut forces: Vec<V6> = vec![[0.0; 6]; dof];
    for k in 0..dof {
        let vj = scale6(qd[k], s[k]);
        v = add6(v, vj);
        a = add6(add6(a, scale6(qdd[k], s[k])), crm(v, vj));
        if let Some(inertia) = &bodies[k] {
            let h = mat6_vec(inertia, v);
            forces[k] = add6(mat6_vec(inertia, a), crf(v, h));
        }
    }
    let mut tau = vec![0.0; dof];
    let mut f: V6 = [0.0; 6];
    for k in (0..dof).rev() {
        f = add6(f, forces[k]);
        let diag = match model.chain[k] {
            ChainJoint::Real(i) => model.joints[i].rotor_inertia,
            ChainJoint::Virtual(j) => model.virtual_joints[j].inertia,
        };
        tau[k] = dot6(s[k], f) + diag * qdd[k];
    }
    tau
}

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` with `model.gravity`.
/// `q`, `qd`, `qdd`: length `n + v`, chain order; result length `n + v`.
pub fn inverse_dynamics(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    rnea_with_gravity(model, q, qd, qdd, model.gravity)
}

/// Gravity torques `g(q) = dV/dq` (the torque that holds the arm still), `V` the potential
/// energy in `model.gravity`: RNEA with `qd = qdd = 0`. Length `n + v` (virtual rows too).
pub fn gravity_torques(model: &Model, q: &[f64]) -> Vec<f64> {
    let zero = vec![0.0; model.dof()];
    rnea_with_gravity(model, q, &zero, &zero, model.gravity)
}

/// Coriolis and centrifugal torques `b(q, qd) = C(q, qd) qd`: RNEA with `qdd = 0` and gravity
/// off. `q`, `qd`: length `n + v`; result length `n + v`.
pub fn bias_torques(model: &Model, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let zero = vec![0.0; model.dof()];
    rnea_with_gravity(model, q, qd, &zero, [0.0; 3])
}

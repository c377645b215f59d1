//! `Jdot qd`: the control point's acceleration when `qdd = 0` (Featherstone 2008, section 2.11
//! for the spatial-to-classical conversion).
//!
//! Forward pass over the joints that move the control point, as in RNEA without gravity:
//! `v_k = v_{k-1} + S_k qd_k`, `a_k = a_{k-1} + v_k x S_k qd_k`. The spatial acceleration
//! `a = [wd; a_O]` (about the base origin) converts to the classical acceleration of the point
//! `p`: `p_dd = a_O + wd x p + w x (v_O + w x p)`. The result is `[p_dd; wd]`.

use vjoint_model::Model;

use crate::kinematics::forward_kinematics;
use crate::math::{V6, add, add6, crm, cross, scale6};
use crate::spatial::motion_subspaces;

/// Full 6-vector `Jdot qd = [p_dd; w_d]` of the control point at `qdd = 0` (base frame).
/// `q`, `qd`: length `n + v`, chain order.
pub fn jdot_qdot_full(model: &Model, q: &[f64], qd: &[f64]) -> [f64; 6] {
    assert_eq!(
        qd.len(),
        model.dof(),
        "qd must have n + v entries (chain order)"
    );
    let kin = forward_kinematics(model, q);
    let s = motion_subspaces(&kin);
    let mut v: V6 = [0.0; 6];
    let mut a: V6 = [0.0; 6];
    for k in 0..kin.control_chain_len {
        let vj = scale6(qd[k], s[k]);
        v = add6(v, vj);
        a = add6(a, crm(v, vj));
    }
    let p = kin.control_point;
    let w = [v[0], v[1], v[2]];
    let vo = [v[3], v[4], v[5]];
    let wd = [a[0], a[1], a[2]];
    let ao = [a[3], a[4], a[5]];
    let vp = add(vo, cross(w, p));
    let pdd = add(add(ao, cross(wd, p)), cross(w, vp));
    [pdd[0], pdd[1], pdd[2], wd[0], wd[1], wd[2]]
}

/// `Jdot qd` on the task rows (length m): the rows `model.task_rows` of [`jdot_qdot_full`].
pub fn jdot_qdot(model: &Model, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let full = jdot_qdot_full(model, q, qd);
    model.task_rows.iter().map(|r| full[r.index()]).collect()
}

//! Full inverse dynamics, the inverse mass matrix and forward dynamics on the graph.
//!
//! - [`inverse_dynamics`]: one recursive Newton-Euler pass with the joint accelerations
//!   (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, section 5.3, table 5.1), over the
//!   augmented chain in local body frames, plus each joint's own inertia (rotor or virtual)
//!   times its acceleration: `tau = M(q) qdd + b(q, qd) + g(q)` in one pass that shares the
//!   forward kinematics and the joint sines with every other kernel.
//! - [`MassInverse`]: `M^-1 = L^-T D^-1 L^-1` from the unrolled `M = L D L^T` of
//!   [`super::factor::Ldl`] (the same nodes as the Lambda kernel's factorisation); exact
//!   zeros of `M` stay zeros, so the factorisation skips their fill-in.
//! - [`forward_dynamics`]: `qdd = M^-1 (tau - b - g)` by a forward substitution, the pivots and
//!   a back substitution on the same factors, with `b + g` from one Newton-Euler pass at
//!   `qdd = 0`.
//!
//! Why `L D L^T` rather than the articulated-body algorithm: the generated `M` already costs a
//! few hundred operations after the robot's zeros fold away, and its factorisation on a
//! 6..10-joint chain is a few hundred more, all straight-line; the ABA needs a 6 x 6 articulated
//! inertia per body and a division per joint in the same pass, and gives no `M^-1` on the way.
//! The ABA was not built and measured; `vjoint generate` prints the op counts of this route
//! (plain PUMA: `M^-1` 464, forward dynamics 1023 operations, generator 0.1.0).

use vjoint_model::ChainJoint;

use super::dynamics::{Spatial, force_to_parent, motion_to_child};
use super::factor::Ldl;
use super::robot::SymRobot;
use super::spatial::*;
use crate::expr::{ExprId, Graph};

/// `S . F` for a constant motion subspace `(ang, lin)` and a force.
fn project(g: &mut Graph, ang: [f64; 3], lin: [f64; 3], f: &Spatial) -> ExprId {
    let a = vconst(g, ang);
    let l = vconst(g, lin);
    let x = dot(g, a, f.0);
    let y = dot(g, l, f.1);
    g.add(x, y)
}

/// `tau = M(q) qdd + b(q, qd) + g(q)` by one Newton-Euler pass with accelerations `qdd` (n+v
/// nodes, chain order; constant zeros give `b + g`).
///
/// Forward: `v_k = v_{k-1} + S_k qd_k`, `a_k = a_{k-1} + S_k qdd_k + v_k x S_k qd_k`, the base
/// accelerated against gravity; each link's force `f = I a + v x* I v`. Backward:
/// `tau_k = S_k . sum f + d_k qdd_k` with `d_k` the joint's own inertia, as in the reference's
/// `rnea_with_gravity` and in the mass matrix's diagonal.
pub fn inverse_dynamics(g: &mut Graph, robot: &SymRobot, qdd: &[ExprId]) -> Vec<ExprId> {
    let dof = robot.dof();
    let n = robot.joints.len();
    let zero = vzero(g);
    let mut vel: Spatial = (zero, zero);
    let a0 = vconst(g, robot.gravity.map(|x| -x));
    let mut acc: Spatial = (zero, a0);
    let mut link_force: Vec<Spatial> = vec![(zero, zero); n];
    for k in 0..dof {
        let (_, ang, lin) = robot.motion_subspace(k);
        if let ChainJoint::Real(r) = robot.chain[k] {
            vel = motion_to_child(g, robot, r, &vel);
            acc = motion_to_child(g, robot, r, &acc);
        }
        let sw = vconst(g, ang);
        let sv = vconst(g, lin);
        let sqd = (vscale(g, robot.qd[k], sw), vscale(g, robot.qd[k], sv));
        vel = (vadd(g, vel.0, sqd.0), vadd(g, vel.1, sqd.1));
        // a += S qdd + v x_m (S qd) = S qdd + (w x sw qd, w x sv qd + v x sw qd)
        let sqdd = (vscale(g, qdd[k], sw), vscale(g, qdd[k], sv));
        let c0 = cross(g, vel.0, sqd.0);
        let c1a = cross(g, vel.0, sqd.1);
        let c1b = cross(g, vel.1, sqd.0);
        let c1 = vadd(g, c1a, c1b);
        let a_ang = vadd(g, acc.0, sqdd.0);
        let a_lin = vadd(g, acc.1, sqdd.1);
        acc = (vadd(g, a_ang, c0), vadd(g, a_lin, c1));
        if let ChainJoint::Real(r) = robot.chain[k] {
            // f = I a + v x_f (I v)
            let inertia = &robot.joints[r].inertia;
            let ia = inertia.mul_motion(g, acc.0, acc.1);
            let (hn, hf) = inertia.mul_motion(g, vel.0, vel.1);
            let t0a = cross(g, vel.0, hn);
            let t0b = cross(g, vel.1, hf);
            let t0 = vadd(g, t0a, t0b);
            let t1 = cross(g, vel.0, hf);
            link_force[r] = (vadd(g, ia.0, t0), vadd(g, ia.1, t1));
        }
    }
    let mut tau = vec![g.zero(); dof];
    let mut f: Spatial = (zero, zero);
    for k in (0..dof).rev() {
        let (_, ang, lin) = robot.motion_subspace(k);
        if let ChainJoint::Real(r) = robot.chain[k] {
            f = (vadd(g, f.0, link_force[r].0), vadd(g, f.1, link_force[r].1));
        }
        let s = project(g, ang, lin, &f);
        let own = g.constant(robot.own_inertia(k));
        let d = g.mul(own, qdd[k]);
        tau[k] = g.add(s, d);
        if let ChainJoint::Real(r) = robot.chain[k] {
            f = force_to_parent(g, robot, r, &f);
        }
    }
    tau
}

/// `M^-1` from the factors of `M = L D L^T`.
pub struct MassInverse {
    /// `M^-1`, upper triangle (`inv[i][j]`, `i <= j`; the rest zero).
    pub inverse: Vec<Vec<ExprId>>,
}

impl MassInverse {
    /// `M^-1 = X^T D^-1 X` with `X = L^-1` (unit lower triangular, by forward substitution on
    /// the identity): `inv[r][c] = sum_{k >= c} x[k][r] x[k][c] / d_k` for `r <= c`.
    pub fn new(g: &mut Graph, ldl: &Ldl) -> MassInverse {
        let n = ldl.d.len();
        let identity: Vec<Vec<ExprId>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if i == j { g.one() } else { g.zero() })
                    .collect()
            })
            .collect();
        let x = ldl.forward(g, &identity);
        let mut inverse = vec![vec![g.zero(); n]; n];
        for r in 0..n {
            for c in r..n {
                let mut s = g.zero();
                for k in c..n {
                    let xr = g.mul(x[k][r], ldl.inv_d[k]);
                    let t = g.mul(xr, x[k][c]);
                    s = g.add(s, t);
                }
                inverse[r][c] = s;
            }
        }
        MassInverse { inverse }
    }
}

/// `qdd = M^-1 (tau - h)` from the factors of `M` and `h = b + g` (both n+v, chain order):
/// `y = L^-1 (tau - h)`, `z = D^-1 y`, `qdd = L^-T z`.
pub fn forward_dynamics(g: &mut Graph, ldl: &Ldl, tau: &[ExprId], h: &[ExprId]) -> Vec<ExprId> {
    let n = ldl.d.len();
    let rhs: Vec<Vec<ExprId>> = (0..n).map(|i| vec![g.sub(tau[i], h[i])]).collect();
    let y = ldl.forward(g, &rhs);
    let z: Vec<ExprId> = (0..n).map(|i| g.mul(y[i][0], ldl.inv_d[i])).collect();
    let mut x = vec![g.zero(); n];
    for i in (0..n).rev() {
        let mut s = z[i];
        for k in i + 1..n {
            let t = g.mul(ldl.l[k][i], x[k]);
            s = g.sub(s, t);
        }
        x[i] = s;
    }
    x
}

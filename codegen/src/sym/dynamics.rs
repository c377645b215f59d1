//! The joint-space dynamics on the graph, in local body frames:
//! the composite-rigid-body algorithm for M (Featherstone, *Rigid Body Dynamics Algorithms*,
//! 2008, section 6.2, table 6.2) and the recursive Newton-Euler algorithm for
//! `g(q)` and `b(q, qd)` (ibid., section 5.3, table 5.1), over the augmented chain.
//!
//! A virtual joint riding on body `k` acts in body frame `k` and moves the bodies after it
//! (`k+1 ..`): it sees their composite inertia `B_k`, while real joint `r` sees
//! `A_r = I_r + B_r`. At `q_v = 0` virtual joints do not displace any frame.

use vjoint_model::ChainJoint;

use super::robot::SymRobot;
use super::spatial::*;
use crate::expr::{ExprId, Graph};

/// A spatial vector `(angular, linear)`: a motion `(w, v_O)` or a force `(n_O, f)`.
pub type Spatial = (V3, V3);

/// `S . F` for a constant motion subspace `(ang, lin)` and a force.
fn project(g: &mut Graph, ang: [f64; 3], lin: [f64; 3], f: &Spatial) -> ExprId {
    let a = vconst(g, ang);
    let l = vconst(g, lin);
    let x = dot(g, a, f.0);
    let y = dot(g, l, f.1);
    g.add(x, y)
}

/// A force in body `r` expressed in its parent: `f' = R f`, `n' = R n + p x f'`.
pub fn force_to_parent(g: &mut Graph, robot: &SymRobot, r: usize, f: &Spatial) -> Spatial {
    let rot = robot.joint_rot(r);
    let p = robot.joint_offset(g, r);
    let fp = rot.apply(g, f.1);
    let np = rot.apply(g, f.0);
    let m = cross(g, p, fp);
    (vadd(g, np, m), fp)
}

/// A motion in the parent expressed in body `r`: `w' = R^T w`, `v' = R^T (v + w x p)`.
pub fn motion_to_child(g: &mut Graph, robot: &SymRobot, r: usize, m: &Spatial) -> Spatial {
    let rot = robot.joint_rot(r);
    let p = robot.joint_offset(g, r);
    let w = rot.apply_t(g, m.0);
    let wp = cross(g, m.0, p);
    let v = vadd(g, m.1, wp);
    (w, rot.apply_t(g, v))
}

/// An inertia in body `r` expressed in its parent (body translated by `dz e_z`, rotated about
/// z, rotated by `K`, translated by `p_K`).
pub fn inertia_to_parent(
    g: &mut Graph,
    robot: &SymRobot,
    r: usize,
    i: &BodyInertia,
) -> BodyInertia {
    let j = &robot.joints[r];
    let z = g.zero();
    let t = i.translate(g, [z, z, j.dz]);
    let t = t.rotate_z(g, &j.rz, &j.dbl);
    let t = t.rotate_const(g, &j.k);
    let pk = vconst(g, j.p_k);
    t.translate(g, pk)
}

/// Composite inertias: `A[r]` of bodies `r..` in frame `r`, `B[r+1]` of bodies `r+1..` in frame
/// `r` (`B[0]` in the base).
pub struct Composites {
    /// `A[r]`, bodies `r..n-1` in body frame `r`.
    pub a: Vec<BodyInertia>,
    /// `B[k + 1]`, bodies `k+1..n-1` in body frame `k`; `B[0]` is the whole arm in the base.
    pub b: Vec<BodyInertia>,
}

impl Composites {
    /// Build the composites from the tip inward.
    pub fn new(g: &mut Graph, robot: &SymRobot) -> Composites {
        let n = robot.joints.len();
        let zero = g.zero();
        let empty = BodyInertia {
            m: zero,
            h: [zero; 3],
            i: Sym3 {
                xx: zero,
                yy: zero,
                zz: zero,
                xy: zero,
                xz: zero,
                yz: zero,
            },
        };
        let mut a = vec![empty; n];
        let mut b = vec![empty; n + 1];
        for r in (0..n).rev() {
            a[r] = robot.joints[r].inertia.add(g, &b[r + 1]);
            // Composite inertias read as `ic5_xx`, `ic5_m`, `ic5_hx` in the kernels.
            let stem = format!("ic{}", r + 1);
            let ar = a[r];
            name_once(g, ar.m, &format!("{stem}_m"));
            for (e, c) in ar.h.into_iter().zip(["hx", "hy", "hz"]) {
                name_once(g, e, &format!("{stem}_{c}"));
            }
            for (e, c) in [
                (ar.i.xx, "xx"),
                (ar.i.yy, "yy"),
                (ar.i.zz, "zz"),
                (ar.i.xy, "xy"),
                (ar.i.xz, "xz"),
                (ar.i.yz, "yz"),
            ] {
                name_once(g, e, &format!("{stem}_{c}"));
            }
            b[r] = inertia_to_parent(g, robot, r, &a[r]);
        }
        Composites { a, b }
    }

    /// The composite that chain joint `k` moves, in its own frame.
    fn of(&self, robot: &SymRobot, k: usize) -> BodyInertia {
        match robot.chain[k] {
            ChainJoint::Real(r) => self.a[r],
            ChainJoint::Virtual(v) => match robot.virtuals[v].body {
                None => self.b[0],
                Some(body) => self.b[body + 1],
            },
        }
    }
}

/// The augmented mass matrix by the composite-rigid-body algorithm, upper triangle
/// (`m[i][j]` for `i <= j`; the rest is zero and filled by symmetry by the caller).
pub fn mass_matrix(g: &mut Graph, robot: &SymRobot, comp: &Composites) -> Vec<Vec<ExprId>> {
    let dof = robot.dof();
    let mut m = vec![vec![g.zero(); dof]; dof];
    for j in 0..dof {
        let (body_j, ang, lin) = robot.motion_subspace(j);
        let c = comp.of(robot, j);
        let w = vconst(g, ang);
        let v = vconst(g, lin);
        let mut f = c.mul_motion(g, w, v);
        let own = g.constant(robot.own_inertia(j));
        let mjj = project(g, ang, lin, &f);
        m[j][j] = g.add(mjj, own);
        let mut frame = body_j;
        for i in (0..j).rev() {
            let (body_i, ang_i, lin_i) = robot.motion_subspace(i);
            while frame != body_i {
                let r = frame.expect("chain frames never precede the base");
                f = force_to_parent(g, robot, r, &f);
                frame = r.checked_sub(1);
            }
            m[i][j] = project(g, ang_i, lin_i, &f);
        }
    }
    m
}

/// Inverse dynamics with `qdd = 0` by recursive Newton-Euler.
///
/// `gravity = true, with_velocity = false` gives `g(q)` (the torque that holds the arm still);
/// `gravity = false, with_velocity = true` gives `b(q, qd)`. Also returns the spatial velocity
/// and acceleration of the control point's body (after the virtual joints riding on it) for
/// `Jdot qd`.
pub fn newton_euler(
    g: &mut Graph,
    robot: &SymRobot,
    gravity: bool,
    with_velocity: bool,
) -> (Vec<ExprId>, Spatial, Spatial) {
    let dof = robot.dof();
    let n = robot.joints.len();
    let zero = vzero(g);
    let mut vel: Spatial = (zero, zero);
    // Gravity as a fictitious upward acceleration of the base.
    let mut acc: Spatial = if gravity {
        let a0 = vconst(g, robot.gravity.map(|x| -x));
        (zero, a0)
    } else {
        (zero, zero)
    };
    let mut link_force: Vec<Spatial> = vec![(zero, zero); n];
    let mut cp_state = (vel, acc);
    let mut frame: Option<usize> = None;
    if robot.cp_body.is_none() {
        cp_state = (vel, acc);
    }
    for k in 0..dof {
        let (body, ang, lin) = robot.motion_subspace(k);
        if let ChainJoint::Real(r) = robot.chain[k] {
            vel = motion_to_child(g, robot, r, &vel);
            acc = motion_to_child(g, robot, r, &acc);
            frame = Some(r);
        }
        debug_assert_eq!(frame, body);
        if with_velocity {
            let sw = vconst(g, ang);
            let sv = vconst(g, lin);
            let sqd = (vscale(g, robot.qd[k], sw), vscale(g, robot.qd[k], sv));
            vel = (vadd(g, vel.0, sqd.0), vadd(g, vel.1, sqd.1));
            // a += v x_m (S qd) = (w x sw, w x sv + v x sw)
            let c0 = cross(g, vel.0, sqd.0);
            let c1a = cross(g, vel.0, sqd.1);
            let c1b = cross(g, vel.1, sqd.0);
            let c1 = vadd(g, c1a, c1b);
            acc = (vadd(g, acc.0, c0), vadd(g, acc.1, c1));
        }
        if let ChainJoint::Real(r) = robot.chain[k]
            && with_velocity
        {
            // Spatial velocities read as `w3_z`, `v3_x` in the kernels.
            name_v3(g, vel.0, &format!("w{}", r + 1));
            name_v3(g, vel.1, &format!("v{}", r + 1));
        }
        if let ChainJoint::Real(r) = robot.chain[k] {
            // f = I a + v x_f (I v)
            let inertia = &robot.joints[r].inertia;
            let ia = inertia.mul_motion(g, acc.0, acc.1);
            let (hn, hf) = inertia.mul_motion(g, vel.0, vel.1);
            // v x_f h = (w x hn + v x hf, w x hf)
            let t0a = cross(g, vel.0, hn);
            let t0b = cross(g, vel.1, hf);
            let t0 = vadd(g, t0a, t0b);
            let t1 = cross(g, vel.0, hf);
            link_force[r] = (vadd(g, ia.0, t0), vadd(g, ia.1, t1));
        }
        if robot.cp_last_chain_index == Some(k) {
            cp_state = (vel, acc);
        }
    }
    let mut tau = vec![g.zero(); dof];
    let mut f: Spatial = (zero, zero);
    for k in (0..dof).rev() {
        let (_, ang, lin) = robot.motion_subspace(k);
        match robot.chain[k] {
            ChainJoint::Virtual(_) => tau[k] = project(g, ang, lin, &f),
            ChainJoint::Real(r) => {
                f = (vadd(g, f.0, link_force[r].0), vadd(g, f.1, link_force[r].1));
                // Spatial forces read as `n5_x` (moment), `f5_x` (force) in the kernels.
                name_v3(g, f.0, &format!("n{}", r + 1));
                name_v3(g, f.1, &format!("f{}", r + 1));
                tau[k] = project(g, ang, lin, &f);
                f = force_to_parent(g, robot, r, &f);
            }
        }
    }
    (tau, cp_state.0, cp_state.1)
}

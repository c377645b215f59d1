//! The joint-space dynamics on the graph, in local body frames:
//! the composite-rigid-body algorithm for M (Featherstone, *Rigid Body Dynamics Algorithms*,
//! 2008, section 6.2, table 6.2) and the recursive Newton-Euler algorithm for
//! `g(q)` and `b(q, qd)` (ibid., section 5.3, table 5.1), over the augmented chain.
//!
//! A virtual joint riding on body `k` acts in body frame `k` and moves the bodies after it
//! (`k+1 ..`): it sees their composite inertia `B_k`, while real joint `r` sees
//! `A_r = I_r + B_r`. At `q_v = 0` virtual joints do not displace any frame.

use vjoint_model::{ChainJoint, JointKind};

use super::regroup::{LinkParams, regrouped};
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

/// The classical motion of a body frame, in the body's own coordinates: angular velocity `w`,
/// angular acceleration `wd` and the linear acceleration `vd` of the frame's origin (the base
/// accelerated against gravity where gravity is on). Linear velocities are never needed.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    /// Angular velocity.
    pub w: V3,
    /// Angular acceleration.
    pub wd: V3,
    /// Linear acceleration of the frame origin.
    pub vd: V3,
}

impl Motion {
    /// `U p = wd x p + w x (w x p)`: the acceleration of a body point at `p` relative to the
    /// origin's, as the matrix `U = wd^ + w^ w^` (Khalil & Kleinfinger's `U_j`) applied to `p`,
    /// so that the products `w_x w_y`, `w_y^2`, ... are shared by every point of the body.
    pub fn relative_acceleration(&self, g: &mut Graph, p: V3) -> V3 {
        let [wx, wy, wz] = self.w;
        let [ax, ay, az] = self.wd;
        let xx = g.mul(wx, wx);
        let yy = g.mul(wy, wy);
        let zz = g.mul(wz, wz);
        let xy = g.mul(wx, wy);
        let xz = g.mul(wx, wz);
        let yz = g.mul(wy, wz);
        let d0 = {
            let s = g.add(yy, zz);
            g.neg(s)
        };
        let d1 = {
            let s = g.add(xx, zz);
            g.neg(s)
        };
        let d2 = {
            let s = g.add(xx, yy);
            g.neg(s)
        };
        let u = [
            [d0, g.sub(xy, az), g.add(xz, ay)],
            [g.add(xy, az), d1, g.sub(yz, ax)],
            [g.sub(xz, ay), g.add(yz, ax), d2],
        ];
        [0, 1, 2].map(|i| g.dot(&u[i], &p))
    }

    /// The motion expressed in a frame rotated by `R^T` (`rot` maps the new coordinates to
    /// these), without moving the origin.
    fn rotated(&self, g: &mut Graph, rot: &JointRot) -> Motion {
        Motion {
            w: rot.apply_t(g, self.w),
            wd: rot.apply_t(g, self.wd),
            vd: rot.apply_t(g, self.vd),
        }
    }

    /// The motion after a joint of `kind` moving at `qd`, `qdd` along or about `axis` (in
    /// this frame, through its origin): revolute, `w += qd a` and `wd += qdd a + w x qd a`;
    /// prismatic, `vd += qdd a + 2 w x qd a`.
    fn advance(&mut self, g: &mut Graph, kind: JointKind, axis: V3, qd: ExprId, qdd: ExprId) {
        let cor = coriolis(g, kind, self.w, axis, qd);
        let along = vscale(g, qdd, axis);
        match kind {
            JointKind::Revolute => {
                let wd = vadd(g, self.wd, along);
                self.wd = vadd(g, wd, cor);
                let turn = vscale(g, qd, axis);
                self.w = vadd(g, self.w, turn);
            }
            JointKind::Prismatic => {
                let vd = vadd(g, self.vd, along);
                self.vd = vadd(g, vd, cor);
            }
        }
    }
}

/// The Coriolis term a joint of `kind` moving at `qd` along or about `axis` adds in a frame
/// turning at `w`: `w x (qd a)` to the angular acceleration of a revolute joint,
/// `2 w x (qd a)` to the linear acceleration of a prismatic one. The one piece the outward
/// pass ([`Motion::advance`]) and `Jdot qd` ([`control_point_acceleration`]) share.
fn coriolis(g: &mut Graph, kind: JointKind, w: V3, axis: V3, qd: ExprId) -> V3 {
    let rate = match kind {
        JointKind::Revolute => qd,
        JointKind::Prismatic => {
            let two = g.constant(2.0);
            g.mul(two, qd)
        }
    };
    let s = vscale(g, rate, axis);
    cross(g, w, s)
}

/// Which terms a Newton-Euler pass keeps.
#[derive(Clone, Copy, Debug)]
pub struct NewtonEulerTerms<'a> {
    /// The base accelerated against gravity (`g(q)`).
    pub gravity: bool,
    /// The joint rates (`b(q, qd)`).
    pub velocity: bool,
    /// The joint accelerations (`M(q) qdd` without the joints' own inertias), n+v nodes in
    /// chain order.
    pub qdd: Option<&'a [ExprId]>,
}

/// A link's inertial force and moment about its frame origin from its classical motion
/// (Khalil & Dombre, *Modeling, Identification and Control of Robots*, 2002, eq. 9.89-9.90):
/// `F = m vd + U h`, `N = I_O wd + w x (I_O w) + h x vd`, with `h` the first moment of mass
/// and `I_O` the inertia about the origin. About the centre of mass instead
/// (`F = m (vd + U c)`, `N = I_c wd + w x (I_c w) + c x F`) where `com` is given.
fn link_force(g: &mut Graph, link: &LinkParams, m: &Motion, com: bool) -> Spatial {
    let sym3 = |g: &mut Graph, i: &C3| {
        let full = i.map(|row| row.map(|x| g.constant(x)));
        Sym3::from_full(&full)
    };
    let mass = g.constant(link.m);
    match link.about_com().filter(|_| com) {
        Some((c, ic)) => {
            let c = vconst(g, c);
            let ic = sym3(g, &ic);
            let uc = m.relative_acceleration(g, c);
            let ac = vadd(g, m.vd, uc);
            let f = vscale(g, mass, ac);
            let iwd = ic.mul_vec(g, m.wd);
            let iw = ic.mul_vec(g, m.w);
            let gyro = cross(g, m.w, iw);
            let cf = cross(g, c, f);
            let n = vadd(g, iwd, gyro);
            (vadd(g, n, cf), f)
        }
        None => {
            let h = vconst(g, link.h);
            let io = sym3(g, &link.io);
            let mvd = vscale(g, mass, m.vd);
            let uh = m.relative_acceleration(g, h);
            let f = vadd(g, mvd, uh);
            let iwd = io.mul_vec(g, m.wd);
            let iw = io.mul_vec(g, m.w);
            let gyro = cross(g, m.w, iw);
            let hv = cross(g, h, m.vd);
            let n = vadd(g, iwd, gyro);
            (vadd(g, n, hv), f)
        }
    }
}

/// Recursive Newton-Euler on the classical motion, in local body frames (Luh, Walker & Paul
/// 1980; Khalil & Kleinfinger 1987): outward, each body's `w`, `wd` and origin acceleration
/// `vd` in its own frame (a joint rotation is `K Rz(q)`, so a DH right angle costs nothing),
/// then each link's force and moment about its origin; inward, the forces carried to the
/// parent and projected on the joint axes. Returns the torques (without the joints' own
/// inertias) and the motion of the control point's body after the virtual joints riding on it.
///
/// Each link's force is taken about its origin or about its centre of mass, whichever makes
/// the pass cheaper: chosen link by link, base to tip, by the operation count of trial passes
/// (built without names; their nodes stay unreachable from the outputs).
pub fn newton_euler_terms(
    g: &mut Graph,
    robot: &SymRobot,
    terms: NewtonEulerTerms<'_>,
) -> (Vec<ExprId>, Motion) {
    let n = robot.joints.len();
    let links = regrouped(g, robot);
    let mut about_com = vec![false; n];
    let mut best = {
        let (tau, _) = newton_euler_pass(g, robot, terms, &links, &about_com, false);
        g.op_count(&tau).arithmetic()
    };
    for r in 0..n {
        // the centre of mass of a massless link is undefined
        if links[r].m > 0.0 {
            about_com[r] = true;
            let (tau, _) = newton_euler_pass(g, robot, terms, &links, &about_com, false);
            let cost = g.op_count(&tau).arithmetic();
            if cost < best {
                best = cost;
            } else {
                about_com[r] = false;
            }
        }
    }
    newton_euler_pass(g, robot, terms, &links, &about_com, true)
}

/// The outward half of a Newton-Euler pass: the classical motion after each element of the
/// augmented chain, in its body's frame (`[0]`: the base; `[k + 1]`: after chain element `k`).
fn outward(
    g: &mut Graph,
    robot: &SymRobot,
    terms: NewtonEulerTerms<'_>,
    named: bool,
) -> Vec<Motion> {
    let zero = vzero(g);
    let mut m = Motion {
        w: zero,
        wd: zero,
        vd: if terms.gravity {
            vconst(g, robot.gravity.map(|x| -x))
        } else {
            zero
        },
    };
    let rate = |g: &mut Graph, k: usize| {
        if terms.velocity {
            robot.qd[k]
        } else {
            g.zero()
        }
    };
    let accel = |g: &mut Graph, k: usize| match terms.qdd {
        Some(a) => a[k],
        None => g.zero(),
    };
    // the full pass (`tau = M qdd + b + g`): its accelerations are the bodies' own
    let full = terms.velocity
        && terms.gravity
        && terms
            .qdd
            .is_some_and(|a| a.iter().any(|&x| g.as_const(x).is_none()));
    let mut motions = Vec::with_capacity(robot.dof() + 1);
    motions.push(m);
    for k in 0..robot.dof() {
        let (qd, qdd) = (rate(g, k), accel(g, k));
        match robot.chain[k] {
            ChainJoint::Real(r) => {
                let j = &robot.joints[r];
                // the origin of body r, in the parent: its acceleration there, then rotated
                let p = robot.joint_offset(g, r);
                let up = m.relative_acceleration(g, p);
                let vd = vadd(g, m.vd, up);
                m = Motion { vd, ..m }.rotated(g, &robot.joint_rot(r));
                let z = vconst(g, [0.0, 0.0, 1.0]);
                m.advance(g, j.kind, z, qd, qdd);
                // Classical motions read as `w3_z`, `wd3_x`, `vd3_y` in the kernels: the
                // accelerations only in the full pass (elsewhere they are partial sums).
                let b = r + 1;
                if named && terms.velocity {
                    name_v3(g, m.w, &format!("w{b}"));
                }
                if named && full {
                    name_v3(g, m.wd, &format!("wd{b}"));
                    name_v3(g, m.vd, &format!("vd{b}"));
                }
            }
            ChainJoint::Virtual(v) => {
                let vj = &robot.virtuals[v];
                let a = vconst(g, vj.axis);
                // A revolute one turns about the axis through `origin`: that point keeps its
                // acceleration, the frame origin turns about it.
                let pivot = (vj.kind == JointKind::Revolute).then(|| {
                    let o = vconst(g, vj.origin);
                    (o, m.relative_acceleration(g, o))
                });
                m.advance(g, vj.kind, a, qd, qdd);
                if let Some((o, before)) = pivot {
                    let after = m.relative_acceleration(g, o);
                    let vd = vadd(g, m.vd, before);
                    m.vd = vsub(g, vd, after);
                }
            }
        }
        motions.push(m);
    }
    motions
}

/// `Jdot qd`: the classical acceleration of the control point with `qdd = 0`, linear and
/// angular, in the base frame.
///
/// The outward pass gives each body's `w` and `wd` in its own frame; the control point's
/// acceleration is then summed from the tip inward, each joint's contribution added in the
/// parent frame where it is cheapest (`R_r vd_r = vd_{r-1} + U_{r-1} p_r`,
/// `R_r wd_r = wd_{r-1} + w_{r-1} x qd_r K_r e_z`), so nothing is rotated out to the tip and
/// back and the base-frame rotation of the tip is never formed.
pub fn control_point_acceleration(g: &mut Graph, robot: &SymRobot) -> (V3, V3) {
    let terms = NewtonEulerTerms {
        gravity: false,
        velocity: true,
        qdd: None,
    };
    let motions = outward(g, robot, terms, false);
    let zero = vzero(g);
    let Some(last) = robot.cp_last_chain_index else {
        return (zero, zero);
    };
    let off = vconst(g, robot.cp_offset);
    // linear and angular parts in the current frame, from the elements after the current one
    let mut lin = motions[last + 1].relative_acceleration(g, off);
    let mut ang = zero;
    for k in (0..=last).rev() {
        let before = motions[k];
        let qd = robot.qd[k];
        match robot.chain[k] {
            ChainJoint::Real(r) => {
                let j = &robot.joints[r];
                let rot = robot.joint_rot(r);
                lin = rot.apply(g, lin);
                ang = rot.apply(g, ang);
                let p = robot.joint_offset(g, r);
                let up = before.relative_acceleration(g, p);
                lin = vadd(g, lin, up);
                let axis = vconst(g, [j.k[0][2], j.k[1][2], j.k[2][2]]);
                let cor = coriolis(g, j.kind, before.w, axis, qd);
                match j.kind {
                    JointKind::Revolute => ang = vadd(g, ang, cor),
                    JointKind::Prismatic => lin = vadd(g, lin, cor),
                }
            }
            ChainJoint::Virtual(v) => {
                let vj = &robot.virtuals[v];
                let a = vconst(g, vj.axis);
                let cor = coriolis(g, vj.kind, before.w, a, qd);
                match vj.kind {
                    JointKind::Revolute => {
                        ang = vadd(g, ang, cor);
                        let o = vconst(g, vj.origin);
                        let ub = before.relative_acceleration(g, o);
                        let ua = motions[k + 1].relative_acceleration(g, o);
                        let d = vsub(g, ub, ua);
                        lin = vadd(g, lin, d);
                    }
                    JointKind::Prismatic => lin = vadd(g, lin, cor),
                }
            }
        }
    }
    (lin, ang)
}

/// One Newton-Euler pass with the given force reference per link (see [`link_force`]);
/// `named`: name the motions and forces for the emitter.
fn newton_euler_pass(
    g: &mut Graph,
    robot: &SymRobot,
    terms: NewtonEulerTerms<'_>,
    links: &[LinkParams],
    about_com: &[bool],
    named: bool,
) -> (Vec<ExprId>, Motion) {
    let dof = robot.dof();
    let zero = vzero(g);
    let motions = outward(g, robot, terms, named);
    let cp = match robot.cp_last_chain_index {
        Some(k) => motions[k + 1],
        None => motions[0],
    };
    let link: Vec<Spatial> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(r, j)| link_force(g, &links[r], &motions[j.chain_index + 1], about_com[r]))
        .collect();
    let mut tau = vec![g.zero(); dof];
    let mut f: Spatial = (zero, zero);
    for k in (0..dof).rev() {
        let (_, ang, lin) = robot.motion_subspace(k);
        match robot.chain[k] {
            ChainJoint::Virtual(_) => tau[k] = project(g, ang, lin, &f),
            ChainJoint::Real(r) => {
                f = (vadd(g, f.0, link[r].0), vadd(g, f.1, link[r].1));
                if named {
                    // Spatial forces read as `n5_x` (moment), `f5_x` (force) in the kernels.
                    name_v3(g, f.0, &format!("n{}", r + 1));
                    name_v3(g, f.1, &format!("f{}", r + 1));
                }
                tau[k] = project(g, ang, lin, &f);
                f = force_to_parent(g, robot, r, &f);
            }
        }
    }
    (tau, cp)
}

/// Inverse dynamics with `qdd = 0` by recursive Newton-Euler ([`newton_euler_terms`]).
///
/// `gravity = true, with_velocity = false` gives `g(q)` (the torque that holds the arm still);
/// `gravity = false, with_velocity = true` gives `b(q, qd)`. Also returns the classical motion
/// of the control point's body (after the virtual joints riding on it) for `Jdot qd`.
pub fn newton_euler(
    g: &mut Graph,
    robot: &SymRobot,
    gravity: bool,
    with_velocity: bool,
) -> (Vec<ExprId>, Motion) {
    let (mut tau, cp) = newton_euler_terms(
        g,
        robot,
        NewtonEulerTerms {
            gravity,
            velocity: with_velocity,
            qdd: None,
        },
    );
    // Gravity alone does no work on a first revolute joint whose axis is vertical (the
    // potential energy does not depend on its angle): its torque is exactly zero, where the
    // pass would compute moments that cancel.
    if !with_velocity
        && let (Some(ChainJoint::Real(0)), Some(j)) = (robot.chain.first(), robot.joints.first())
        && j.kind == JointKind::Revolute
    {
        let axis = [j.k[0][2], j.k[1][2], j.k[2][2]];
        let gr = robot.gravity;
        let cross = [
            axis[1] * gr[2] - axis[2] * gr[1],
            axis[2] * gr[0] - axis[0] * gr[2],
            axis[0] * gr[1] - axis[1] * gr[0],
        ];
        if cross == [0.0; 3] {
            tau[0] = g.zero();
        }
    }
    (tau, cp)
}

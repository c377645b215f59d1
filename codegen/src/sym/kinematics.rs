//! Forward kinematics in the base frame, the control-point pose and the geometric Jacobian.
//!
//! `R_0r = R_0,r-1 K_r Rz(angle_r)`, `o_r = o_{r-1} + R_0,r-1 (K_r dz_r e_z + p_K)`.
//! Parallel consecutive axes compose: where `K_r = 1` between two revolute joints,
//! `Rz(a) Rz(b) = Rz(a + b)`, so `R_0r` is built from the leaves `sin(q_{r-1} + q_r)` and
//! `cos(...)` (`s23`, `c23` on the PUMA) instead of products of the single-joint leaves.
//!
//! Jacobian column of chain joint `j` at the control point `p` (Siciliano et al., *Robotics*,
//! eq. 3.30): revolute `[a x (p - o); a]`, prismatic `[a; 0]`, zero for joints that do not move
//! the control point.

use vjoint_model::{ChainJoint, JointKind};

use super::robot::{SymRobot, trig_name};
use super::spatial::*;
use crate::expr::{ExprId, Graph};

/// A symbolic rotation matrix, row-major.
pub type M3 = [[ExprId; 3]; 3];

/// Base-frame pose of every body frame.
#[derive(Clone, Debug)]
pub struct ForwardKinematics {
    /// Rotation of body frame `r` in the base frame.
    pub rot: Vec<M3>,
    /// Origin of body frame `r` in the base frame.
    pub pos: Vec<V3>,
}

fn mat_const(g: &mut Graph, m: &C3) -> M3 {
    m.map(|row| row.map(|x| g.constant(x)))
}

/// `A K` for symbolic `A`, constant `K`.
fn mat_times_const(g: &mut Graph, a: &M3, k: &C3) -> M3 {
    let kt = transpose(k);
    let mut out = *a;
    for i in 0..3 {
        // row i of A K = K^T (row i of A)
        out[i] = cmul(g, &kt, a[i]);
    }
    out
}

/// `A Rz` for symbolic `A`.
fn mat_times_rz(g: &mut Graph, a: &M3, rz: &RotZ) -> M3 {
    let mut out = *a;
    for i in 0..3 {
        // row i of A Rz = Rz^T (row i of A)
        out[i] = rz.apply_t(g, a[i]);
    }
    out
}

/// `A v`.
pub fn mat_vec(g: &mut Graph, a: &M3, v: V3) -> V3 {
    [0, 1, 2].map(|i| g.dot(&a[i], &v))
}

impl ForwardKinematics {
    /// Forward kinematics of all body frames.
    pub fn new(g: &mut Graph, robot: &SymRobot) -> ForwardKinematics {
        let n = robot.joints.len();
        let mut rot: Vec<M3> = Vec::with_capacity(n);
        let mut pos: Vec<V3> = Vec::with_capacity(n);
        // The rotation before the running z-angle, the running angle and its joints.
        let mut pre = mat_const(g, &IDENTITY);
        let mut angle: Option<(ExprId, Vec<usize>)> = None;
        for r in 0..n {
            let j = &robot.joints[r];
            let parent_rot = if r == 0 {
                mat_const(g, &IDENTITY)
            } else {
                rot[r - 1]
            };
            let parent_pos = if r == 0 { vzero(g) } else { pos[r - 1] };
            let offset = robot.joint_offset(g, r);
            let step = mat_vec(g, &parent_rot, offset);
            pos.push(vadd(g, parent_pos, step));

            let merge = j.k == IDENTITY && angle.is_some();
            let (sum, joints) = match (merge, angle.take()) {
                (true, Some((a, mut js))) => {
                    let s = g.add(a, j.angle);
                    if j.kind == JointKind::Revolute {
                        js.push(r);
                    }
                    (s, js)
                }
                _ => {
                    pre = mat_times_const(g, &parent_rot, &j.k);
                    let js = if j.kind == JointKind::Revolute {
                        vec![r]
                    } else {
                        vec![]
                    };
                    (j.angle, js)
                }
            };
            let rz = if let Some(a) = g.as_const(sum) {
                let (s, c) = crate::expr::sin_cos_of_const_angle(a);
                RotZ {
                    s: g.constant(s),
                    c: g.constant(c),
                }
            } else if sum == j.angle {
                j.rz
            } else {
                let s = g.sin(sum);
                let c = g.cos(sum);
                if joints.len() > 1 {
                    g.set_name(s, &trig_name("s", &joints));
                    g.set_name(c, &trig_name("c", &joints));
                }
                RotZ { s, c }
            };
            rot.push(mat_times_rz(g, &pre, &rz));
            angle = Some((sum, joints));
            // Frame origins and joint axes read as `p4_x`, `z4_x` in the kernels.
            let frame = r + 1;
            name_v3(g, pos[r], &format!("p{frame}"));
            let m = rot[r];
            name_v3(g, [m[0][2], m[1][2], m[2][2]], &format!("z{frame}"));
        }
        ForwardKinematics { rot, pos }
    }

    /// Rotation and origin of a body (`None`: the base).
    pub fn frame(&self, g: &mut Graph, body: Option<usize>) -> (M3, V3) {
        match body {
            None => (mat_const(g, &IDENTITY), vzero(g)),
            Some(r) => (self.rot[r], self.pos[r]),
        }
    }

    /// The control point: its rotation (of its DH frame) and position in the base frame.
    pub fn control_point(&self, g: &mut Graph, robot: &SymRobot) -> (M3, V3) {
        let (r, o) = self.frame(g, robot.cp_body);
        let off = vconst(g, robot.cp_offset);
        let d = mat_vec(g, &r, off);
        let p = vadd(g, o, d);
        (mat_times_const(g, &r, &robot.cp_rot), p)
    }

    /// The 6 x (n+v) geometric Jacobian at the control point, rows `[v; w]`, base frame.
    pub fn jacobian(&self, g: &mut Graph, robot: &SymRobot) -> Vec<[ExprId; 6]> {
        let (_, p) = self.control_point(g, robot);
        let mut cols = Vec::with_capacity(robot.dof());
        for k in 0..robot.dof() {
            if !robot.moves_control_point(k) {
                cols.push([g.zero(); 6]);
                continue;
            }
            let (body, ang, lin) = robot.motion_subspace(k);
            let (r, o) = self.frame(g, body);
            let kind = match robot.chain[k] {
                ChainJoint::Real(i) => robot.joints[i].kind,
                ChainJoint::Virtual(v) => robot.virtuals[v].kind,
            };
            let col = match kind {
                JointKind::Revolute => {
                    let a_local = vconst(g, ang);
                    let a = mat_vec(g, &r, a_local);
                    // a point on the axis: the body point whose velocity is zero; for real
                    // joints the origin, for virtual ones `origin`.
                    let point = match robot.chain[k] {
                        ChainJoint::Real(_) => o,
                        ChainJoint::Virtual(v) => {
                            let ol = vconst(g, robot.virtuals[v].origin);
                            let d = mat_vec(g, &r, ol);
                            vadd(g, o, d)
                        }
                    };
                    let arm = vsub(g, p, point);
                    let v = cross(g, a, arm);
                    [v[0], v[1], v[2], a[0], a[1], a[2]]
                }
                JointKind::Prismatic => {
                    let a_local = vconst(g, lin);
                    let a = mat_vec(g, &r, a_local);
                    let z = g.zero();
                    [a[0], a[1], a[2], z, z, z]
                }
            };
            cols.push(col);
        }
        cols
    }
}

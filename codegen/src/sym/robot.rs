//! The model recast for symbolic recursion: one *body frame* per real joint, in which that
//! joint's axis is `z` through the origin, and constant transforms between them.
//!
//! Both DH conventions reduce to the same step from body `r-1` to body `r`:
//! `x_parent = K (Rz(theta_r [+ q_r]) (x + (d_r [+ q_r]) e_z)) + p_K`, with
//! - modified (Craig): `K = RotX(alpha_{r-1})`, `p_K = (a_{r-1}, 0, 0)`; the body frame is the
//!   DH frame `r` itself;
//! - standard: the previous row's `TransX(a_{r-1}) RotX(alpha_{r-1})` (identity for the first
//!   joint); the body frame is the DH frame `r` *before* its own `TransX(a_r) RotX(alpha_r)`, so
//!   link inertias, virtual axes and the control point, given in DH frame `r`, are mapped into
//!   the body frame once, numerically, at generation time.
//!
//! Right angles give exact 0 and +-1 entries in `K`, so the rotations fold to permutations.

use vjoint_model::{Attachment, ChainJoint, DhConvention, JointKind, Model, TaskRow};

use super::spatial::*;
use crate::expr::{ExprId, Graph};

/// One real joint and its link, ready for symbolic recursion.
#[derive(Clone, Debug)]
pub struct SymJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Constant rotation from the parent body frame.
    pub k: C3,
    /// Constant offset from the parent body frame.
    pub p_k: [f64; 3],
    /// The rotation about the joint axis (symbolic for revolute joints, constant otherwise).
    pub rz: RotZ,
    /// Its double-angle products (used when rotating inertias).
    pub dbl: DoubleAngle,
    /// Displacement along the joint axis (symbolic for prismatic joints).
    pub dz: ExprId,
    /// Angle of `rz` as an expression (`q + theta` or the constant `theta`).
    pub angle: ExprId,
    /// Link inertia in the body frame (constant).
    pub inertia: BodyInertia,
    /// Reflected rotor inertia on the diagonal.
    pub rotor: f64,
    /// Index of this joint in the augmented chain.
    pub chain_index: usize,
}

/// A virtual joint, expressed in the body frame it rides on.
#[derive(Clone, Debug)]
pub struct SymVirtual {
    /// The body it rides on: `None` for the base.
    pub body: Option<usize>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the body frame.
    pub axis: [f64; 3],
    /// A point on the axis in the body frame.
    pub origin: [f64; 3],
    /// Its own diagonal entry of M.
    pub inertia: f64,
    /// Index in the augmented chain.
    pub chain_index: usize,
}

/// The model on the graph: joints, virtual joints and the control point, plus the inputs.
#[derive(Clone, Debug)]
pub struct SymRobot {
    /// Real joints, base to tip.
    pub joints: Vec<SymJoint>,
    /// Virtual joints in spec order.
    pub virtuals: Vec<SymVirtual>,
    /// The augmented chain.
    pub chain: Vec<ChainJoint>,
    /// Body the control point rides on (`None`: base).
    pub cp_body: Option<usize>,
    /// Control point offset in that body frame.
    pub cp_offset: [f64; 3],
    /// Rotation from that body frame to the control point's (DH) frame.
    pub cp_rot: C3,
    /// The last chain index whose joint moves the control point.
    pub cp_last_chain_index: Option<usize>,
    /// Task rows.
    pub task_rows: Vec<TaskRow>,
    /// Gravity in the base frame.
    pub gravity: [f64; 3],
    /// Inputs `q[i]` (real joint positions).
    pub q: Vec<ExprId>,
    /// Inputs `qd[k]` (augmented velocities, chain order).
    pub qd: Vec<ExprId>,
}

/// Name of a sin/cos leaf for the sum of the given (0-based) joints: `s1`, `s23`, `s_10_11`.
pub fn trig_name(prefix: &str, joints: &[usize]) -> String {
    if joints.iter().all(|&j| j < 9) {
        let digits: String = joints.iter().map(|j| (j + 1).to_string()).collect();
        format!("{prefix}{digits}")
    } else {
        let parts: Vec<String> = joints.iter().map(|j| (j + 1).to_string()).collect();
        format!("{prefix}_{}", parts.join("_"))
    }
}

fn inertia_to_body(rot: &C3, pos: [f64; 3], com: [f64; 3], ic: &C3) -> ([f64; 3], C3) {
    let com_b = {
        let c = cmatvec(rot, com);
        [c[0] + pos[0], c[1] + pos[1], c[2] + pos[2]]
    };
    let ic_b = cmatmul(&cmatmul(rot, ic), &transpose(rot));
    (com_b, ic_b)
}

impl SymRobot {
    /// Build the symbolic robot, creating the inputs `q[i]` and `qd[k]` and the sin/cos leaves.
    pub fn new(g: &mut Graph, model: &Model) -> SymRobot {
        let n = model.n_real();
        let q: Vec<ExprId> = (0..n).map(|i| g.input(&format!("q[{i}]"))).collect();
        let qd: Vec<ExprId> = (0..model.dof())
            .map(|k| g.input(&format!("qd[{k}]")))
            .collect();
        let real_index = model.real_chain_indices();
        let virtual_index = model.virtual_chain_indices();

        // Post transforms (standard DH only): DH frame r = post_r applied in body frame r.
        let post = |r: usize| -> (C3, [f64; 3]) {
            match model.dh {
                DhConvention::Modified => (IDENTITY, [0.0; 3]),
                DhConvention::Standard => {
                    let j = &model.joints[r];
                    (rot_x(j.alpha), [j.a, 0.0, 0.0])
                }
            }
        };

        let mut joints = Vec::with_capacity(n);
        for (r, j) in model.joints.iter().enumerate() {
            let (k, p_k) = match model.dh {
                DhConvention::Modified => (rot_x(j.alpha), [j.a, 0.0, 0.0]),
                DhConvention::Standard => {
                    if r == 0 {
                        (IDENTITY, [0.0; 3])
                    } else {
                        post(r - 1)
                    }
                }
            };
            let (angle, rz, dz) = match j.kind {
                JointKind::Revolute => {
                    let theta = g.constant(j.theta);
                    let angle = g.add(q[r], theta);
                    let s = g.sin(angle);
                    let c = g.cos(angle);
                    g.set_name(s, &trig_name("s", &[r]));
                    g.set_name(c, &trig_name("c", &[r]));
                    (angle, RotZ { s, c }, g.constant(j.d))
                }
                JointKind::Prismatic => {
                    let (s, c) = crate::expr::sin_cos_of_const_angle(j.theta);
                    let d = g.constant(j.d);
                    let dz = g.add(q[r], d);
                    let angle = g.constant(j.theta);
                    (
                        angle,
                        RotZ {
                            s: g.constant(s),
                            c: g.constant(c),
                        },
                        dz,
                    )
                }
            };
            let dbl = DoubleAngle::new(g, &rz);
            let (prot, ppos) = post(r);
            let (com, ic) = inertia_to_body(&prot, ppos, j.link.com, &j.link.inertia);
            let inertia = BodyInertia::constant(g, j.link.mass, com, &ic);
            joints.push(SymJoint {
                kind: j.kind,
                k,
                p_k,
                rz,
                dbl,
                dz,
                angle,
                inertia,
                rotor: j.rotor_inertia,
                chain_index: real_index[r],
            });
        }

        let virtuals = model
            .virtual_joints
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (body, axis, origin) = match v.after {
                    Attachment::Base => (None, v.axis, v.origin),
                    Attachment::Joint(k) => {
                        let (rot, pos) = post(k);
                        let o = cmatvec(&rot, v.origin);
                        (
                            Some(k),
                            cmatvec(&rot, v.axis),
                            [o[0] + pos[0], o[1] + pos[1], o[2] + pos[2]],
                        )
                    }
                };
                SymVirtual {
                    body,
                    kind: v.kind,
                    axis,
                    origin,
                    inertia: v.inertia,
                    chain_index: virtual_index[i],
                }
            })
            .collect();

        let (cp_body, cp_offset, cp_rot) = match model.control_point.frame {
            Attachment::Base => (None, model.control_point.offset, IDENTITY),
            Attachment::Joint(k) => {
                let (rot, pos) = post(k);
                let o = cmatvec(&rot, model.control_point.offset);
                (Some(k), [o[0] + pos[0], o[1] + pos[1], o[2] + pos[2]], rot)
            }
        };
        // Joints up to the control point's body, and the virtual joints riding on it, move it.
        let cp_last_chain_index = match cp_body {
            None => model
                .chain
                .iter()
                .rposition(|j| {
                    matches!(j, ChainJoint::Virtual(v) if model.virtual_joints[*v].after == Attachment::Base)
                }),
            Some(k) => {
                let mut last = real_index[k];
                while last + 1 < model.dof()
                    && matches!(model.chain[last + 1], ChainJoint::Virtual(_))
                {
                    last += 1;
                }
                Some(last)
            }
        };

        SymRobot {
            joints,
            virtuals,
            chain: model.chain.clone(),
            cp_body,
            cp_offset,
            cp_rot,
            cp_last_chain_index,
            task_rows: model.task_rows.clone(),
            gravity: model.gravity,
            q,
            qd,
        }
    }

    /// Number of augmented joints.
    pub fn dof(&self) -> usize {
        self.chain.len()
    }

    /// Whether chain joint `k` moves the control point.
    pub fn moves_control_point(&self, k: usize) -> bool {
        self.cp_last_chain_index.is_some_and(|last| k <= last)
    }

    /// Body frame of chain joint `k` (`None`: base) and its motion subspace there:
    /// `(angular, linear)` with the linear part the velocity of the body origin.
    pub fn motion_subspace(&self, k: usize) -> (Option<usize>, [f64; 3], [f64; 3]) {
        match self.chain[k] {
            ChainJoint::Real(r) => match self.joints[r].kind {
                JointKind::Revolute => (Some(r), [0.0, 0.0, 1.0], [0.0; 3]),
                JointKind::Prismatic => (Some(r), [0.0; 3], [0.0, 0.0, 1.0]),
            },
            ChainJoint::Virtual(v) => {
                let vj = &self.virtuals[v];
                match vj.kind {
                    JointKind::Revolute => {
                        let (o, a) = (vj.origin, vj.axis);
                        // velocity of the body origin for a unit rotation about the axis
                        // through o: a x (0 - o) = o x a.
                        let lin = [
                            o[1] * a[2] - o[2] * a[1],
                            o[2] * a[0] - o[0] * a[2],
                            o[0] * a[1] - o[1] * a[0],
                        ];
                        (vj.body, a, lin)
                    }
                    JointKind::Prismatic => (vj.body, [0.0; 3], vj.axis),
                }
            }
        }
    }

    /// Own diagonal inertia of chain joint `k` (rotor or virtual inertia).
    pub fn own_inertia(&self, k: usize) -> f64 {
        match self.chain[k] {
            ChainJoint::Real(r) => self.joints[r].rotor,
            ChainJoint::Virtual(v) => self.virtuals[v].inertia,
        }
    }

    /// The origin of body `r` in its parent body frame: `K (0, 0, dz) + p_K`.
    pub fn joint_offset(&self, g: &mut Graph, r: usize) -> V3 {
        let j = &self.joints[r];
        let z = g.zero();
        let kz = cmul(g, &j.k, [z, z, j.dz]);
        let pk = vconst(g, j.p_k);
        vadd(g, kz, pk)
    }

    /// The rotation of body `r` in its parent.
    pub fn joint_rot(&self, r: usize) -> JointRot {
        JointRot {
            k: self.joints[r].k,
            z: self.joints[r].rz,
        }
    }
}

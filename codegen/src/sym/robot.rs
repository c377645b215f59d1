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
//! - URDF-style (`frame_r = frame_{r-1} Trans(xyz) Rpy(rpy) Rot(axis, q)`): body frame `r` is
//!   the joint frame times a constant rotation `B_r` with `B_r e_z = axis` (a signed
//!   permutation when the axis lies along a frame axis, see [`axis_basis`]), so
//!   `K_0 = B_{r-1}^T Rpy B_r`, `p_K = B_{r-1}^T xyz`; a rotation about the joint axis inside
//!   `K_0` is taken out as the angle offset `theta` ([`split_axis_rotation`]), which leaves `K`
//!   the identity or a signed permutation whenever the axis of joint `r` lies along an axis of
//!   body `r-1`. Body origins then slide along their axes where that merges offsets (DH's `d`
//!   freedom, `slide_origins`). Link inertias, virtual axes and the control point, given in
//!   joint frame `r`, are mapped into the body frame at generation time (`B_r^T` and the
//!   slide), like the standard DH post transform.
//!
//! Right angles give exact 0 and +-1 entries in `K` (the angles go through
//! [`crate::expr::sin_cos_of_const_angle`] and the products of such matrices are exact), so the
//! rotations fold to permutations; other rotations fold into constants. The control point's
//! `rpy` is composed the same way into [`SymRobot::cp_rot`].

use vjoint_model::{
    Attachment, ChainJoint, DhConvention, DhRow, JointKind, JointPlacement, Model, Placement,
    TwistRow,
};

use super::spatial::*;
use crate::expr::{BodyFrame, ExprId, Graph};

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
    /// The link's mass.
    pub mass: f64,
    /// The link's centre of mass in the body frame.
    pub com: [f64; 3],
    /// The link's rotational inertia about its centre of mass, in body axes.
    pub ic: C3,
    /// Whether `com` and `ic` are the spec's own numbers (no post transform moved them into
    /// the body frame), so the spec's parameter names (`rc3x`, `Ixx3`) label them.
    pub spec_inertia: bool,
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
    /// Rotation from that body frame to the control frame (the joint's own frame turned by
    /// the control point's `rpy`): its columns are the control frame's axes in the body frame.
    pub cp_rot: C3,
    /// The last chain index whose joint moves the control point.
    pub cp_last_chain_index: Option<usize>,
    /// Task rows.
    pub task_rows: Vec<TwistRow>,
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

/// `RotY(beta)` with exact entries for multiples of pi/2.
fn rot_y(beta: f64) -> C3 {
    let (s, c) = crate::expr::sin_cos_of_const_angle(beta);
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// `Rz(yaw) Ry(pitch) Rx(roll)` of `rpy = [roll, pitch, yaw]`, exact for multiples of pi/2.
pub fn rpy_exact(rpy: [f64; 3]) -> C3 {
    cmatmul(&cmatmul(&rot_z(rpy[2]), &rot_y(rpy[1])), &rot_x(rpy[0]))
}

/// A rotation `B` (columns: the body axes in the joint frame) with `B e_z = axis` for a unit
/// `axis`: a signed permutation (right-handed) when the axis is along a frame axis, otherwise
/// `z = axis`, `x` the frame axis least aligned with it made orthogonal, `y = z x x`.
pub fn axis_basis(axis: [f64; 3]) -> C3 {
    let cols: Option<[[f64; 3]; 3]> = match axis {
        [0.0, 0.0, 1.0] => Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        [0.0, 0.0, -1.0] => Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
        [1.0, 0.0, 0.0] => Some([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]),
        [-1.0, 0.0, 0.0] => Some([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
        [0.0, 1.0, 0.0] => Some([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        [0.0, -1.0, 0.0] => Some([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
        _ => None,
    };
    let [x, y, z] = cols.unwrap_or_else(|| {
        let z = axis;
        let k = (0..3)
            .min_by(|&i, &j| z[i].abs().total_cmp(&z[j].abs()))
            .unwrap_or(0);
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let ez = z[k];
        let x = [e[0] - ez * z[0], e[1] - ez * z[1], e[2] - ez * z[2]];
        let n = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let x = x.map(|v| v / n);
        let y = [
            z[1] * x[2] - z[2] * x[1],
            z[2] * x[0] - z[0] * x[2],
            z[0] * x[1] - z[1] * x[0],
        ];
        [x, y, z]
    });
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

/// Whether `v` is exactly `+-e_i` for some `i`.
fn signed_unit(v: [f64; 3]) -> bool {
    v.iter().filter(|x| **x == 0.0).count() == 2 && v.iter().any(|x| x.abs() == 1.0)
}

/// Split a constant rotation `K_0 = K Rz(theta)`: where the joint axis `K_0 e_z` is exactly a
/// body axis of the parent, `K` is the identity (axis `+z`, so parallel axes still merge into
/// `s23`-style sums) or the signed permutation closest to `K_0`, and `theta` the rest (exactly
/// 0 when `K_0` is itself such a matrix); otherwise `(K_0, 0)`.
pub fn split_axis_rotation(k0: &C3) -> (C3, f64) {
    let col = |m: &C3, j: usize| [m[0][j], m[1][j], m[2][j]];
    let (c0, c2) = (col(k0, 0), col(k0, 2));
    if !signed_unit(c2) {
        return (*k0, 0.0);
    }
    let px = if c2 == [0.0, 0.0, 1.0] {
        [1.0, 0.0, 0.0]
    } else {
        // the frame axis orthogonal to c2 closest to c0, with its sign
        let mut best = [0.0; 3];
        let mut m = -1.0;
        for i in 0..3 {
            if c2[i] == 0.0 && c0[i].abs() > m {
                m = c0[i].abs();
                best = [0.0; 3];
                best[i] = if c0[i] < 0.0 { -1.0 } else { 1.0 };
            }
        }
        best
    };
    let py = [
        c2[1] * px[2] - c2[2] * px[1],
        c2[2] * px[0] - c2[0] * px[2],
        c2[0] * px[1] - c2[1] * px[0],
    ];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let theta = dot(c0, py).atan2(dot(c0, px));
    let k = [
        [px[0], py[0], c2[0]],
        [px[1], py[1], c2[1]],
        [px[2], py[2], c2[2]],
    ];
    (k, theta)
}

/// One real joint's placement as the body-frame step: `(K, p_K, theta, d)` and the post
/// transform `(rot, pos)` that maps coordinates in the joint's own frame (DH frame or URDF
/// joint frame) to its body frame: `x_body = rot x_joint + pos`.
#[derive(Clone, Copy)]
struct Step {
    k: C3,
    p_k: [f64; 3],
    theta: f64,
    d: f64,
    post_rot: C3,
    post_pos: [f64; 3],
}

fn dh_row(model: &Model, r: usize) -> DhRow {
    match model.joints[r].placement {
        JointPlacement::Dh(row) => row,
        JointPlacement::Urdf(_) => DhRow::default(),
    }
}

/// The body-frame steps of every real joint, base to tip.
fn steps(model: &Model) -> Vec<Step> {
    let n = model.n_real();
    match model.placement {
        Placement::Dh(dh) => (0..n)
            .map(|r| {
                let row = dh_row(model, r);
                let (k, p_k) = match dh {
                    DhConvention::Modified => (rot_x(row.alpha), [row.a, 0.0, 0.0]),
                    DhConvention::Standard if r == 0 => (IDENTITY, [0.0; 3]),
                    DhConvention::Standard => {
                        let prev = dh_row(model, r - 1);
                        (rot_x(prev.alpha), [prev.a, 0.0, 0.0])
                    }
                };
                let (post_rot, post_pos) = match dh {
                    DhConvention::Modified => (IDENTITY, [0.0; 3]),
                    DhConvention::Standard => (rot_x(row.alpha), [row.a, 0.0, 0.0]),
                };
                Step {
                    k,
                    p_k,
                    theta: row.theta,
                    d: row.d,
                    post_rot,
                    post_pos,
                }
            })
            .collect(),
        Placement::Urdf => {
            let mut out: Vec<Step> = Vec::with_capacity(n);
            let mut parent_b = IDENTITY;
            for j in &model.joints {
                let p = match j.placement {
                    JointPlacement::Urdf(p) => p,
                    JointPlacement::Dh(_) => unreachable_placement(),
                };
                let b = axis_basis(p.axis);
                let bpt = transpose(&parent_b);
                let k0 = cmatmul(&cmatmul(&bpt, &rpy_exact(p.rpy)), &b);
                let (k, theta) = split_axis_rotation(&k0);
                out.push(Step {
                    k,
                    p_k: cmatvec(&bpt, p.xyz),
                    theta,
                    d: 0.0,
                    post_rot: transpose(&b),
                    post_pos: [0.0; 3],
                });
                parent_b = b;
            }
            let coms: Vec<[f64; 3]> = model.joints.iter().map(|j| j.link.com).collect();
            slide_origins(&mut out, &coms);
            out
        }
    }
}

/// Body frame `r`'s map from the joint's own frame (its post transform), for the labels of
/// the link's parameters moved into it, and what the frame is in words.
fn body_frame(model: &Model, r: usize, st: &Step) -> BodyFrame {
    let joint = r + 1;
    let words = match model.placement {
        Placement::Dh(_) => format!(
            "body frame {joint} (DH frame {joint} before its `TransX(a{joint}) RotX(alpha{joint})`)"
        ),
        Placement::Urdf if st.post_pos == [0.0; 3] => {
            format!("body frame {joint} (joint {joint}'s frame turned so that its axis is `z`)")
        }
        Placement::Urdf => format!(
            "body frame {joint} (joint {joint}'s frame turned so that its axis is `z`,\nits origin slid along the axis)"
        ),
    };
    BodyFrame {
        rot: st.post_rot,
        pos: st.post_pos,
        words,
    }
}

/// `o x a`: the velocity of the body origin for a unit rotation about the axis `a` through
/// `o` (`a x (0 - o)`).
fn moment(o: [f64; 3], a: [f64; 3]) -> [f64; 3] {
    [
        o[1] * a[2] - o[2] * a[1],
        o[2] * a[0] - o[0] * a[2],
        o[0] * a[1] - o[1] * a[0],
    ]
}

/// Number of non-zero entries.
fn nnz(v: [f64; 3]) -> usize {
    v.iter().filter(|x| **x != 0.0).count()
}

/// The constant origin of body `r` in its parent for a revolute joint: `K (0, 0, d) + p_K`.
fn step_offset(st: &Step) -> [f64; 3] {
    let kz = [st.k[0][2] * st.d, st.k[1][2] * st.d, st.k[2][2] * st.d];
    [kz[0] + st.p_k[0], kz[1] + st.p_k[1], kz[2] + st.p_k[2]]
}

/// DH's `d` freedom for URDF placements: slide body `r`'s origin along its own axis by the
/// next joint's constant offset along that axis (the z entry of `K (0, 0, d) + p_K` of joint
/// `r + 1`, in body `r`'s coordinates), wherever that does not add non-zero offset entries.
/// Walked tip to base, so offsets along a run of parallel axes collect into one (the UR5's
/// 0.13585 - 0.1197 + 0.093 along its shoulder, elbow and wrist axes: DH's `d4`). Everything
/// given in joint frame `r` follows through its post transform.
fn slide_origins(steps: &mut [Step], coms: &[[f64; 3]]) {
    // the link's centre of mass in body coordinates: a non-zero entry costs in M and g
    let com = |st: &Step, r: usize| {
        let c = cmatvec(&st.post_rot, coms[r]);
        [
            c[0] + st.post_pos[0],
            c[1] + st.post_pos[1],
            c[2] + st.post_pos[2],
        ]
    };
    for r in (0..steps.len().saturating_sub(1)).rev() {
        let s = step_offset(&steps[r + 1])[2];
        if s == 0.0 {
            continue;
        }
        let before =
            nnz(step_offset(&steps[r])) + nnz(step_offset(&steps[r + 1])) + nnz(com(&steps[r], r));
        let mut moved = Step {
            d: steps[r].d + s,
            ..steps[r]
        };
        moved.post_pos[2] -= s;
        let mut next = steps[r + 1];
        next.p_k[2] -= s;
        // exactly zero: the z entry of K (0, 0, d) + p_K minus itself
        let mut off = step_offset(&next);
        if off[2] != 0.0 {
            next.p_k[2] -= off[2];
            off = step_offset(&next);
        }
        if off[2] == 0.0 && nnz(step_offset(&moved)) + nnz(off) + nnz(com(&moved, r)) <= before {
            steps[r] = moved;
            steps[r + 1] = next;
        }
    }
}

/// A validated model never mixes placement forms; a hand-built one that does gets the
/// identity placement for its DH rows.
fn unreachable_placement() -> vjoint_model::UrdfPlacement {
    vjoint_model::UrdfPlacement {
        xyz: [0.0; 3],
        rpy: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
    }
}

impl SymRobot {
    /// Build the symbolic robot, creating the inputs `q[i]` and `qd[k]` and the sin/cos leaves.
    pub fn new(g: &mut Graph, model: &Model) -> SymRobot {
        let n = model.n_real();
        g.label_gravity(model.gravity);
        let q: Vec<ExprId> = (0..n).map(|i| g.input(&format!("q[{i}]"))).collect();
        let qd: Vec<ExprId> = (0..model.dof())
            .map(|k| g.input(&format!("qd[{k}]")))
            .collect();
        let real_index = model.real_chain_indices();
        let virtual_index = model.virtual_chain_indices();

        // The body-frame step of every joint and its post transform (joint frame -> body).
        let steps = steps(model);
        let post = |r: usize| -> (C3, [f64; 3]) { (steps[r].post_rot, steps[r].post_pos) };

        let mut joints = Vec::with_capacity(n);
        for (r, j) in model.joints.iter().enumerate() {
            let Step {
                k, p_k, theta, d, ..
            } = steps[r];
            let (angle, rz, dz) = match j.kind {
                JointKind::Revolute => {
                    let theta = g.constant(theta);
                    let angle = g.add(q[r], theta);
                    let s = g.sin(angle);
                    let c = g.cos(angle);
                    g.set_name(s, &trig_name("s", &[r]));
                    g.set_name(c, &trig_name("c", &[r]));
                    (angle, RotZ { s, c }, g.constant(d))
                }
                JointKind::Prismatic => {
                    let (s, c) = crate::expr::sin_cos_of_const_angle(theta);
                    let d = g.constant(d);
                    let dz = g.add(q[r], d);
                    let angle = g.constant(theta);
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
            let frame = (com != j.link.com || ic != j.link.inertia)
                .then(|| body_frame(model, r, &steps[r]));
            g.label_link(r + 1, j, frame.as_ref(), com, &ic);
            joints.push(SymJoint {
                kind: j.kind,
                k,
                p_k,
                rz,
                dbl,
                dz,
                angle,
                inertia,
                mass: j.link.mass,
                com,
                ic,
                spec_inertia: com == j.link.com && ic == j.link.inertia,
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
                let frame = match v.after {
                    Attachment::Joint(k) if axis != v.axis || origin != v.origin => {
                        Some(body_frame(model, k, &steps[k]))
                    }
                    _ => None,
                };
                let turns = v.kind == JointKind::Revolute;
                let m = turns.then(|| moment(origin, axis));
                g.label_virtual(i + 1, v, frame.as_ref(), axis, origin, m);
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

        let cp_turn = rpy_exact(model.control_point.rpy);
        let (cp_body, cp_offset, cp_rot) = match model.control_point.frame {
            Attachment::Base => (None, model.control_point.offset, cp_turn),
            Attachment::Joint(k) => {
                let (rot, pos) = post(k);
                let o = cmatvec(&rot, model.control_point.offset);
                (
                    Some(k),
                    [o[0] + pos[0], o[1] + pos[1], o[2] + pos[2]],
                    cmatmul(&rot, &cp_turn),
                )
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
                        (vj.body, a, moment(o, a))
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

//! Forward kinematics of the augmented chain: the placement transforms of the real joints (DH
//! rows or URDF-style origins and axes), the virtual displacements inserted after them, every
//! frame in the base frame, the joint axes, and the control point.
//!
//! The chain is walked base to tip (Craig 2005, ch. 3; Spong, Hutchinson, Vidyasagar 2006,
//! ch. 3). A running transform `T` starts at the identity (the base frame 0) and, for each entry
//! of [`Model::chain`]:
//! - real joint `i`: `T <- T * A_i(q_i)` with [`joint_transform`] (the DH transform
//!   [`dh_transform`], or [`urdf_transform`]: origin then motion about the axis); the result is
//!   link frame `i`, to which link `i` is rigidly attached;
//! - virtual joint: `T <- T * V(q_v)` with [`virtual_transform`], expressed in the frame it rides
//!   on, so everything downstream (the next DH transform, later links, the control point) is
//!   composed after it.

use faer::Mat;
use vjoint_model::{
    Attachment, ChainJoint, DhConvention, DhRow, Joint, JointKind, JointPlacement, Model,
    Placement, UrdfPlacement, VirtualJoint, rpy_matrix,
};

use crate::math::{IDENTITY3, M3, V3, add, axis_angle, mat_mul, mat_vec, scale};

/// A rigid transform `p -> R p + t` (rotation `R`, translation `t`): the pose of a frame in
/// its parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation `R` (row-major 3x3); its columns are the frame's axes in the parent frame.
    pub rotation: [[f64; 3]; 3],
    /// Translation `t`: the frame's origin in the parent frame (m).
    pub translation: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Transform = Transform {
        rotation: IDENTITY3,
        translation: [0.0; 3],
    };

    /// Pure rotation by `angle` (rad) about the x axis: `RotX(angle)`.
    pub fn rot_x(angle: f64) -> Transform {
        Transform::rotation_about([1.0, 0.0, 0.0], angle)
    }

    /// Pure rotation by `angle` (rad) about the z axis: `RotZ(angle)`.
    pub fn rot_z(angle: f64) -> Transform {
        Transform::rotation_about([0.0, 0.0, 1.0], angle)
    }

    /// Pure rotation by `angle` (rad) about the unit vector `axis` (Rodrigues' formula).
    pub fn rotation_about(axis: [f64; 3], angle: f64) -> Transform {
        Transform {
            rotation: axis_angle(axis, angle),
            translation: [0.0; 3],
        }
    }

    /// Pure translation by `t` (m).
    pub fn translation(t: [f64; 3]) -> Transform {
        Transform {
            rotation: IDENTITY3,
            translation: t,
        }
    }

    /// Composition `self * other` (apply `other` first, then `self`).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: add(mat_vec(&self.rotation, other.translation), self.translation),
        }
    }

    /// The point `R p + t`.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        add(mat_vec(&self.rotation, p), self.translation)
    }

    /// The free vector `R v`.
    pub fn transform_vector(&self, v: [f64; 3]) -> [f64; 3] {
        mat_vec(&self.rotation, v)
    }

    /// Homogeneous 4x4 matrix `[[R, t], [0 0 0 1]]`, row-major.
    pub fn to_homogeneous(&self) -> [[f64; 4]; 4] {
        let r = &self.rotation;
        let t = &self.translation;
        [
            [r[0][0], r[0][1], r[0][2], t[0]],
            [r[1][0], r[1][1], r[1][2], t[1]],
            [r[2][0], r[2][1], r[2][2], t[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// Homogeneous 4x4 matrix as a faer matrix.
    pub fn to_mat(&self) -> Mat<f64> {
        let h = self.to_homogeneous();
        Mat::from_fn(4, 4, |i, j| h[i][j])
    }
}

/// DH transform of real joint `joint` at joint value `q` (rad or m), from the previous real
/// link frame (or the frame a preceding virtual joint left) to link frame `i`:
/// - modified (Craig): `RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d)` (revolute),
///   `RotX(alpha) TransX(a) RotZ(theta) TransZ(d + q)` (prismatic);
/// - standard: `RotZ(theta + q) TransZ(d) TransX(a) RotX(alpha)` (revolute),
///   `RotZ(theta) TransZ(d + q) TransX(a) RotX(alpha)` (prismatic).
pub fn dh_transform(dh: DhConvention, kind: JointKind, row: &DhRow, q: f64) -> Transform {
    let (theta, d) = match kind {
        JointKind::Revolute => (row.theta + q, row.d),
        JointKind::Prismatic => (row.theta, row.d + q),
    };
    let rx = Transform::rot_x(row.alpha);
    let tx = Transform::translation([row.a, 0.0, 0.0]);
    let rz = Transform::rot_z(theta);
    let tz = Transform::translation([0.0, 0.0, d]);
    match dh {
        DhConvention::Modified => rx.compose(&tx).compose(&rz).compose(&tz),
        DhConvention::Standard => rz.compose(&tz).compose(&tx).compose(&rx),
    }
}

/// URDF-style transform of a joint at value `q`, from the parent frame to this joint's frame:
/// `Trans(xyz) Rpy(rpy) Rot(axis, q)` (revolute) or `Trans(xyz) Rpy(rpy) Trans(q axis)`
/// (prismatic), with `Rpy = Rz(yaw) Ry(pitch) Rx(roll)` ([`rpy_matrix`]).
pub fn urdf_transform(kind: JointKind, p: &UrdfPlacement, q: f64) -> Transform {
    let origin = Transform {
        rotation: rpy_matrix(p.rpy),
        translation: p.xyz,
    };
    let motion = match kind {
        JointKind::Revolute => Transform::rotation_about(p.axis, q),
        JointKind::Prismatic => Transform::translation(scale(q, p.axis)),
    };
    origin.compose(&motion)
}

/// The transform of real joint `joint` at value `q` from its parent frame, in the model's
/// placement form.
///
/// # Panics
/// If the joint's placement does not match `placement` (a validated model never mixes them).
pub fn joint_transform(placement: Placement, joint: &Joint, q: f64) -> Transform {
    match (placement, &joint.placement) {
        (Placement::Dh(dh), JointPlacement::Dh(row)) => dh_transform(dh, joint.kind, row, q),
        (Placement::Urdf, JointPlacement::Urdf(p)) => urdf_transform(joint.kind, p, q),
        _ => panic!("joint placement does not match the model's placement form"),
    }
}

/// Virtual displacement `V(q)` of a virtual joint, in the frame it rides on:
/// prismatic: translation by `q * axis`; revolute: rotation by `q` about `axis` through
/// `origin`, i.e. `Trans(origin) Rot(axis, q) Trans(-origin)`.
pub fn virtual_transform(vj: &VirtualJoint, q: f64) -> Transform {
    match vj.kind {
        JointKind::Prismatic => Transform::translation(scale(q, vj.axis)),
        JointKind::Revolute => {
            let o = vj.origin;
            Transform::translation(o)
                .compose(&Transform::rotation_about(vj.axis, q))
                .compose(&Transform::translation(scale(-1.0, o)))
        }
    }
}

/// The axis of one chain joint in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxis {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit direction of the axis in the base frame.
    pub axis: [f64; 3],
    /// A point on the axis in the base frame (m); for a prismatic joint only the direction
    /// matters, the point is the origin of the frame the joint moves from.
    pub point: [f64; 3],
}

/// Everything forward kinematics gives for one augmented configuration `q` (chain order).
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// For each chain entry `k`, the frame right after its motion, in the base frame: link frame
    /// `i` for a real joint `i`, the displaced frame for a virtual joint. Length `n + v`.
    pub chain_frames: Vec<Transform>,
    /// Link frame `i` of each real joint in the base frame (after the virtual displacements
    /// upstream of it). Length `n`.
    pub link_frames: Vec<Transform>,
    /// Axis of each chain joint in the base frame. Length `n + v`. Modified DH: z of the
    /// joint's own frame `i`; standard DH: z of the frame the joint's transform starts from;
    /// URDF-style: `axis` mapped by the joint's own frame `i`, through its origin;
    /// virtual: `axis` and `origin` mapped by the frame it rides on.
    pub axes: Vec<JointAxis>,
    /// The frame that carries the control point (its attachment frame after the virtual
    /// joints inserted right after it), turned by the control point's `rpy`: the control
    /// point's orientation is its rotation.
    pub control_frame: Transform,
    /// The control point in the base frame (m).
    pub control_point: [f64; 3],
    /// Number of leading chain joints that move the control point (see
    /// [`control_chain_len`]).
    pub control_chain_len: usize,
}

/// Number of leading chain entries that move the control point: for
/// `control_point.frame = Joint(k)`, the chain index of real joint `k` plus one plus the number
/// of virtual joints riding on link `k`; for `Base`, the number of virtual joints on the base.
/// Chain joints at or beyond this index do not move the control point.
pub fn control_chain_len(model: &Model) -> usize {
    let start = match model.control_point.frame {
        Attachment::Base => 0,
        Attachment::Joint(k) => {
            model
                .chain
                .iter()
                .position(|c| *c == ChainJoint::Real(k))
                .expect("control point frame is a real joint of the chain")
                + 1
        }
    };
    let mut len = start;
    while len < model.chain.len() && matches!(model.chain[len], ChainJoint::Virtual(_)) {
        len += 1;
    }
    len
}

/// Index in the augmented chain of real joint `i`.
pub fn chain_index_of_real(model: &Model, i: usize) -> usize {
    model
        .chain
        .iter()
        .position(|c| *c == ChainJoint::Real(i))
        .expect("real joint is in the chain")
}

/// Forward kinematics of the augmented chain at `q` (length `n + v`, chain order; virtual
/// entries may be non-zero).
///
/// # Panics
/// If `q.len() != model.dof()`.
pub fn forward_kinematics(model: &Model, q: &[f64]) -> Kinematics {
    assert_eq!(
        q.len(),
        model.dof(),
        "q must have n + v entries (chain order)"
    );
    let mut current = Transform::IDENTITY;
    let mut chain_frames = Vec::with_capacity(model.dof());
    let mut link_frames = vec![Transform::IDENTITY; model.n_real()];
    let mut axes = Vec::with_capacity(model.dof());
    for (k, entry) in model.chain.iter().enumerate() {
        let before = current;
        match *entry {
            ChainJoint::Real(i) => {
                let joint = &model.joints[i];
                current = before.compose(&joint_transform(model.placement, joint, q[k]));
                // The axis: z of the DH frame it turns about, or the URDF axis in the joint's
                // own frame (which the motion leaves fixed), through that frame's origin.
                let (axis_frame, local_axis) = match (model.placement, &joint.placement) {
                    (Placement::Dh(DhConvention::Standard), _) => (&before, [0.0, 0.0, 1.0]),
                    (_, JointPlacement::Urdf(p)) => (&current, p.axis),
                    _ => (&current, [0.0, 0.0, 1.0]),
                };
                axes.push(JointAxis {
                    kind: joint.kind,
                    axis: axis_frame.transform_vector(local_axis),
                    point: axis_frame.translation,
                });
                link_frames[i] = current;
            }
            ChainJoint::Virtual(v) => {
                let vj = &model.virtual_joints[v];
                axes.push(JointAxis {
                    kind: vj.kind,
                    axis: before.transform_vector(vj.axis),
                    point: before.transform_point(vj.origin),
                });
                current = before.compose(&virtual_transform(vj, q[k]));
            }
        }
        chain_frames.push(current);
    }
    let len = control_chain_len(model);
    let carrier = if len == 0 {
        Transform::IDENTITY
    } else {
        chain_frames[len - 1]
    };
    let control_frame = Transform {
        rotation: mat_mul(&carrier.rotation, &rpy_matrix(model.control_point.rpy)),
        translation: carrier.translation,
    };
    let control_point = carrier.transform_point(model.control_point.offset);
    Kinematics {
        chain_frames,
        link_frames,
        axes,
        control_frame,
        control_point,
        control_chain_len: len,
    }
}

/// Pose of the control point, a 4x4 homogeneous matrix in the base frame: rotation of the
/// control frame, translation = control point. `q`: length `n + v`.
pub fn pose(model: &Model, q: &[f64]) -> Mat<f64> {
    let k = forward_kinematics(model, q);
    Transform {
        rotation: k.control_frame.rotation,
        translation: k.control_point,
    }
    .to_mat()
}

/// Positions of the link centres of mass in the base frame (m), one per real joint.
pub fn link_coms(model: &Model, kin: &Kinematics) -> Vec<V3> {
    model
        .joints
        .iter()
        .zip(&kin.link_frames)
        .map(|(j, f)| f.transform_point(j.link.com))
        .collect()
}

/// Inertia tensor of link `i` about its centre of mass in base coordinates, `R I R^T`.
pub(crate) fn link_inertia_base(model: &Model, kin: &Kinematics, i: usize) -> M3 {
    let r = &kin.link_frames[i].rotation;
    mat_mul(
        &mat_mul(r, &model.joints[i].link.inertia),
        &crate::math::transpose(r),
    )
}

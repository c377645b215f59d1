//! The validated robot model: what every other stage (the generator, the reference, the
//! runtime configuration) reads. Immutable once built; see [`crate::load`].

use std::fmt;

/// DH convention of the joint table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    /// Craig's modified DH: `T_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)`.
    Modified,
    /// Standard DH: `T_{i-1,i} = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`.
    Standard,
}

/// How the real joints of a model are placed: one form for the whole chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// A DH row per joint ([`JointPlacement::Dh`]) in this convention (`dh = "..."`).
    Dh(DhConvention),
    /// URDF-style origin and axis per joint ([`JointPlacement::Urdf`], `placement = "urdf"`).
    Urdf,
}

/// One DH row (the meaning of `a` and `alpha` depends on the [`DhConvention`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DhRow {
    /// `a` (m): `a_{i-1}` for modified, `a_i` for standard.
    pub a: f64,
    /// `alpha` (rad): `alpha_{i-1}` for modified, `alpha_i` for standard.
    pub alpha: f64,
    /// `d` (m); added to the joint variable if prismatic.
    pub d: f64,
    /// `theta` (rad); added to the joint variable if revolute.
    pub theta: f64,
}

/// A URDF-style placement: `frame_i = frame_{i-1} * Trans(xyz) * Rpy(rpy) * Motion(axis, q)`,
/// with `Motion` a rotation by `q` about `axis` (revolute) or a translation by `q axis`
/// (prismatic). `frame_{i-1}` is the previous real joint's frame (after the virtual joints on
/// it), the base frame for the first joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrdfPlacement {
    /// Origin of this joint's frame in the parent frame (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad) of this joint's frame in the parent frame:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (see [`rpy_matrix`]).
    pub rpy: [f64; 3],
    /// Unit joint axis in this joint's frame.
    pub axis: [f64; 3],
}

/// The placement of one real joint; its variant always matches the model's [`Placement`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointPlacement {
    /// A DH row, in the convention of [`Model::placement`].
    Dh(DhRow),
    /// A URDF-style origin and axis.
    Urdf(UrdfPlacement),
}

impl JointPlacement {
    /// The DH row, if this is a DH placement.
    pub fn dh(&self) -> Option<&DhRow> {
        match self {
            JointPlacement::Dh(r) => Some(r),
            JointPlacement::Urdf(_) => None,
        }
    }

    /// The URDF-style placement, if this is one.
    pub fn urdf(&self) -> Option<&UrdfPlacement> {
        match self {
            JointPlacement::Dh(_) => None,
            JointPlacement::Urdf(u) => Some(u),
        }
    }
}

/// The rotation `Rz(yaw) Ry(pitch) Rx(roll)` of `rpy = [roll, pitch, yaw]` (URDF's
/// convention), row-major, with plain `sin`/`cos` (no snapping of right angles).
pub fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Kind of a joint, real or virtual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis (rad).
    Revolute,
    /// Translation along the joint axis (m).
    Prismatic,
}

impl JointKind {
    /// `"revolute"` or `"prismatic"`, as in the spec.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

impl fmt::Display for JointKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Optional limits of a real joint.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limits {
    /// `[lower, upper]` position (rad or m).
    pub position: Option<[f64; 2]>,
    /// Maximum absolute rate (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Maximum absolute effort (N m or N).
    pub effort: Option<f64>,
}

/// Inertial parameters of one rigid link, in its joint's frame (DH frame `i`, or the URDF
/// joint frame `i`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Mass (kg), >= 0.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: [f64; 3],
    /// Symmetric inertia tensor about the centre of mass, in the link frame (kg m^2), row-major.
    pub inertia: [[f64; 3]; 3],
}

/// One real joint and the link it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Where the joint sits: a DH row or a URDF-style origin and axis.
    pub placement: JointPlacement,
    /// Reflected rotor inertia `Jm G^2`, added to this joint's diagonal entry of M.
    pub rotor_inertia: f64,
    /// Joint limits (all optional).
    pub limits: Limits,
    /// The link moved by this joint.
    pub link: Link,
}

/// Where a virtual joint or the control point is attached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Attachment {
    /// The fixed base frame.
    Base,
    /// The link frame of real joint `i` (index into [`Model::joints`]).
    Joint(usize),
}

/// A virtual joint: it exists only in the controller's model and sits at `q = 0` in the
/// kinematics, but contributes a Jacobian column and a row and column of M.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualJoint {
    /// Unique name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The link it rides on; it is inserted in the chain right after that joint.
    pub after: Attachment,
    /// Unit axis in the frame of `after`.
    pub axis: [f64; 3],
    /// A point on the axis in the frame of `after` (m).
    pub origin: [f64; 3],
    /// Its own diagonal entry of M (kg or kg m^2), > 0.
    pub inertia: f64,
    /// Stiffness `k_i` of the null-space potential `V_0 = 1/2 sum k_i q_i^2`.
    pub stiffness: f64,
    /// Damping of the virtual state.
    pub damping: f64,
}

/// One entry of the augmented chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChainJoint {
    /// Real joint `i` (index into [`Model::joints`]).
    Real(usize),
    /// Virtual joint `i` (index into [`Model::virtual_joints`]).
    Virtual(usize),
}

/// The controlled point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlPoint {
    /// The frame it is fixed in. It rides on that link and on the virtual joints inserted right
    /// after it; real joints further down the chain do not move it.
    pub frame: Attachment,
    /// Offset in that frame (m).
    pub offset: [f64; 3],
    /// Orientation of the control frame in that frame, roll-pitch-yaw (rad), as
    /// [`rpy_matrix`]; zero: the frame's own axes.
    pub rpy: [f64; 3],
}

pub use vjoint_kernel::TwistRow;

/// The model's old name for [`TwistRow`], kept so code naming the type, its variants and
/// `ALL` still builds. The methods were renamed with the move to `vjoint-kernel`:
/// `twist_index()` is [`TwistRow::index`], `as_str()` is [`TwistRow::name`], `parse(s)` is
/// [`TwistRow::from_name`].
#[deprecated(
    note = "use vjoint_model::TwistRow (the kernel's type): twist_index() is index(), as_str() is name(), parse() is from_name()"
)]
pub type TaskRow = TwistRow;

/// A validated robot: real joints, virtual joints, their augmented chain order, control point
/// and task. Immutable; everything downstream reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Robot name (a Rust identifier).
    pub name: String,
    /// How [`Model::joints`] are placed: DH rows (in a convention) or URDF-style origins.
    pub placement: Placement,
    /// Gravity in the base frame (m/s^2).
    pub gravity: [f64; 3],
    /// The real joints, base to tip.
    pub joints: Vec<Joint>,
    /// The virtual joints, in the order listed in the spec.
    pub virtual_joints: Vec<VirtualJoint>,
    /// The augmented chain, ordered by position along the chain: virtual joints on the base
    /// first, then each real joint followed by the virtual joints that ride on its link.
    pub chain: Vec<ChainJoint>,
    /// The controlled point.
    pub control_point: ControlPoint,
    /// The controlled rows of the twist, in task order.
    pub task_rows: Vec<TwistRow>,
}

impl Model {
    /// The DH convention, for a DH model; `None` for URDF-style placements.
    pub fn dh(&self) -> Option<DhConvention> {
        match self.placement {
            Placement::Dh(c) => Some(c),
            Placement::Urdf => None,
        }
    }

    /// Number of real joints `n`.
    pub fn n_real(&self) -> usize {
        self.joints.len()
    }

    /// Number of virtual joints `v`.
    pub fn n_virtual(&self) -> usize {
        self.virtual_joints.len()
    }

    /// Size of the augmented chain `n + v`.
    pub fn dof(&self) -> usize {
        self.chain.len()
    }

    /// Number of task rows `m`.
    pub fn task_dim(&self) -> usize {
        self.task_rows.len()
    }

    /// Name of a chain joint.
    pub fn joint_name(&self, j: ChainJoint) -> &str {
        match j {
            ChainJoint::Real(i) => &self.joints[i].name,
            ChainJoint::Virtual(i) => &self.virtual_joints[i].name,
        }
    }

    /// Kind of a chain joint.
    pub fn joint_kind(&self, j: ChainJoint) -> JointKind {
        match j {
            ChainJoint::Real(i) => self.joints[i].kind,
            ChainJoint::Virtual(i) => self.virtual_joints[i].kind,
        }
    }

    /// For each real joint, its index in the augmented chain.
    pub fn real_chain_indices(&self) -> Vec<usize> {
        let mut out = vec![0; self.n_real()];
        for (k, j) in self.chain.iter().enumerate() {
            if let ChainJoint::Real(i) = *j {
                out[i] = k;
            }
        }
        out
    }

    /// For each virtual joint, its index in the augmented chain.
    pub fn virtual_chain_indices(&self) -> Vec<usize> {
        let mut out = vec![0; self.n_virtual()];
        for (k, j) in self.chain.iter().enumerate() {
            if let ChainJoint::Virtual(i) = *j {
                out[i] = k;
            }
        }
        out
    }

    /// Augmented vector (chain order) from real-joint values, virtual entries set to `fill`.
    ///
    /// `real.len()` must be [`Model::n_real`]; entries beyond it are ignored, missing ones are 0.
    pub fn augment(&self, real: &[f64], fill: f64) -> Vec<f64> {
        self.chain
            .iter()
            .map(|j| match *j {
                ChainJoint::Real(i) => real.get(i).copied().unwrap_or(0.0),
                ChainJoint::Virtual(_) => fill,
            })
            .collect()
    }

    /// The same model with its virtual joints removed (the plain arm).
    pub fn without_virtual_joints(&self) -> Model {
        Model {
            virtual_joints: Vec::new(),
            chain: (0..self.n_real()).map(ChainJoint::Real).collect(),
            ..self.clone()
        }
    }
}

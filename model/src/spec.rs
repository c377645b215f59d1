//! The robot spec as written by hand in TOML: the serde layer.
//!
//! These types mirror the file one to one (`deny_unknown_fields` everywhere) and carry no
//! meaning yet; validation ([`crate::from_toml_str`]) turns a [`RobotSpec`] into a
//! [`crate::Model`] or a list of problems. Keep them plain so that the file format is easy to read off the code.

use serde::Deserialize;
use toml::Spanned;

/// The whole spec file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Robot name; becomes the generated module's name, so it must be a Rust identifier.
    pub name: String,
    /// DH convention: `"modified"` (Craig) or `"standard"`. Exactly one of `dh` and
    /// `placement` is given.
    #[serde(default)]
    pub dh: Option<DhSpec>,
    /// `placement = "urdf"`: every joint is placed by an `origin` and an `axis` (URDF's
    /// convention) instead of a DH row. Exactly one of `dh` and `placement` is given.
    #[serde(default)]
    pub placement: Option<PlacementSpec>,
    /// Gravity in the base frame (m/s^2); default `[0, 0, -9.81]`.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The real joints, base to tip.
    #[serde(default)]
    pub joints: Vec<Spanned<JointSpec>>,
    /// Virtual joints: they exist only in the controller's model.
    #[serde(default)]
    pub virtual_joints: Vec<Spanned<VirtualJointSpec>>,
    /// Where the controlled point sits.
    pub control_point: Spanned<ControlPointSpec>,
    /// Which rows of the 6-D twist are controlled; default all six.
    #[serde(default)]
    pub task: Option<Spanned<TaskSpec>>,
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// DH convention keyword.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DhSpec {
    /// Craig: `T = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)`.
    Modified,
    /// `T = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`.
    Standard,
}

/// `placement` keyword: the joint placement form other than DH.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PlacementSpec {
    /// URDF-style: `origin = { xyz, rpy }` from the parent frame, then motion about `axis`.
    Urdf,
}

/// `origin = { xyz = [..], rpy = [..] }` of a URDF-style joint: the fixed transform from the
/// parent joint's frame (the base for the first joint) to this joint's frame.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// Translation in the parent frame (m); default 0.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad), `R = Rz(yaw) Ry(pitch) Rx(roll)`; default 0.
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// Joint kind keyword.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum KindSpec {
    /// Rotation about the joint axis.
    Revolute,
    /// Translation along the joint axis.
    Prismatic,
}

/// One `[[joints]]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name, referenced by `after` and `control_point.frame`.
    pub name: String,
    /// `"revolute"` or `"prismatic"`.
    pub kind: KindSpec,
    /// Modified DH: `a_{i-1}`; standard: `a_i` (m). DH placements only.
    #[serde(default)]
    pub a: Option<f64>,
    /// Modified DH: `alpha_{i-1}`; standard: `alpha_i` (rad). DH placements only.
    #[serde(default)]
    pub alpha: Option<f64>,
    /// Link offset (m); the offset of the joint variable if prismatic. DH placements only.
    #[serde(default)]
    pub d: Option<f64>,
    /// Joint angle offset (rad); the offset of the joint variable if revolute. DH placements
    /// only.
    #[serde(default)]
    pub theta: Option<f64>,
    /// URDF placements: the fixed transform from the parent frame to this joint's frame.
    #[serde(default)]
    pub origin: Option<OriginSpec>,
    /// URDF placements: the joint axis in this joint's frame (normalised on load).
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// Rotor inertia reflected to the joint side, `Jm G^2` (kg m^2 or kg); default 0.
    #[serde(default)]
    pub rotor_inertia: f64,
    /// Optional joint limits.
    #[serde(default)]
    pub limits: Option<LimitsSpec>,
    /// The link this joint moves, in its joint frame (DH frame or URDF joint frame).
    pub link: LinkSpec,
}

/// `limits = { position = [lo, hi], velocity = .., effort = .. }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// `[lower, upper]` (rad or m).
    pub position: Option<[f64; 2]>,
    /// Maximum absolute joint rate (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Maximum absolute torque or force (N m or N).
    pub effort: Option<f64>,
}

/// `[joints.link]`: inertial parameters of a link, in its DH frame.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m); default the origin.
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in the link frame (kg m^2); omitted = 0.
    #[serde(default)]
    pub inertia: InertiaSpec,
}

/// The six components of a symmetric inertia tensor; each defaults to 0.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// `Ixx`.
    #[serde(default)]
    pub xx: f64,
    /// `Iyy`.
    #[serde(default)]
    pub yy: f64,
    /// `Izz`.
    #[serde(default)]
    pub zz: f64,
    /// `Ixy`.
    #[serde(default)]
    pub xy: f64,
    /// `Ixz`.
    #[serde(default)]
    pub xz: f64,
    /// `Iyz`.
    #[serde(default)]
    pub yz: f64,
}

/// One `[[virtual_joints]]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VirtualJointSpec {
    /// Unique name (shared namespace with the real joints).
    pub name: String,
    /// `"revolute"` or `"prismatic"`.
    pub kind: KindSpec,
    /// `"base"` or a real joint's name: the virtual joint rides on that link and is inserted in
    /// the chain right after it.
    pub after: String,
    /// Axis in that link's frame (normalised on load; must not be zero).
    pub axis: [f64; 3],
    /// A point on the axis, in that link's frame (matters for revolute joints); default origin.
    #[serde(default)]
    pub origin: [f64; 3],
    /// The joint's own diagonal entry in M (kg or kg m^2), > 0.
    pub inertia: f64,
    /// Stiffness `k_i` of the null-space potential `V_0` (N/m or N m/rad), >= 0.
    pub stiffness: f64,
    /// Damping of the virtual state (N s/m or N m s/rad); default critical,
    /// `2 sqrt(stiffness * inertia)`.
    #[serde(default)]
    pub damping: Option<f64>,
}

/// `[control_point]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlPointSpec {
    /// `"base"` or a real joint's name.
    pub frame: String,
    /// Offset in that frame (m); default 0.
    #[serde(default)]
    pub offset: [f64; 3],
    /// Orientation of the control frame in that frame: roll, pitch, yaw (rad),
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`; default 0.
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// `[task]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Row names among `x y z rx ry rz`, in the order the task uses them.
    pub rows: Vec<String>,
}

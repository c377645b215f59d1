//! # vjoint-urdf
//!
//! Turns a URDF robot description into a vjoint robot spec (TOML) whose joints are placed the
//! URDF way (`placement = "urdf"`: each joint by a fixed `origin` from its parent's frame and a
//! unit `axis` in its own frame) instead of by a DH table.
//!
//! What [`import`] does:
//!
//! - refuses, before parsing, a file over [`MAX_URDF_BYTES`], nested deeper than
//!   [`MAX_URDF_DEPTH`] or with more than [`MAX_URDF_ELEMENTS`] elements (the XML parser
//!   recurses), and later a path of more than `vjoint_model::MAX_JOINTS` movable joints;
//! - parses the file with `urdf-rs`, checks that the links form one tree (no missing links, no
//!   link with two parents, no cycle, one root) and that every number is physical;
//! - takes the path from the base link (default: the root) to the tip link (default: the single
//!   leaf; a branching tree needs the tip named) and keeps its movable joints in path order under
//!   their URDF names: `revolute` and `continuous` become revolute (continuous: no position limit),
//!   `prismatic` prismatic; `fixed` joints fold into the next placement; `floating`, `planar`,
//!   `spherical` and `mimic` joints on the path are errors;
//! - re-expresses every link's inertial in its joint's frame, merges links hung on fixed joints
//!   into the link they hang on, and welds every link off the path (fingers, sensors) to its
//!   nearest ancestor on the path with the joints between at zero; links before the first
//!   movable joint do not move and are dropped;
//! - places the control point at the tip link's frame (origin and orientation) in the last
//!   joint's frame.
//!
//! ```
//! let urdf = r#"<robot name="Arm-1">
//!   <link name="base"/>
//!   <link name="upper"><inertial><mass value="2"/>
//!     <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.02"/></inertial></link>
//!   <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
//!     <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
//!     <limit lower="-2" upper="2" velocity="3" effort="40"/></joint>
//! </robot>"#;
//! let imported = vjoint_urdf::import(urdf, "arm.urdf", &Default::default()).unwrap();
//! assert_eq!(imported.robot.name, "arm_1");
//! assert_eq!(imported.robot.joints[0].origin.xyz, [0.0, 0.0, 0.3]);
//! assert!(imported.spec_toml.contains("placement = \"urdf\""));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

use urdf_rs::JointType;

mod bounds;
mod emit;
mod error;
mod math;

pub use bounds::{MAX_URDF_BYTES, MAX_URDF_DEPTH, MAX_URDF_ELEMENTS};
pub use error::ImportError;

use math::{Iso, Mat3, Vec3};

/// What to import: which part of the tree, and the spec's name.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// The base link (`--base`): its frame is the spec's base frame. Default: the tree's root.
    pub base: Option<String>,
    /// The tip link (`--tip`): the control point sits at its frame. Default: the single leaf
    /// below the base (an error where the tree branches).
    pub tip: Option<String>,
    /// The spec's `name` (`--name`), a Rust identifier. Default: the URDF robot name, lowercased,
    /// other characters than letters and digits turned to `_`, `r_` before a leading digit.
    pub name: Option<String>,
}

/// The result of an import: the spec as TOML text and the same content structured.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The spec file's text (`placement = "urdf"`), ready to write.
    pub spec_toml: String,
    /// The same spec, structured, with what was folded, merged and dropped.
    pub robot: ImportedRobot,
}

/// The imported robot.
#[derive(Debug, Clone)]
pub struct ImportedRobot {
    /// The spec's name (a Rust identifier).
    pub name: String,
    /// The URDF's `<robot name>`.
    pub urdf_name: String,
    /// The base link: the spec's base frame is its frame.
    pub base_link: String,
    /// The tip link: the control point is its frame.
    pub tip_link: String,
    /// Gravity in the base frame (m/s^2): `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// The movable joints from base to tip, in path order.
    pub joints: Vec<ImportedJoint>,
    /// The control point: the tip link's frame.
    pub control_point: ImportedControlPoint,
    /// Links that do not move and are left out: those before the first movable joint (and, with
    /// `--base`, those not below the base).
    pub dropped_links: Vec<String>,
}

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`).
    Revolute,
    /// Translation along the axis (URDF `prismatic`).
    Prismatic,
}

/// A fixed transform, URDF style: translation `xyz`, then rotation
/// `R = Rz(yaw) Ry(pitch) Rx(roll)` for `rpy = [roll, pitch, yaw]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Translation (m), in the parent frame.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

/// Joint limits carried over from the URDF `<limit>`; an absent or zero entry is `None`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImportedLimits {
    /// `[lower, upper]` (rad or m); `None` for continuous joints.
    pub position: Option<[f64; 2]>,
    /// Maximum rate (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Maximum torque or force (N m or N).
    pub effort: Option<f64>,
}

/// The rigid body a joint moves, in that joint's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedLink {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass (kg m^2), symmetric.
    pub inertia: [[f64; 3]; 3],
    /// The URDF links merged into this body: the joint's child link first.
    pub links: Vec<String>,
    /// Movable joints off the path inside this body, welded at zero.
    pub welded_joints: Vec<String>,
}

/// One movable joint of the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedJoint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Whether the URDF joint was `continuous` (no position limit).
    pub continuous: bool,
    /// Fixed transform from the previous joint's frame (or the base link's) to this joint's.
    pub origin: Placement,
    /// Unit axis in this joint's frame.
    pub axis: [f64; 3],
    /// Limits.
    pub limits: ImportedLimits,
    /// The body this joint moves.
    pub link: ImportedLink,
    /// Fixed joints on the path folded into `origin`, in path order.
    pub folded_joints: Vec<String>,
}

/// Where the control point sits.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedControlPoint {
    /// The last joint on the path, or `"base"` if there is none.
    pub frame: String,
    /// The tip link's origin in that frame (m).
    pub offset: [f64; 3],
    /// The tip link's orientation in that frame (roll, pitch, yaw, rad).
    pub rpy: [f64; 3],
    /// Fixed joints between that frame and the tip link, in path order.
    pub folded_joints: Vec<String>,
}

/// Import a URDF: `urdf_text` is the file's content, `file` its name for messages.
///
/// Returns the spec or the first problem found, as one line naming the file and the element.
pub fn import(urdf_text: &str, file: &str, opts: &ImportOptions) -> Result<Imported, ImportError> {
    bounds::prescan(urdf_text, file)?;
    let robot = urdf_rs::read_from_string(urdf_text).map_err(|e| {
        let mut message = e.to_string();
        if (message.contains("float") || message.contains("element count"))
            && let Some(place) = error::find_bad_number(urdf_text)
        {
            message = format!("{message} ({place})");
        }
        ImportError::Malformed {
            file: file.to_string(),
            message,
        }
    })?;
    let cx = Cx {
        text: urdf_text,
        file,
    };
    let tree = Tree::build(&robot, &cx)?;
    validate_links(&robot, &cx)?;
    validate_joints(&robot, &cx)?;
    let name = robot_name(&robot.name, opts, &cx)?;
    let imported = build(&robot, &tree, &cx, opts, name)?;
    let spec_toml = emit::spec_toml(&imported, file);
    Ok(Imported {
        spec_toml,
        robot: imported,
    })
}

/// Error context: the text (for line numbers) and the file name.
struct Cx<'a> {
    text: &'a str,
    file: &'a str,
}

impl Cx<'_> {
    fn link(&self, link: &str, problem: impl Into<String>) -> ImportError {
        ImportError::Link {
            file: self.file.to_string(),
            line: error::find_line(self.text, "link", link),
            link: link.to_string(),
            problem: problem.into(),
        }
    }
    fn joint(&self, joint: &str, problem: impl Into<String>) -> ImportError {
        ImportError::Joint {
            file: self.file.to_string(),
            line: error::find_line(self.text, "joint", joint),
            joint: joint.to_string(),
            problem: problem.into(),
        }
    }
    fn option(&self, option: &'static str, problem: impl Into<String>) -> ImportError {
        ImportError::Option {
            file: self.file.to_string(),
            option,
            problem: problem.into(),
        }
    }
}

/// The link tree: indices into `robot.links` and `robot.joints`.
struct Tree {
    link_index: HashMap<String, usize>,
    /// The joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// Parent and child link of each joint.
    ends: Vec<(usize, usize)>,
    /// Child joints of each link, in file order.
    children: Vec<Vec<usize>>,
    root: usize,
}

impl Tree {
    fn build(robot: &urdf_rs::Robot, cx: &Cx<'_>) -> Result<Tree, ImportError> {
        if robot.links.is_empty() {
            return Err(ImportError::Tree {
                file: cx.file.to_string(),
                problem: "no <link> elements".into(),
            });
        }
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.clone(), i).is_some() {
                return Err(cx.link(&l.name, "defined twice (link names must be unique)"));
            }
        }
        let mut joint_names = HashMap::new();
        for (j, joint) in robot.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(cx.joint(&joint.name, "defined twice (joint names must be unique)"));
            }
        }
        let n = robot.links.len();
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        let mut children = vec![Vec::new(); n];
        let mut ends = Vec::with_capacity(robot.joints.len());
        for (j, joint) in robot.joints.iter().enumerate() {
            let find = |role: &str, name: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    cx.joint(
                        &joint.name,
                        format!("{role} link {name:?} is not defined by any <link>"),
                    )
                })
            };
            let p = find("parent", &joint.parent.link)?;
            let c = find("child", &joint.child.link)?;
            if p == c {
                return Err(cx.joint(
                    &joint.name,
                    format!(
                        "link {:?} is both its parent and its child: a cycle (a URDF is a tree)",
                        joint.parent.link
                    ),
                ));
            }
            if let Some(prev) = parent_joint[c] {
                return Err(cx.joint(
                    &joint.name,
                    format!(
                        "child link {:?} already hangs on joint {:?}: a link has one parent joint (a URDF is a tree)",
                        joint.child.link, robot.joints[prev].name
                    ),
                ));
            }
            parent_joint[c] = Some(j);
            children[p].push(j);
            ends.push((p, c));
        }
        // Every link reaches a root by its parent joints unless it sits on (or below) a cycle.
        let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
        let mut reached = vec![false; n];
        let mut stack = roots.clone();
        while let Some(l) = stack.pop() {
            reached[l] = true;
            stack.extend(children[l].iter().map(|&j| ends[j].1));
        }
        if let Some(start) = (0..n).find(|&l| !reached[l]) {
            // Walk up until a link repeats: the joints from there on form the cycle.
            let mut seen = vec![false; n];
            let mut l = start;
            while !seen[l] {
                seen[l] = true;
                l = ends[parent_joint[l].expect("an unreached link has a parent")].0;
            }
            let first = l;
            let mut cycle = Vec::new();
            loop {
                let j = parent_joint[l].expect("a link on a cycle has a parent");
                cycle.push(robot.joints[j].name.clone());
                l = ends[j].0;
                if l == first {
                    break;
                }
            }
            cycle.reverse();
            let names = cycle
                .iter()
                .chain(cycle.first())
                .map(|s| format!("{s:?}"))
                .collect::<Vec<_>>()
                .join(" -> ");
            return Err(cx.joint(
                &cycle[0],
                format!("the joints {names} form a cycle (a URDF is a tree)"),
            ));
        }
        if roots.len() > 1 {
            let names: Vec<String> = roots
                .iter()
                .map(|&l| format!("{:?}", robot.links[l].name))
                .collect();
            return Err(ImportError::Tree {
                file: cx.file.to_string(),
                problem: format!(
                    "the links form {} separate trees (roots {}): a URDF is one tree; connect them with joints",
                    roots.len(),
                    names.join(", ")
                ),
            });
        }
        Ok(Tree {
            link_index,
            parent_joint,
            ends,
            children,
            root: roots[0],
        })
    }

    /// Whether `link` is `ancestor` or below it.
    fn is_below(&self, mut link: usize, ancestor: usize) -> bool {
        loop {
            if link == ancestor {
                return true;
            }
            match self.parent_joint[link] {
                Some(j) => link = self.ends[j].0,
                None => return false,
            }
        }
    }

    /// The links of the subtree at `link`, depth first in file order.
    fn subtree(&self, link: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            out.push(l);
            stack.extend(self.children[l].iter().rev().map(|&j| self.ends[j].1));
        }
        out
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Masses, inertial origins and inertia tensors: finite, non-negative, physical.
fn validate_links(robot: &urdf_rs::Robot, cx: &Cx<'_>) -> Result<(), ImportError> {
    for l in &robot.links {
        let inl = &l.inertial;
        let m = inl.mass.value;
        if !m.is_finite() {
            return Err(cx.link(&l.name, format!("inertial mass is not finite ({m})")));
        }
        if m < 0.0 {
            return Err(cx.link(
                &l.name,
                format!("inertial mass is negative ({m} kg): a mass must be >= 0"),
            ));
        }
        if !finite(&inl.origin.xyz.0) || !finite(&inl.origin.rpy.0) {
            return Err(cx.link(
                &l.name,
                format!(
                    "inertial origin is not finite (xyz {}, rpy {})",
                    fmt_vec(&inl.origin.xyz.0),
                    fmt_vec(&inl.origin.rpy.0)
                ),
            ));
        }
        let i = &inl.inertia;
        let comps = [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz];
        if !finite(&comps) {
            return Err(cx.link(
                &l.name,
                format!("inertia is not finite (ixx iyy izz ixy ixz iyz = {comps:?})"),
            ));
        }
        let t = tensor(i);
        let e = math::symmetric_eigenvalues(&t);
        let scale = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if e[0] < -1e-12 * scale {
            return Err(cx.link(
                &l.name,
                format!(
                    "inertia is not positive semi-definite (principal moments {:.4e}, {:.4e}, {:.4e}): a physical inertia has no negative moment",
                    e[0], e[1], e[2]
                ),
            ));
        }
        if e[0] + e[1] < e[2] - 1e-9 * scale {
            return Err(cx.link(
                &l.name,
                format!(
                    "inertia's principal moments {:.4e}, {:.4e}, {:.4e} break the triangle inequality (the two smaller must sum to at least the largest): no rigid body has them",
                    e[0], e[1], e[2]
                ),
            ));
        }
    }
    Ok(())
}

fn tensor(i: &urdf_rs::Inertia) -> Mat3 {
    [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ]
}

fn type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

/// Origins finite everywhere; axes of joints that have one finite and non-zero.
fn validate_joints(robot: &urdf_rs::Robot, cx: &Cx<'_>) -> Result<(), ImportError> {
    for j in &robot.joints {
        if !finite(&j.origin.xyz.0) || !finite(&j.origin.rpy.0) {
            return Err(cx.joint(
                &j.name,
                format!(
                    "origin is not finite (xyz {}, rpy {})",
                    fmt_vec(&j.origin.xyz.0),
                    fmt_vec(&j.origin.rpy.0)
                ),
            ));
        }
        if matches!(
            j.joint_type,
            JointType::Revolute | JointType::Continuous | JointType::Prismatic | JointType::Planar
        ) {
            let a = &j.axis.xyz.0;
            if !finite(a) {
                return Err(cx.joint(&j.name, format!("axis {} is not finite", fmt_vec(a))));
            }
            if vjoint_model::unit_vector(*a).is_none() {
                return Err(cx.joint(
                    &j.name,
                    format!(
                        "axis {} is zero: a {} joint needs a direction",
                        fmt_vec(a),
                        type_name(&j.joint_type)
                    ),
                ));
            }
        }
    }
    Ok(())
}

const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
    "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl",
    "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref",
    "return", "self", "static", "struct", "super", "trait", "true", "try", "type", "typeof",
    "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(ch) if ch == '_' || ch.is_ascii_alphabetic())
        && chars.all(|ch| ch == '_' || ch.is_ascii_alphanumeric())
        && s != "_"
        && !KEYWORDS.contains(&s)
}

/// The URDF robot name as a Rust identifier: lowercase, other characters than ASCII letters
/// and digits to `_`, `r_` before a leading digit; `robot` if nothing is left; a keyword gets a
/// trailing `_`.
pub fn sanitize_name(urdf_name: &str) -> String {
    let mut s: String = urdf_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s == "_" {
        s = "robot".into();
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "r_");
    }
    if KEYWORDS.contains(&s.as_str()) {
        s.push('_');
    }
    s
}

fn robot_name(urdf_name: &str, opts: &ImportOptions, cx: &Cx<'_>) -> Result<String, ImportError> {
    match &opts.name {
        Some(n) if is_identifier(n) => Ok(n.clone()),
        Some(n) => Err(cx.option(
            "--name",
            format!(
                "{n:?} is not a Rust identifier (ASCII letters, digits, '_'; not starting with a digit; not a keyword): it names the generated module"
            ),
        )),
        None => Ok(sanitize_name(urdf_name)),
    }
}

/// Fixed transforms composed along the path; one lone transform is kept as written.
struct Acc {
    iso: Iso,
    single: Option<Placement>,
    count: usize,
    folded: Vec<String>,
}

impl Acc {
    fn new() -> Acc {
        Acc {
            iso: Iso::IDENTITY,
            single: None,
            count: 0,
            folded: Vec::new(),
        }
    }

    fn push(&mut self, pose: &urdf_rs::Pose) {
        let (xyz, rpy) = (pose.xyz.0, pose.rpy.0);
        if xyz.iter().chain(&rpy).all(|&v| v == 0.0) {
            return;
        }
        self.count += 1;
        self.single = (self.count == 1).then_some(Placement { xyz, rpy });
        self.iso = self.iso.then(&Iso::from_xyz_rpy(&xyz, &rpy));
    }

    fn finish(&self) -> Placement {
        let p = match (self.count, self.single) {
            (0, _) => Placement {
                xyz: [0.0; 3],
                rpy: [0.0; 3],
            },
            (1, Some(p)) => p,
            _ => Placement {
                xyz: self.iso.p,
                rpy: math::mat_to_rpy(&math::snap_rotation(&self.iso.r)),
            },
        };
        let clean = |v: [f64; 3]| v.map(|x| if x == 0.0 { 0.0 } else { x });
        Placement {
            xyz: clean(p.xyz),
            rpy: clean(p.rpy),
        }
    }
}

fn build(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    cx: &Cx<'_>,
    opts: &ImportOptions,
    name: String,
) -> Result<ImportedRobot, ImportError> {
    let link_name = |l: usize| robot.links[l].name.as_str();
    let base = base_link(tree, cx, opts)?;
    let tip = tip_link(robot, tree, cx, opts, base)?;
    let path = chain_path(tree, base, tip);
    let movable = movable_joints(robot, cx, &path, base, tip)?;
    bounds::check_chain_length(robot, &movable, link_name(base), link_name(tip), |j, p| {
        cx.joint(j, p)
    })?;
    let (joints, control_point) = placements(robot, tree, cx, &path, &movable)?;
    let dropped_links = dropped_links(robot, tree, &movable);

    Ok(ImportedRobot {
        name,
        urdf_name: robot.name.clone(),
        base_link: link_name(base).to_string(),
        tip_link: link_name(tip).to_string(),
        gravity: [0.0, 0.0, -9.81],
        joints,
        control_point,
        dropped_links,
    })
}

/// The base link: the one named by `--base`, else the tree's root.
fn base_link(tree: &Tree, cx: &Cx<'_>, opts: &ImportOptions) -> Result<usize, ImportError> {
    Ok(match &opts.base {
        Some(b) => *tree
            .link_index
            .get(b)
            .ok_or_else(|| cx.option("--base", format!("no link named {b:?} in the file")))?,
        None => tree.root,
    })
}

/// The tip link: the one named by `--tip` (it must lie below `base`), else the only leaf below
/// `base` (an error naming the candidate tips when the tree branches).
fn tip_link(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    cx: &Cx<'_>,
    opts: &ImportOptions,
    base: usize,
) -> Result<usize, ImportError> {
    let link_name = |l: usize| robot.links[l].name.as_str();
    Ok(match &opts.tip {
        Some(t) => {
            let tip = *tree
                .link_index
                .get(t)
                .ok_or_else(|| cx.option("--tip", format!("no link named {t:?} in the file")))?;
            if !tree.is_below(tip, base) {
                return Err(cx.option(
                    "--tip",
                    format!(
                        "link {t:?} is not below the base link {:?}",
                        link_name(base)
                    ),
                ));
            }
            tip
        }
        None => {
            let leaves: Vec<usize> = tree
                .subtree(base)
                .into_iter()
                .filter(|&l| tree.children[l].is_empty())
                .collect();
            if leaves.len() != 1 {
                let names: Vec<String> = leaves
                    .iter()
                    .map(|&l| format!("{:?}", link_name(l)))
                    .collect();
                return Err(cx.option(
                    "--tip",
                    format!(
                        "the tree branches below link {:?}: name the tip link with --tip (candidate tips: {})",
                        link_name(base),
                        names.join(", ")
                    ),
                ));
            }
            leaves[0]
        }
    })
}

/// The path's joints, base to tip (`tip` must be below `base`).
fn chain_path(tree: &Tree, base: usize, tip: usize) -> Vec<usize> {
    let mut path = Vec::new();
    let mut l = tip;
    while l != base {
        let j = tree.parent_joint[l].expect("tip is below base");
        path.push(j);
        l = tree.ends[j].0;
    }
    path.reverse();
    path
}

/// The movable joints of the path, in path order; an error for a mimic joint or a joint type
/// that cannot be imported (floating, planar, spherical).
fn movable_joints(
    robot: &urdf_rs::Robot,
    cx: &Cx<'_>,
    path: &[usize],
    base: usize,
    tip: usize,
) -> Result<Vec<usize>, ImportError> {
    let link_name = |l: usize| robot.links[l].name.as_str();
    let mut movable = Vec::new();
    for &j in path {
        let joint = &robot.joints[j];
        match joint.joint_type {
            JointType::Fixed => {}
            JointType::Revolute | JointType::Continuous | JointType::Prismatic => {
                if let Some(m) = &joint.mimic {
                    return Err(cx.joint(
                        &joint.name,
                        format!(
                            "mimics joint {:?}: mimic joints on the path from {:?} to {:?} are not supported (make it fixed, or import a shorter path with --base/--tip)",
                            m.joint,
                            link_name(base),
                            link_name(tip)
                        ),
                    ));
                }
                movable.push(j);
            }
            JointType::Floating | JointType::Planar | JointType::Spherical => {
                return Err(cx.joint(
                    &joint.name,
                    format!(
                        "is a {} joint on the path from {:?} to {:?}: only revolute, continuous, prismatic and fixed joints can be imported",
                        type_name(&joint.joint_type),
                        link_name(base),
                        link_name(tip)
                    ),
                ));
            }
        }
    }
    Ok(movable)
}

/// The imported joints and control point of the path: fixed joints fold into the next movable
/// joint's origin, those after the last movable joint into the control point's placement.
fn placements(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    cx: &Cx<'_>,
    path: &[usize],
    movable: &[usize],
) -> Result<(Vec<ImportedJoint>, ImportedControlPoint), ImportError> {
    let mut joints = Vec::with_capacity(movable.len());
    let mut acc = Acc::new();
    let mut k = 0;
    for &j in path {
        let joint = &robot.joints[j];
        acc.push(&joint.origin);
        if joint.joint_type == JointType::Fixed {
            acc.folded.push(joint.name.clone());
            continue;
        }
        check_joint_name(&joint.name, cx)?;
        let next = movable.get(k + 1).copied();
        let link = body(robot, tree, tree.ends[j].1, next);
        let a = joint.axis.xyz.0;
        // Checked non-zero above; `+ 0.0` writes a zero component as `0.0`, never `-0.0`.
        let axis = vjoint_model::unit_vector(a)
            .unwrap_or([0.0, 0.0, 1.0])
            .map(|x| x + 0.0);
        joints.push(ImportedJoint {
            name: joint.name.clone(),
            kind: if joint.joint_type == JointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            continuous: joint.joint_type == JointType::Continuous,
            origin: acc.finish(),
            axis,
            limits: limits(joint, cx)?,
            link,
            folded_joints: std::mem::take(&mut acc.folded),
        });
        acc = Acc::new();
        k += 1;
    }
    let cp = acc.finish();
    let control_point = ImportedControlPoint {
        frame: joints
            .last()
            .map_or_else(|| "base".to_string(), |j| j.name.clone()),
        offset: cp.xyz,
        rpy: cp.rpy,
        folded_joints: acc.folded,
    };
    Ok((joints, control_point))
}

/// The names of the links that do not move with the first movable joint (all links when no
/// joint moves), in file order.
fn dropped_links(robot: &urdf_rs::Robot, tree: &Tree, movable: &[usize]) -> Vec<String> {
    let moving: Vec<bool> = match movable.first() {
        Some(&j) => {
            let mut m = vec![false; robot.links.len()];
            for l in tree.subtree(tree.ends[j].1) {
                m[l] = true;
            }
            m
        }
        None => vec![false; robot.links.len()],
    };
    (0..robot.links.len())
        .filter(|&l| !moving[l])
        .map(|l| robot.links[l].name.clone())
        .collect()
}

fn check_joint_name(name: &str, cx: &Cx<'_>) -> Result<(), ImportError> {
    if name.is_empty() {
        Err(cx.joint(name, "has an empty name: a spec joint needs one"))
    } else if name == "base" {
        Err(cx.joint(
            name,
            "\"base\" is reserved in a vjoint spec for the base frame: rename the joint",
        ))
    } else if name.chars().any(char::is_control) {
        Err(cx.joint(name, "the name contains a control character"))
    } else {
        Ok(())
    }
}

fn limits(joint: &urdf_rs::Joint, cx: &Cx<'_>) -> Result<ImportedLimits, ImportError> {
    let l = &joint.limit;
    if !finite(&[l.lower, l.upper, l.velocity, l.effort]) {
        return Err(cx.joint(
            &joint.name,
            format!(
                "limit is not finite (lower {}, upper {}, velocity {}, effort {})",
                l.lower, l.upper, l.velocity, l.effort
            ),
        ));
    }
    for (what, v) in [("velocity", l.velocity), ("effort", l.effort)] {
        if v < 0.0 {
            return Err(cx.joint(
                &joint.name,
                format!("limit {what} is negative ({v}): it is a magnitude, >= 0"),
            ));
        }
    }
    let position = if joint.joint_type == JointType::Continuous || l.lower == l.upper {
        // Continuous joints have no position limit; lower == upper (URDF's default 0 0 when
        // <limit> or its bounds are absent) gives none either.
        None
    } else if l.lower < l.upper {
        Some([l.lower, l.upper])
    } else {
        return Err(cx.joint(
            &joint.name,
            format!("limit lower {} is above upper {}", l.lower, l.upper),
        ));
    };
    Ok(ImportedLimits {
        position,
        velocity: (l.velocity > 0.0).then_some(l.velocity),
        effort: (l.effort > 0.0).then_some(l.effort),
    })
}

/// The body of the joint whose child is `child`: that link, the links hung on it by fixed
/// joints, and every off-path subtree with its joints at zero, up to (not including) the next
/// movable path joint `next`; inertials combined in the child link's frame.
fn body(robot: &urdf_rs::Robot, tree: &Tree, child: usize, next: Option<usize>) -> ImportedLink {
    let mut parts: Vec<(f64, Vec3, Mat3)> = Vec::new();
    let mut links = Vec::new();
    let mut welded = Vec::new();
    let mut stack = vec![(child, Iso::IDENTITY)];
    while let Some((l, pose)) = stack.pop() {
        let link = &robot.links[l];
        links.push(link.name.clone());
        let inl = &link.inertial;
        let frame = pose.then(&Iso::from_xyz_rpy(&inl.origin.xyz.0, &inl.origin.rpy.0));
        parts.push((
            inl.mass.value,
            frame.p,
            math::rotate_tensor(&frame.r, &tensor(&inl.inertia)),
        ));
        let hung: Vec<usize> = tree.children[l]
            .iter()
            .copied()
            .filter(|&j| Some(j) != next)
            .collect();
        for &j in &hung {
            let joint = &robot.joints[j];
            if joint.joint_type != JointType::Fixed {
                welded.push(joint.name.clone());
            }
        }
        for &j in hung.iter().rev() {
            let o = &robot.joints[j].origin;
            stack.push((
                tree.ends[j].1,
                pose.then(&Iso::from_xyz_rpy(&o.xyz.0, &o.rpy.0)),
            ));
        }
    }
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let massive: Vec<&(f64, Vec3, Mat3)> = parts.iter().filter(|p| p.0 > 0.0).collect();
    let com = if massive.len() == 1 {
        // One massive part: its centre as written (no rounding through m x / m).
        massive[0].1
    } else if mass > 0.0 {
        let mut c = [0.0; 3];
        for (m, p, _) in &parts {
            for a in 0..3 {
                c[a] += m * p[a];
            }
        }
        c.map(|x| x / mass)
    } else {
        // Massless: the centre does not matter for the dynamics; keep the child link's.
        parts[0].1
    };
    let mut inertia = [[0.0; 3]; 3];
    for (m, p, i) in &parts {
        let d = [p[0] - com[0], p[1] - com[1], p[2] - com[2]];
        let s = math::steiner(*m, &d);
        for a in 0..3 {
            for b in 0..3 {
                inertia[a][b] += i[a][b] + s[a][b];
            }
        }
    }
    let clean = |x: f64| if x == 0.0 { 0.0 } else { x };
    ImportedLink {
        mass,
        com: com.map(clean),
        inertia: inertia.map(|r| r.map(clean)),
        links,
        welded_joints: welded,
    }
}

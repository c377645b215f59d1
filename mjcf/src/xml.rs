//! The MJCF text: compiler and option blocks, the nested bodies, the actuators.

use std::fmt::Write as _;

use vjoint_model::{Attachment, JointKind, Model, rpy_matrix, symmetric_eigenvalues};

use crate::inertia::{acceptable, complete_about_axis};

use crate::placement::{
    BodyPlacement, body_placement, child_origin_in_parent, mujoco_type, quaternion,
};

/// A number as MJCF text: Rust's shortest round-trip form (so MuJoCo reads back the same
/// double), negative zero as `0`.
fn num(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else {
        format!("{x}")
    }
}

fn nums(xs: &[f64]) -> String {
    xs.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" ")
}

/// Escape the five XML special characters of an attribute value.
fn attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// Distance between two points (m).
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The name of the body moved by real joint `name`.
fn body_name(name: &str) -> String {
    format!("{name}_link")
}

/// Why a model cannot be exported.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportError {
    /// One line naming the joint and the problem.
    pub message: String,
}

impl std::fmt::Display for ExportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ExportError {}

/// The MJCF model of `model`'s real arm (its virtual joints are left out: they exist only in
/// the controller's model). See the crate documentation for what is written.
///
/// # Errors
/// A link whose inertia tensor MuJoCo refuses (principal moments not positive or breaking the
/// triangle inequality) where completing it would change the dynamics (see `inertia.rs`).
pub fn export(model: &Model) -> Result<String, ExportError> {
    let placements: Vec<BodyPlacement> = model
        .joints
        .iter()
        .map(|j| body_placement(model.placement, j))
        .collect();
    let inertials = exported_inertials(model, &placements)?;
    let radius = capsule_radius(&placements);
    let mut out = String::new();
    let g = model.gravity;
    let _ = writeln!(out, "<mujoco model=\"{}\">", attr(&model.name));
    let _ = writeln!(
        out,
        "  <!-- Written by vjoint export: the real arm of the spec (virtual joints left out). -->"
    );
    out.push_str("  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"false\"/>\n");
    let _ = writeln!(
        out,
        "  <option timestep=\"0.001\" integrator=\"Euler\" gravity=\"{}\"/>",
        nums(&g)
    );
    out.push_str("  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>\n");
    out.push_str("  <default>\n    <joint damping=\"0\" frictionloss=\"0\" stiffness=\"0\"/>\n");
    let _ = writeln!(
        out,
        "    <geom contype=\"0\" conaffinity=\"0\" rgba=\"0.75 0.45 0.2 1\" size=\"{}\"/>\n  </default>",
        num(radius)
    );
    out.push_str("  <worldbody>\n");
    out.push_str("    <light name=\"top\" pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>\n");
    let _ = writeln!(
        out,
        "    <geom name=\"base\" type=\"sphere\" size=\"{}\" rgba=\"0.3 0.3 0.3 1\"/>",
        num(1.5 * radius)
    );
    if model.control_point.frame == Attachment::Base {
        write_site(&mut out, model, 2);
    }
    write_body(&mut out, model, &placements, &inertials, 0, 2);
    out.push_str("  </worldbody>\n  <actuator>\n");
    for joint in &model.joints {
        let name = attr(&joint.name);
        let limits = match joint.limits.effort {
            Some(e) => format!(
                " ctrllimited=\"true\" ctrlrange=\"{0} {1}\" forcelimited=\"true\" forcerange=\"{0} {1}\"",
                num(-e),
                num(e)
            ),
            None => " ctrllimited=\"false\" forcelimited=\"false\"".to_string(),
        };
        let _ = writeln!(
            out,
            "    <motor name=\"{name}\" joint=\"{name}\" gear=\"1\"{limits}/>"
        );
    }
    out.push_str("  </actuator>\n</mujoco>\n");
    Ok(out)
}

/// The inertial of one body as written.
#[derive(Debug, Clone, Copy)]
struct Inertial {
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
}

/// A mass MuJoCo accepts for a massless link that turns about a fixed line (kg): placed on
/// that line it adds nothing to M, b or g.
const MASS_ON_THE_AXIS: f64 = 1e-6;

/// Each link's inertial as written: the spec's, or completed about the one direction its
/// angular velocity keeps (see `inertia.rs`); a massless link turning about a world-fixed line
/// (the PUMA's link 1) gets [`MASS_ON_THE_AXIS`] at its joint origin, on that line.
fn exported_inertials(
    model: &Model,
    placements: &[BodyPlacement],
) -> Result<Vec<Inertial>, ExportError> {
    let mut rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut origin = [0.0; 3];
    // The common world direction of the revolute axes so far, while there is one.
    let mut common_axis: Option<Option<[f64; 3]>> = Some(None);
    // The world line every joint so far turns about, while there is one.
    let mut fixed_line: Option<Option<([f64; 3], [f64; 3])>> = Some(None);
    let mut out = Vec::with_capacity(model.n_real());
    for (joint, p) in model.joints.iter().zip(placements) {
        let moved = mat_vec(&rotation, p.position);
        origin = [0, 1, 2].map(|k| origin[k] + moved[k]);
        rotation = mat_mul(&rotation, &p.rotation);
        let world_axis = mat_vec(&rotation, p.joint_axis);
        let local_point = mat_vec(&rotation, p.joint_pos);
        let world_point = [0, 1, 2].map(|k| origin[k] + local_point[k]);
        if joint.kind == JointKind::Revolute {
            common_axis = match common_axis {
                Some(None) => Some(Some(world_axis)),
                Some(Some(a)) if cross_norm(a, world_axis) < 1e-12 => Some(Some(a)),
                _ => None,
            };
        }
        fixed_line = match (joint.kind, fixed_line) {
            (JointKind::Revolute, Some(None)) => Some(Some((world_point, world_axis))),
            (JointKind::Revolute, Some(Some((point, a))))
                if cross_norm(a, world_axis) < 1e-12
                    && cross_norm(a, [0, 1, 2].map(|k| world_point[k] - point[k])) < 1e-12 =>
            {
                Some(Some((point, a)))
            }
            _ => None,
        };
        let link = &joint.link;
        let mut inertial = Inertial {
            mass: link.mass,
            com: link.com,
            inertia: link.inertia,
        };
        if link.mass < MASS_ON_THE_AXIS * 1e-3 {
            if !matches!(fixed_line, Some(Some(_))) {
                return Err(refused(
                    joint,
                    "joints.link.mass",
                    "MuJoCo refuses a massless moving body, and this link does not turn about a fixed line, so a mass on it would change the dynamics".into(),
                ));
            }
            inertial.mass = MASS_ON_THE_AXIS;
            inertial.com = p.joint_pos;
        }
        if !acceptable(&inertial.inertia) {
            let completed = match common_axis {
                Some(Some(a)) => {
                    complete_about_axis(&inertial.inertia, transpose_vec(&rotation, a))
                }
                // No rotation at all (prismatic joints only): the tensor is never seen.
                Some(None) => complete_about_axis(&inertial.inertia, [0.0, 0.0, 1.0]),
                None => [[f64::NAN; 3]; 3],
            };
            if !acceptable(&completed) {
                return Err(refused(
                    joint,
                    "joints.link.inertia",
                    format!(
                        "MuJoCo refuses its principal moments {:?} (not positive, or breaking the triangle inequality), and the link turns about more than one axis, so completing them would change the dynamics",
                        symmetric_eigenvalues(&link.inertia)
                    ),
                ));
            }
            inertial.inertia = completed;
        }
        out.push(inertial);
    }
    Ok(out)
}

fn refused(joint: &vjoint_model::Joint, field: &str, problem: String) -> ExportError {
    ExportError {
        message: format!("joint {:?}: {field}: {problem}", joint.name),
    }
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn mat_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

fn transpose_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[0][i] * v[0] + a[1][i] * v[1] + a[2][i] * v[2])
}

fn cross_norm(a: [f64; 3], b: [f64; 3]) -> f64 {
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

/// A capsule radius that suits the arm's size: 3 % of the summed distances between joint
/// origins, between 1 and 5 cm.
fn capsule_radius(placements: &[BodyPlacement]) -> f64 {
    let reach: f64 = placements
        .windows(2)
        .map(|pair| distance(pair[0].joint_pos, child_origin_in_parent(&pair[1])))
        .sum();
    (0.03 * reach).clamp(0.01, 0.05)
}

/// Body `i` and, nested in it, the bodies after it.
fn write_body(
    out: &mut String,
    model: &Model,
    placements: &[BodyPlacement],
    inertials: &[Inertial],
    i: usize,
    depth: usize,
) {
    let Some(joint) = model.joints.get(i) else {
        return;
    };
    let pad = " ".repeat(2 * depth);
    let p = &placements[i];
    let _ = writeln!(
        out,
        "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{}\">",
        attr(&body_name(&joint.name)),
        nums(&p.position),
        nums(&quaternion(&p.rotation))
    );
    let link = &inertials[i];
    let inertia = link.inertia;
    let _ = writeln!(
        out,
        "{pad}  <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>",
        nums(&link.com),
        num(link.mass),
        nums(&[
            inertia[0][0],
            inertia[1][1],
            inertia[2][2],
            inertia[0][1],
            inertia[0][2],
            inertia[1][2]
        ])
    );
    let range = match joint.limits.position {
        Some([lo, hi]) => format!("limited=\"true\" range=\"{}\"", nums(&[lo, hi])),
        None => "limited=\"false\"".to_string(),
    };
    let _ = writeln!(
        out,
        "{pad}  <joint name=\"{}\" type=\"{}\" axis=\"{}\" pos=\"{}\" {range} armature=\"{}\"/>",
        attr(&joint.name),
        mujoco_type(joint.kind),
        nums(&p.joint_axis),
        nums(&p.joint_pos),
        num(joint.rotor_inertia)
    );
    // The segment from this joint's origin to the next joint's (or to the control point).
    let end = match placements.get(i + 1) {
        Some(child) => Some(child_origin_in_parent(child)),
        None if model.control_point.frame == Attachment::Joint(i) => {
            Some(model.control_point.offset)
        }
        None => None,
    };
    let _ = writeln!(
        out,
        "{pad}  <geom name=\"{}_joint\" type=\"sphere\" pos=\"{}\" rgba=\"0.2 0.3 0.6 1\"/>",
        attr(&joint.name),
        nums(&p.joint_pos)
    );
    if let Some(end) = end.filter(|&e| distance(e, p.joint_pos) > 1e-6) {
        let _ = writeln!(
            out,
            "{pad}  <geom name=\"{}_segment\" type=\"capsule\" fromto=\"{} {}\"/>",
            attr(&joint.name),
            nums(&p.joint_pos),
            nums(&end)
        );
    }
    if model.control_point.frame == Attachment::Joint(i) {
        write_site(out, model, depth + 1);
    }
    write_body(out, model, placements, inertials, i + 1, depth + 1);
    let _ = writeln!(out, "{pad}</body>");
}

/// The control-point site, in the body (or the world body) the control point is fixed in.
fn write_site(out: &mut String, model: &Model, depth: usize) {
    let cp = &model.control_point;
    let _ = writeln!(
        out,
        "{}<site name=\"control_point\" pos=\"{}\" quat=\"{}\" size=\"0.01\" rgba=\"0.1 0.8 0.1 1\"/>",
        " ".repeat(2 * depth),
        nums(&cp.offset),
        nums(&quaternion(&rpy_matrix(cp.rpy)))
    );
}

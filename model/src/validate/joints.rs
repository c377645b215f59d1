//! `[[joints]]`: each real joint's placement (the DH fields), rotor inertia, limits and link.
//!
//! The placement is one function per form: [`check_dh_placement`] (DH rows) and its sibling
//! [`check_urdf_placement`] (URDF-style origins and axes); each refuses the other form's fields.

use super::names::Names;
use super::{
    Collector, MAX_INERTIA, MAX_LENGTH, MAX_MASS, kind, symmetric_eigenvalues, unit_vector,
};
use crate::model::{DhRow, Joint, JointPlacement, Limits, Link, Placement, UrdfPlacement};
use crate::spec::{JointSpec, LimitsSpec, LinkSpec, RobotSpec};

/// Every `[[joints]]` table, in file order.
pub(super) fn check_joints(
    spec: &RobotSpec,
    placement: Option<Placement>,
    names: &mut Names,
    c: &mut Collector<'_>,
) -> Vec<Joint> {
    spec.joints
        .iter()
        .enumerate()
        .map(|(i, sj)| check_joint(i, sj.span().start, sj.get_ref(), placement, names, c))
        .collect()
}

/// One `[[joints]]` table (`joints[i]`, starting at byte `span`).
fn check_joint(
    i: usize,
    span: usize,
    j: &JointSpec,
    placement: Option<Placement>,
    names: &mut Names,
    c: &mut Collector<'_>,
) -> Joint {
    let f = |s: &str| format!("joints[{i}].{s}");
    names.check(c, span, f("name"), &j.name);
    let (placement, lengths) = match placement {
        Some(Placement::Urdf) => check_urdf_placement(span, &f, j, c),
        // Dh, or an unknown form (already reported): read the DH fields, report nothing more.
        Some(Placement::Dh(_)) => check_dh_placement(span, &f, j, c),
        None => (JointPlacement::Dh(DhRow::default()), Vec::new()),
    };
    if c.finite(Some(span), &f("rotor_inertia"), &[j.rotor_inertia]) && j.rotor_inertia < 0.0 {
        c.error(
            Some(span),
            f("rotor_inertia"),
            format!("must be >= 0, got {}", j.rotor_inertia),
        );
    }
    let limits = j
        .limits
        .as_ref()
        .map(|l| check_limits(span, &f, l, c))
        .unwrap_or_default();
    let link = check_link(span, &f, &j.link, &lengths, c);
    Joint {
        name: j.name.clone(),
        kind: kind(j.kind),
        placement,
        rotor_inertia: j.rotor_inertia,
        limits,
        link,
    }
}

/// Placement lengths (field, metres) that [`check_link`] bounds with the centre of mass.
type Lengths = Vec<(&'static str, f64)>;

/// The DH fields are finite and no URDF field is given; returns the row and its lengths.
fn check_dh_placement(
    span: usize,
    f: &dyn Fn(&str) -> String,
    j: &JointSpec,
    c: &mut Collector<'_>,
) -> (JointPlacement, Lengths) {
    for (name, given) in [("origin", j.origin.is_some()), ("axis", j.axis.is_some())] {
        if given {
            c.error(
                Some(span),
                f(name),
                "only for placement = \"urdf\": a DH joint is placed by a, alpha, d, theta",
            );
        }
    }
    let row = DhRow {
        a: j.a.unwrap_or(0.0),
        alpha: j.alpha.unwrap_or(0.0),
        d: j.d.unwrap_or(0.0),
        theta: j.theta.unwrap_or(0.0),
    };
    c.finite(Some(span), &f("a"), &[row.a]);
    c.finite(Some(span), &f("alpha"), &[row.alpha]);
    c.finite(Some(span), &f("d"), &[row.d]);
    c.finite(Some(span), &f("theta"), &[row.theta]);
    (JointPlacement::Dh(row), vec![("a", row.a), ("d", row.d)])
}

/// The URDF-style fields: `origin` and `axis` given, finite, the axis not zero (normalised
/// here), and no DH field; returns the placement and the origin's lengths.
fn check_urdf_placement(
    span: usize,
    f: &dyn Fn(&str) -> String,
    j: &JointSpec,
    c: &mut Collector<'_>,
) -> (JointPlacement, Lengths) {
    for (name, given) in [
        ("a", j.a.is_some()),
        ("alpha", j.alpha.is_some()),
        ("d", j.d.is_some()),
        ("theta", j.theta.is_some()),
    ] {
        if given {
            c.error(
                Some(span),
                f(name),
                "a DH field, not allowed with placement = \"urdf\": place the joint with origin = { xyz, rpy } and axis",
            );
        }
    }
    let origin = match j.origin {
        Some(o) => o,
        None => {
            c.error(
                Some(span),
                f("origin"),
                "missing field: placement = \"urdf\" needs origin = { xyz = [x, y, z], rpy = [roll, pitch, yaw] }",
            );
            Default::default()
        }
    };
    c.finite(Some(span), &f("origin.xyz"), &origin.xyz);
    c.finite(Some(span), &f("origin.rpy"), &origin.rpy);
    let mut axis = [0.0, 0.0, 1.0];
    match j.axis {
        None => c.error(
            Some(span),
            f("axis"),
            "missing field: placement = \"urdf\" needs the joint axis in the joint's frame, e.g. axis = [0.0, 0.0, 1.0]",
        ),
        Some(a) => {
            if c.finite(Some(span), &f("axis"), &a) {
                match unit_vector(a) {
                    Some(unit) => axis = unit,
                    None => c.error(
                        Some(span),
                        f("axis"),
                        format!("zero axis {a:?}: give the direction the joint turns about or slides along"),
                    ),
                }
            }
        }
    }
    let [x, y, z] = origin.xyz;
    (
        JointPlacement::Urdf(UrdfPlacement {
            xyz: origin.xyz,
            rpy: origin.rpy,
            axis,
        }),
        vec![("origin.xyz", x), ("origin.xyz", y), ("origin.xyz", z)],
    )
}

/// `limits = { position, velocity, effort }`.
fn check_limits(
    span: usize,
    f: &dyn Fn(&str) -> String,
    l: &LimitsSpec,
    c: &mut Collector<'_>,
) -> Limits {
    let mut limits = Limits::default();
    if let Some(p) = l.position {
        if c.finite(Some(span), &f("limits.position"), &p) && p[0] >= p[1] {
            c.error(
                Some(span),
                f("limits.position"),
                format!("lower limit {} must be below upper limit {}", p[0], p[1]),
            );
        }
        limits.position = Some(p);
    }
    for (name, v, slot) in [
        ("velocity", l.velocity, &mut limits.velocity),
        ("effort", l.effort, &mut limits.effort),
    ] {
        if let Some(v) = v {
            let field = f(&format!("limits.{name}"));
            if c.finite(Some(span), &field, &[v]) && v <= 0.0 {
                c.error(Some(span), field, format!("must be > 0, got {v}"));
            }
            *slot = Some(v);
        }
    }
    limits
}

/// `[joints.link]`: mass, centre of mass and inertia, physical and in bounds. `lengths` are the
/// placement's lengths, bounded by [`MAX_LENGTH`] before the centre of mass's components.
fn check_link(
    span: usize,
    f: &dyn Fn(&str) -> String,
    link: &LinkSpec,
    lengths: &[(&'static str, f64)],
    c: &mut Collector<'_>,
) -> Link {
    if c.finite(Some(span), &f("link.mass"), &[link.mass]) && link.mass < 0.0 {
        c.error(
            Some(span),
            f("link.mass"),
            format!("must be >= 0, got {}", link.mass),
        );
    }
    if link.mass > MAX_MASS {
        c.error(
            Some(span),
            f("link.mass"),
            format!(
                "{} kg is not a physical link mass (over {MAX_MASS:e} kg): check the units",
                link.mass
            ),
        );
    }
    c.finite(Some(span), &f("link.com"), &link.com);
    let com = link.com.map(|x| ("link.com", x));
    for &(name, v) in lengths.iter().chain(com.iter()) {
        if v.abs() > MAX_LENGTH {
            c.error(
                Some(span),
                f(name),
                format!(
                    "{v:?} m is not a physical length (over {MAX_LENGTH:e} m): check the units"
                ),
            );
        }
    }
    let t = link.inertia;
    let inertia = [[t.xx, t.xy, t.xz], [t.xy, t.yy, t.yz], [t.xz, t.yz, t.zz]];
    if c.finite(
        Some(span),
        &f("link.inertia"),
        &[t.xx, t.yy, t.zz, t.xy, t.xz, t.yz],
    ) {
        if [t.xx, t.yy, t.zz, t.xy, t.xz, t.yz]
            .iter()
            .any(|v| v.abs() > MAX_INERTIA)
        {
            c.error(
                Some(span),
                f("link.inertia"),
                format!("a component over {MAX_INERTIA:e} kg m^2 is not physical: check the units"),
            );
        } else {
            check_inertia(c, span, &f("link.inertia"), &inertia);
        }
    }
    Link {
        mass: link.mass,
        com: link.com,
        inertia,
    }
}

/// Positive semi-definiteness (error) and the triangle inequality of the principal moments
/// (warning: published models such as the PUMA's link 1 give only the inertia about the joint
/// axis, which breaks it without being wrong for the dynamics of that joint).
fn check_inertia(c: &mut Collector<'_>, span: usize, field: &str, inertia: &[[f64; 3]; 3]) {
    let e = symmetric_eigenvalues(inertia);
    let scale = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    if e[0] < -tol {
        c.error(
            Some(span),
            field,
            format!(
                "not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e}): a physical inertia has no negative moment",
                e[0], e[1], e[2]
            ),
        );
        return;
    }
    let tri_tol = 1e-9 * scale;
    if e[0] + e[1] < e[2] - tri_tol {
        c.warn(
            Some(span),
            field,
            format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality (no rigid body has them); fine if only the inertia about the joint axis is known",
                e[0], e[1], e[2]
            ),
        );
    }
}

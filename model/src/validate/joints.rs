//! `[[joints]]`: each real joint's placement (the DH fields), rotor inertia, limits and link.
//!
//! The placement is one function ([`check_dh_placement`]) so that another way to place joints
//! (URDF-style origins and axes) adds a sibling check, not a branch through the whole table.

use super::names::Names;
use super::{Collector, MAX_INERTIA, MAX_LENGTH, MAX_MASS, kind, symmetric_eigenvalues};
use crate::model::{Joint, Limits, Link};
use crate::spec::{JointSpec, LimitsSpec, LinkSpec, RobotSpec};

/// Every `[[joints]]` table, in file order.
pub(super) fn check_joints(
    spec: &RobotSpec,
    names: &mut Names,
    c: &mut Collector<'_>,
) -> Vec<Joint> {
    spec.joints
        .iter()
        .enumerate()
        .map(|(i, sj)| check_joint(i, sj.span().start, sj.get_ref(), names, c))
        .collect()
}

/// One `[[joints]]` table (`joints[i]`, starting at byte `span`).
fn check_joint(
    i: usize,
    span: usize,
    j: &JointSpec,
    names: &mut Names,
    c: &mut Collector<'_>,
) -> Joint {
    let f = |s: &str| format!("joints[{i}].{s}");
    names.check(c, span, f("name"), &j.name);
    let lengths = check_dh_placement(span, &f, j, c);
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
        a: j.a,
        alpha: j.alpha,
        d: j.d,
        theta: j.theta,
        rotor_inertia: j.rotor_inertia,
        limits,
        link,
    }
}

/// The DH fields are finite; returns the placement's lengths (field, metres), which
/// [`check_link`] bounds together with the centre of mass.
fn check_dh_placement(
    span: usize,
    f: &dyn Fn(&str) -> String,
    j: &JointSpec,
    c: &mut Collector<'_>,
) -> [(&'static str, f64); 2] {
    c.finite(Some(span), &f("a"), &[j.a]);
    c.finite(Some(span), &f("alpha"), &[j.alpha]);
    c.finite(Some(span), &f("d"), &[j.d]);
    c.finite(Some(span), &f("theta"), &[j.theta]);
    [("a", j.a), ("d", j.d)]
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

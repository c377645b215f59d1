//! `[[virtual_joints]]`: name, attachment, axis and the null-space potential's parameters.

use super::names::{JointRefs, Names};
use super::{Collector, MAX_INERTIA, MAX_MASS, kind, unit_vector};

/// Largest own inertia of a virtual joint: the larger of a link's mass and inertia bounds (a
/// prismatic joint's entry is a mass, a revolute joint's an inertia).
const MAX_VIRTUAL_INERTIA: f64 = if MAX_MASS > MAX_INERTIA {
    MAX_MASS
} else {
    MAX_INERTIA
};
use crate::model::{Attachment, VirtualJoint};
use crate::spec::{RobotSpec, VirtualJointSpec};

/// Every `[[virtual_joints]]` table, in file order.
pub(super) fn check_virtual_joints(
    spec: &RobotSpec,
    names: &mut Names,
    refs: &JointRefs<'_>,
    c: &mut Collector<'_>,
) -> Vec<VirtualJoint> {
    spec.virtual_joints
        .iter()
        .enumerate()
        .map(|(i, sv)| check_virtual_joint(i, sv.span().start, sv.get_ref(), names, refs, c))
        .collect()
}

/// One `[[virtual_joints]]` table (`virtual_joints[i]`, starting at byte `span`).
fn check_virtual_joint(
    i: usize,
    span: usize,
    v: &VirtualJointSpec,
    names: &mut Names,
    refs: &JointRefs<'_>,
    c: &mut Collector<'_>,
) -> VirtualJoint {
    let f = |s: &str| format!("virtual_joints[{i}].{s}");
    names.check(c, span, f("name"), &v.name);
    let after = refs.resolve(c, span, f("after"), &v.after);
    let mut axis = v.axis;
    if c.finite(Some(span), &f("axis"), &v.axis) {
        let unit = unit_vector(v.axis);
        if unit.is_none() {
            c.error(
                Some(span),
                f("axis"),
                format!(
                    "zero axis {:?}: give the direction of the virtual joint",
                    v.axis
                ),
            );
        } else if let Some(u) = unit {
            axis = u;
        }
    }
    c.lengths(Some(span), &f("origin"), &v.origin);
    if c.finite(Some(span), &f("inertia"), &[v.inertia]) {
        if v.inertia <= 0.0 {
            c.error(
                Some(span),
                f("inertia"),
                format!(
                    "must be > 0 (it is the virtual joint's own diagonal entry of M), got {}",
                    v.inertia
                ),
            );
        } else if v.inertia > MAX_VIRTUAL_INERTIA {
            c.error(
                Some(span),
                f("inertia"),
                format!(
                    "{:?} is not a physical inertia (over {MAX_VIRTUAL_INERTIA:e} kg or kg m^2): check the units",
                    v.inertia
                ),
            );
        }
    }
    if c.finite(Some(span), &f("stiffness"), &[v.stiffness]) && v.stiffness < 0.0 {
        c.error(
            Some(span),
            f("stiffness"),
            format!("must be >= 0, got {}", v.stiffness),
        );
    }
    let damping = match v.damping {
        Some(d) => {
            if c.finite(Some(span), &f("damping"), &[d]) && d < 0.0 {
                c.error(Some(span), f("damping"), format!("must be >= 0, got {d}"));
            }
            d
        }
        None => 2.0 * (v.stiffness.max(0.0) * v.inertia.max(0.0)).sqrt(),
    };
    VirtualJoint {
        name: v.name.clone(),
        kind: kind(v.kind),
        after: after.unwrap_or(Attachment::Base),
        axis,
        origin: v.origin,
        inertia: v.inertia,
        stiffness: v.stiffness,
        damping,
    }
}

//! The augmented chain (the real joints with their virtual riders, base to tip) and the
//! structural warnings about joints that cannot move the control point.

use super::{Collector, MAX_JOINTS};
use crate::model::{Attachment, ChainJoint, ControlPoint, Joint, VirtualJoint};
use crate::spec::RobotSpec;

/// Base virtual joints first, then each real joint followed by the virtual joints riding on it.
pub(super) fn augmented_chain(
    joints: &[Joint],
    virtual_joints: &[VirtualJoint],
) -> Vec<ChainJoint> {
    let mut chain = Vec::new();
    for (i, v) in virtual_joints.iter().enumerate() {
        if v.after == Attachment::Base {
            chain.push(ChainJoint::Virtual(i));
        }
    }
    for r in 0..joints.len() {
        chain.push(ChainJoint::Real(r));
        for (i, v) in virtual_joints.iter().enumerate() {
            if v.after == Attachment::Joint(r) {
                chain.push(ChainJoint::Virtual(i));
            }
        }
    }
    chain
}

/// Warnings: joints (real or virtual) beyond the control point's frame, or a control point
/// fixed in the base.
pub(super) fn warn_unmoved_joints(
    spec: &RobotSpec,
    joints: &[Joint],
    virtual_joints: &[VirtualJoint],
    control_point: &ControlPoint,
    c: &mut Collector<'_>,
) {
    let cp_span = spec.control_point.span().start;
    if let Attachment::Joint(k) = control_point.frame {
        if k + 1 < joints.len() {
            let later: Vec<&str> = joints[k + 1..].iter().map(|j| j.name.as_str()).collect();
            c.warn(
                Some(cp_span),
                "control_point.frame",
                format!(
                    "the control point rides on {}: joints after it ({}) do not move it and get zero Jacobian columns",
                    joints[k].name,
                    later.join(", ")
                ),
            );
        }
        for (i, v) in virtual_joints.iter().enumerate() {
            if let Attachment::Joint(a) = v.after
                && a > k
            {
                c.warn(
                    Some(spec.virtual_joints[i].span().start),
                    format!("virtual_joints[{i}].after"),
                    format!(
                        "{} rides on {}, beyond the control point's frame {}: its Jacobian column is zero",
                        v.name, joints[a].name, joints[k].name
                    ),
                );
            }
        }
    } else if !joints.is_empty() {
        c.warn(
            Some(cp_span),
            "control_point.frame",
            "the control point is fixed in the base: only virtual joints on the base move it",
        );
    }
}

/// At most [`MAX_JOINTS`] joints, real and virtual together; an error at the first joint over
/// the bound (`joints[32]`, or `virtual_joints[k]` when the real joints fit). Returns whether
/// the count fits.
pub(super) fn check_joint_count(spec: &RobotSpec, c: &mut Collector<'_>) -> bool {
    let (real, virtuals) = (spec.joints.len(), spec.virtual_joints.len());
    if real + virtuals <= MAX_JOINTS {
        return true;
    }
    let why =
        "the generated kernels are fixed-size and grow faster than the square of the joint count";
    if real > MAX_JOINTS {
        c.error(
            Some(spec.joints[MAX_JOINTS].span().start),
            "joints",
            format!("{real} joints: a spec has at most {MAX_JOINTS} ({why})"),
        );
    } else {
        let k = MAX_JOINTS - real;
        c.error(
            Some(spec.virtual_joints[k].span().start),
            "virtual_joints",
            format!(
                "{real} real and {virtuals} virtual joints: a spec has at most {MAX_JOINTS} in all ({why})"
            ),
        );
    }
    false
}

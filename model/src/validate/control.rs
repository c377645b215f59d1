//! `[control_point]` and `[task]`: where the controlled point sits and which twist rows the
//! task controls.

use super::Collector;
use super::names::JointRefs;
use crate::model::{Attachment, ControlPoint, TwistRow};
use crate::spec::RobotSpec;

/// `[control_point]`: its frame names the base or a real joint, its offset is finite and a
/// physical length, its rpy finite.
pub(super) fn check_control_point(
    spec: &RobotSpec,
    refs: &JointRefs<'_>,
    c: &mut Collector<'_>,
) -> ControlPoint {
    let cp_span = spec.control_point.span().start;
    let cp = spec.control_point.get_ref();
    let frame = refs.resolve(c, cp_span, "control_point.frame".into(), &cp.frame);
    c.lengths(Some(cp_span), "control_point.offset", &cp.offset);
    c.finite(Some(cp_span), "control_point.rpy", &cp.rpy);
    ControlPoint {
        frame: frame.unwrap_or(Attachment::Base),
        offset: cp.offset,
        rpy: cp.rpy,
    }
}

/// `[task]`: known rows, each once, at least one; all six if the table is missing.
pub(super) fn check_task(spec: &RobotSpec, c: &mut Collector<'_>) -> Vec<TwistRow> {
    let mut task_rows = Vec::new();
    match &spec.task {
        None => task_rows.extend(TwistRow::ALL),
        Some(t) => {
            let span = t.span().start;
            if t.get_ref().rows.is_empty() {
                c.error(
                    Some(span),
                    "task.rows",
                    "no task rows: list some of x y z rx ry rz (or drop [task] for all six)",
                );
            }
            for (k, r) in t.get_ref().rows.iter().enumerate() {
                match TwistRow::from_name(r) {
                    None => c.error(
                        Some(span),
                        format!("task.rows[{k}]"),
                        format!("unknown task row {r:?}: expected one of x y z rx ry rz"),
                    ),
                    Some(row) if task_rows.contains(&row) => c.error(
                        Some(span),
                        format!("task.rows[{k}]"),
                        format!("task row {r:?} is repeated"),
                    ),
                    Some(row) => task_rows.push(row),
                }
            }
        }
    }
    task_rows
}

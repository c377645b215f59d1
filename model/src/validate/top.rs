//! The top-level keys: `name`, `dh`, `gravity`, and that the chain has a joint at all.

use super::{Collector, MAX_GRAVITY};
use crate::model::DhConvention;
use crate::spec::{DhSpec, RobotSpec};

/// Checks `name`, `gravity` and that `[[joints]]` is not empty; returns the DH convention.
pub(super) fn check_top_level(spec: &RobotSpec, c: &mut Collector<'_>) -> DhConvention {
    check_robot_name(&spec.name, c);
    let dh = match spec.dh {
        DhSpec::Modified => DhConvention::Modified,
        DhSpec::Standard => DhConvention::Standard,
    };
    if c.finite(None, "gravity", &spec.gravity)
        && spec.gravity.iter().any(|g| g.abs() > MAX_GRAVITY)
    {
        c.error(
            None,
            "gravity",
            format!(
                "{:?} m/s^2 is not a physical gravity (a component over {MAX_GRAVITY:e} m/s^2): check the units",
                spec.gravity
            ),
        );
    }
    if spec.joints.is_empty() {
        c.error(
            None,
            "joints",
            "the chain is empty: add at least one [[joints]] table",
        );
    }
    dh
}

/// The robot's name names the generated module and unit type: the rule is
/// [`crate::ident::robot_name_problem`] (no keyword, a usable type name).
fn check_robot_name(name: &str, c: &mut Collector<'_>) {
    if let Some(why) = crate::ident::robot_name_problem(name) {
        c.error(None, "name", format!("{name:?} {why}"));
    }
}

//! The top-level keys: `name`, `dh` or `placement`, `gravity`, and that the chain has a joint
//! at all.

use super::{Collector, MAX_GRAVITY};
use crate::model::{DhConvention, Placement};
use crate::spec::{DhSpec, PlacementSpec, RobotSpec};

/// Checks `name`, `gravity`, that exactly one of `dh` and `placement` is given and that
/// `[[joints]]` is not empty; returns the placement form (`None` if `dh`/`placement` is wrong,
/// which is then reported here once and the joints' placement fields go unchecked).
pub(super) fn check_top_level(spec: &RobotSpec, c: &mut Collector<'_>) -> Option<Placement> {
    check_robot_name(&spec.name, c);
    let dh = match (spec.dh, spec.placement) {
        (Some(DhSpec::Modified), None) => Some(Placement::Dh(DhConvention::Modified)),
        (Some(DhSpec::Standard), None) => Some(Placement::Dh(DhConvention::Standard)),
        (None, Some(PlacementSpec::Urdf)) => Some(Placement::Urdf),
        (None, None) => {
            c.error(
                None,
                "dh",
                "missing field: give dh = \"modified\" or \"standard\" (DH rows), or placement = \"urdf\" (origins and axes)",
            );
            None
        }
        (Some(_), Some(_)) => {
            c.error(
                None,
                "placement",
                "dh and placement are both given: keep one (dh for DH rows, placement = \"urdf\" for origins and axes)",
            );
            None
        }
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

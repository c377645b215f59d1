//! Scenarios: a robot spec, a start configuration, a task-space path, the controllers and the
//! plant, read from a scenario file (`vjoint simulate FILE.toml`, format in
//! [`crate::scenario_file`] and `scenarios/example.toml`).
//!
//! The shipped scenarios are files in `scenarios/` compiled into the program (so that
//! `vjoint simulate wrist` runs from any directory): the paper's two PUMA 560 experiments (its
//! Figures 5-7), the planar arm of its Figure 1 and a non-singular yardstick of the same length
//! and speed as `wrist`, and the modern arms: the UR5e through its wrist singularity and the
//! Franka Panda out to its stretched elbow. Every target moves the control point along segments with quintic
//! timing, zero velocity at both ends, and exact feed-forward velocity and acceleration.

use std::path::Path;

use vjoint_model::SpecError;

pub use crate::plant::{ModelErrorSpec, PlantRuns, ScenarioPlant};
pub use crate::scenario::Scenario;
use crate::scenario_file::{error, from_str};

/// The shipped scenarios, in presentation order: `(name, file, contents)`.
pub const SHIPPED: [(&str, &str, &str); 6] = [
    (
        "wrist",
        "experiments/scenarios/wrist.toml",
        include_str!("../scenarios/wrist.toml"),
    ),
    (
        "combined",
        "experiments/scenarios/combined.toml",
        include_str!("../scenarios/combined.toml"),
    ),
    (
        "planar2",
        "experiments/scenarios/planar2.toml",
        include_str!("../scenarios/planar2.toml"),
    ),
    (
        "yardstick",
        "experiments/scenarios/yardstick.toml",
        include_str!("../scenarios/yardstick.toml"),
    ),
    (
        "ur5e_wrist",
        "experiments/scenarios/ur5e_wrist.toml",
        include_str!("../scenarios/ur5e_wrist.toml"),
    ),
    (
        "panda_elbow",
        "experiments/scenarios/panda_elbow.toml",
        include_str!("../scenarios/panda_elbow.toml"),
    ),
];

/// The shipped specs the shipped scenarios name, compiled in: `(file, contents)`. They come
/// from the `vjoint-generated` crate, whose package holds them (a path into another package
/// would break `cargo package`).
pub const SHIPPED_SPECS: [(&str, &str); 7] = vjoint_generated::SPECS;

/// All shipped scenario names, in presentation order.
pub const NAMES: [&str; 6] = [
    "wrist",
    "combined",
    "planar2",
    "yardstick",
    "ur5e_wrist",
    "panda_elbow",
];

/// Load a shipped scenario by name (from the copy compiled into the program).
///
/// # Errors
/// An unknown name (one line listing the known ones), or a shipped file that no longer
/// validates.
pub fn shipped(name: &str) -> Result<Scenario, SpecError> {
    match SHIPPED.iter().find(|(n, _, _)| *n == name) {
        Some((_, file, src)) => from_str(src, file, &shipped_spec),
        None => Err(error(
            name,
            "",
            format!(
                "unknown scenario {name:?} (shipped: {}; or give a scenario file, FILE.toml)",
                NAMES.join(", ")
            ),
        )),
    }
}

/// A shipped scenario by name; `None` for an unknown name or a file that does not validate.
pub fn scenario(name: &str) -> Option<Scenario> {
    shipped(name).ok()
}

/// Largest scenario file read (bytes): the commented example is 5 kB, so this only stops an
/// unbounded read (`/dev/zero`); the simulated time and segment count are the bounds that
/// matter ([`crate::scenario_file::MAX_SIMULATED_TIME`]).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Load a scenario file from disk; its spec path is relative to the file.
///
/// # Errors
/// Every problem of the file (or of its spec), one diagnostic each, naming the file, the line
/// where TOML gives one, and the field.
pub fn load(path: impl AsRef<Path>) -> Result<Scenario, SpecError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    match vjoint_model::read_bounded(path, MAX_SCENARIO_BYTES) {
        Ok(Some(src)) => from_str(&src, &file, &|p: &Path| vjoint_model::load(p)),
        Ok(None) => Err(error(
            &file,
            "",
            format!(
                "larger than {} MiB: not a scenario (the commented example is 5 kB)",
                MAX_SCENARIO_BYTES >> 20
            ),
        )),
        Err(e) => Err(error(&file, "", format!("cannot read the scenario: {e}"))),
    }
}

/// A scenario by name (a shipped one) or by file (anything ending in `.toml` or holding a
/// path separator).
///
/// # Errors
/// As [`shipped`] and [`load`].
pub fn resolve(name_or_file: &str) -> Result<Scenario, SpecError> {
    if name_or_file.ends_with(".toml") || name_or_file.contains(['/', '\\']) {
        load(name_or_file)
    } else {
        shipped(name_or_file)
    }
}

/// `a/b/../c` -> `a/c`, `./a` -> `a`: a path with its `.` and `..` steps resolved lexically.
fn normalize(path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in path.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                if parts.last().is_some_and(|p| p != "..") {
                    parts.pop();
                } else {
                    parts.push("..".into());
                }
            }
            other => parts.push(other.as_os_str().to_string_lossy().into_owned()),
        }
    }
    parts.join("/")
}

/// The spec of a shipped scenario, from the copies compiled in.
fn shipped_spec(path: &Path) -> Result<vjoint_model::Checked, SpecError> {
    let key = normalize(path);
    match SHIPPED_SPECS.iter().find(|(f, _)| *f == key) {
        Some((file, src)) => vjoint_model::from_toml_str(src, file),
        None => Err(error(
            &key,
            "",
            "not a shipped spec (a shipped scenario names one of generated/robots/)".to_string(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_normalize_lexically() {
        assert_eq!(
            normalize(Path::new(
                "experiments/scenarios/../../generated/robots/puma560.toml"
            )),
            "generated/robots/puma560.toml"
        );
        assert_eq!(normalize(Path::new("./a/./b/../c")), "a/c");
        assert_eq!(normalize(Path::new("../x")), "../x");
    }

    #[test]
    fn every_shipped_scenario_loads() {
        for name in NAMES {
            let s = shipped(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name, name);
        }
        assert!(shipped("elbow").is_err());
    }
}

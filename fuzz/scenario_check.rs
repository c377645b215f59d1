// The property of the scenario-file loader, shared by the cargo-fuzz target
// (`fuzz/fuzz_targets/scenario.rs`) and the proptest run of the normal test suite
// (`tests/hardening_scenario_fuzz.rs`, which `include!`s this file).
//
// For any bytes: `vjoint_experiments::scenario_file::from_str` returns (no panic, no
// allocation without bound, no hang); a rejection has at least one error and every
// diagnostic is one line naming the file; an accepted scenario is within the bounds (simulated
// time, segment count) and starts at a finite configuration. The spec a scenario names is one
// of the shipped specs, by file name (`puma560.toml`, ...), compiled in.

/// What one input did.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioOutcome {
    /// Not UTF-8.
    NotUtf8,
    /// Rejected with this many errors.
    Rejected(usize),
    /// Accepted.
    Accepted,
}

const SCENARIO_FILE: &str = "scenarios/fuzz.toml";

/// The shipped specs by file name.
const SPECS: &[(&str, &str)] = &[
    ("puma560.toml", include_str!("../generated/robots/puma560.toml")),
    ("puma560_plain.toml", include_str!("../generated/robots/puma560_plain.toml")),
    ("planar2.toml", include_str!("../generated/robots/planar2.toml")),
    ("ur5e.toml", include_str!("../generated/robots/ur5e.toml")),
    ("panda.toml", include_str!("../generated/robots/panda.toml")),
];

fn read_spec(path: &std::path::Path) -> Result<vjoint_model::Checked, vjoint_model::SpecError> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    match SPECS.iter().find(|(f, _)| *f == name) {
        Some((f, src)) => vjoint_model::from_toml_str(src, f),
        None => Err(vjoint_experiments::scenario_file::error(
            &path.display().to_string(),
            "",
            "no such spec".to_string(),
        )),
    }
}

/// Run one input through the loader; panics if a property is violated.
#[allow(dead_code)]
pub fn check_scenario_bytes(data: &[u8]) -> ScenarioOutcome {
    let Ok(src) = std::str::from_utf8(data) else {
        return ScenarioOutcome::NotUtf8;
    };
    check_scenario_str(src)
}

/// As [`check_scenario_bytes`], on text.
pub fn check_scenario_str(src: &str) -> ScenarioOutcome {
    use vjoint_experiments::scenario_file::{MAX_SEGMENTS, MAX_SIMULATED_TIME, from_str};
    match from_str(src, SCENARIO_FILE, &read_spec) {
        Err(e) => {
            assert!(!e.errors.is_empty(), "a rejection without an error\n{src}");
            for d in &e.errors {
                let shown = d.to_string();
                assert!(
                    !shown.contains('\n') && !shown.contains('\r'),
                    "a diagnostic spans several lines: {shown:?}\n--- input ---\n{src}"
                );
                assert!(!d.message.trim().is_empty(), "empty message: {shown:?}");
                assert!(!d.file.is_empty(), "no file: {shown:?}");
            }
            ScenarioOutcome::Rejected(e.errors.len())
        }
        Ok(s) => {
            assert!(
                s.duration() <= MAX_SIMULATED_TIME + 1e-9,
                "accepted {} s of simulated time\n{src}",
                s.duration()
            );
            assert!(s.path.segments.len() <= MAX_SEGMENTS);
            assert!(s.q0.iter().all(|x| x.is_finite()), "start not finite\n{src}");
            ScenarioOutcome::Accepted
        }
    }
}

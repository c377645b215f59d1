// The property of the URDF importer, shared by the cargo-fuzz target
// (`fuzz/fuzz_targets/urdf.rs`) and the proptest run of the normal test suite
// (`tests/hardening_import_fuzz.rs`, which `include!`s this file).
//
// For any bytes: `vjoint_urdf::import` returns (no panic, no stack overflow, no hang); a
// rejection is one line naming the file; an accepted import has at most
// `vjoint_model::MAX_JOINTS` joints and its spec text passes the spec validator.

/// What one input did.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImportOutcome {
    /// Not UTF-8 (the CLI reads URDFs as UTF-8 text).
    NotUtf8,
    /// Refused.
    Rejected,
    /// Imported, with this many joints.
    Accepted(usize),
}

const URDF_FILE: &str = "fuzz.urdf";

/// Run one input through the importer; panics if a property is violated.
#[allow(dead_code)]
pub fn check_urdf_bytes(data: &[u8]) -> ImportOutcome {
    let Ok(text) = std::str::from_utf8(data) else {
        return ImportOutcome::NotUtf8;
    };
    check_urdf_str(text)
}

/// As [`check_urdf_bytes`], on text.
pub fn check_urdf_str(text: &str) -> ImportOutcome {
    match vjoint_urdf::import(text, URDF_FILE, &Default::default()) {
        Err(e) => {
            let line = e.to_string();
            assert!(
                !line.contains('\n') && !line.contains('\r'),
                "a multi-line error: {line:?}\n--- input ---\n{text}"
            );
            assert!(line.starts_with(URDF_FILE), "names another file: {line:?}");
            assert!(line.contains(": error: "), "not a diagnostic: {line:?}");
            ImportOutcome::Rejected
        }
        Ok(imported) => {
            let n = imported.robot.joints.len();
            assert!(n <= vjoint_model::MAX_JOINTS, "imported {n} joints\n{text}");
            // What the importer writes, the validator accepts (a path without joints is
            // written too, and refused by the validator as a spec without joints).
            if n > 0
                && let Err(e) = vjoint_model::from_toml_str(&imported.spec_toml, "imported.toml")
            {
                panic!(
                    "the imported spec does not validate: {e}\n--- input ---\n{text}\n--- spec ---\n{}",
                    imported.spec_toml
                );
            }
            ImportOutcome::Accepted(n)
        }
    }
}

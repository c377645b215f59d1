// The property of the spec parser and validator, shared by the cargo-fuzz target
// (`fuzz/fuzz_targets/spec.rs`) and the proptest/mutation runs of the normal test suite
// (`tests/hardening_spec_fuzz.rs`, which `include!`s this file, so the fuzz body always
// type-checks against the current API).
//
// For any bytes: `vjoint_model::from_toml_str` returns (no panic, no hang); a rejection has at
// least one error and every diagnostic is one clear line (non-empty message, no line break, the
// file name given, a line number inside the source); an accepted model evaluates to finite
// kinematics and dynamics at the zero configuration (the reference, virtual joints at 0).

/// What one input did.
#[allow(dead_code)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecOutcome {
    /// Not UTF-8 (the CLI reads specs as UTF-8 text; `from_toml_str` takes `&str`).
    NotUtf8,
    /// Rejected with this many errors.
    Rejected(usize),
    /// Accepted with this many warnings.
    Accepted(usize),
}

const FUZZ_FILE: &str = "fuzz.toml";

fn check_diagnostic(d: &vjoint_model::Diagnostic, src: &str) {
    let shown = d.to_string();
    assert!(
        !d.message.trim().is_empty(),
        "empty diagnostic message: {shown:?}\n--- input ---\n{src}"
    );
    assert!(
        !shown.contains('\n') && !shown.contains('\r'),
        "a diagnostic spans several lines: {shown:?}\n--- input ---\n{src}"
    );
    assert_eq!(
        d.file, FUZZ_FILE,
        "diagnostic names another file: {shown:?}"
    );
    if let Some(line) = d.line {
        let lines = src.lines().count().max(1);
        assert!(
            line >= 1 && line <= lines + 1,
            "diagnostic line {line} outside the {lines}-line input: {shown:?}\n--- input ---\n{src}"
        );
    }
}

/// Run one input through the parser and validator; panics if a property is violated.
#[allow(dead_code)]
pub fn check_spec_bytes(data: &[u8]) -> SpecOutcome {
    let Ok(src) = std::str::from_utf8(data) else {
        return SpecOutcome::NotUtf8;
    };
    check_spec_str(src)
}

/// As [`check_spec_bytes`], on text.
pub fn check_spec_str(src: &str) -> SpecOutcome {
    match vjoint_model::from_toml_str(src, FUZZ_FILE) {
        Err(e) => {
            assert!(
                !e.errors.is_empty(),
                "a rejection without an error\n--- input ---\n{src}"
            );
            for d in e.errors.iter().chain(e.warnings.iter()) {
                check_diagnostic(d, src);
            }
            for d in &e.errors {
                assert_eq!(d.severity, vjoint_model::Severity::Error);
            }
            SpecOutcome::Rejected(e.errors.len())
        }
        Ok(checked) => {
            for d in &checked.warnings {
                check_diagnostic(d, src);
                assert_eq!(d.severity, vjoint_model::Severity::Warning);
            }
            let model = &checked.model;
            assert!(
                model.n_real() >= 1,
                "accepted a model without joints\n{src}"
            );
            assert_eq!(model.dof(), model.n_real() + model.n_virtual());
            assert!(model.task_dim() >= 1 && model.task_dim() <= 6);
            // A validated model must evaluate to finite numbers (validation rejects unphysical
            // magnitudes); bounded size so one input stays fast.
            if model.dof() <= 16 {
                let zeros = vec![0.0; model.n_real()];
                let ev = vjoint_reference::evaluate(model, &zeros, &zeros);
                let finite = |rows: &Vec<Vec<f64>>| rows.iter().flatten().all(|x| x.is_finite());
                assert!(finite(&ev.pose), "accepted model: pose not finite\n{src}");
                assert!(finite(&ev.jacobian), "accepted model: J not finite\n{src}");
                assert!(finite(&ev.mass), "accepted model: M not finite\n{src}");
                assert!(
                    ev.gravity.iter().all(|x| x.is_finite()),
                    "accepted model: g not finite\n{src}"
                );
            }
            SpecOutcome::Accepted(checked.warnings.len())
        }
    }
}

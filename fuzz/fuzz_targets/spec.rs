//! cargo-fuzz target: the spec parser and validator on arbitrary bytes, then the generator on
//! every spec they accept.
//!
//!     cd fuzz && cargo +nightly fuzz run spec -- -max_total_time=60
//!
//! The parser's and validator's property lives in `fuzz/spec_check.rs`, also run (proptest and
//! a seeded mutation fuzzer) by `tests/hardening_spec_fuzz.rs` in the normal test suite. Here,
//! on top: an accepted spec generates (`vjoint_codegen::generate_with`, no error) and the
//! generated source parses as a Rust file (`syn`). The spec's path is taken from the input's
//! first characters, line breaks and `*/` included, so that the header's escaping is fuzzed
//! too.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("../spec_check.rs");

/// Largest augmented chain generated per input (the generator's time grows with it; the
/// shipped arms have at most 10).
const MAX_GENERATED_DOF: usize = 10;

fn check_generated(src: &str) {
    let Ok(checked) = vjoint_model::from_toml_str(src, FUZZ_FILE) else {
        return;
    };
    let model = &checked.model;
    if model.dof() > MAX_GENERATED_DOF {
        return;
    }
    let opts = vjoint_codegen::GenerateOptions {
        spec_name: src.chars().take(64).collect(),
        ..Default::default()
    };
    let generated = vjoint_codegen::generate_with(model, &opts)
        .unwrap_or_else(|e| panic!("accepted spec does not generate: {e}\n--- input ---\n{src}"));
    if let Err(e) = syn::parse_file(&generated.source) {
        panic!("generated source does not parse: {e}\n--- input ---\n{src}");
    }
}

fuzz_target!(|data: &[u8]| {
    if let SpecOutcome::Accepted(_) = check_spec_bytes(data)
        && let Ok(src) = std::str::from_utf8(data)
    {
        check_generated(src);
    }
});

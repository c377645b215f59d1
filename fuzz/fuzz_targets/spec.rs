//! cargo-fuzz target: the spec parser and validator on arbitrary bytes.
//!
//!     cd fuzz && cargo +nightly fuzz run spec -- -max_total_time=60
//!
//! The property lives in `fuzz/spec_check.rs`, also run (proptest and a seeded mutation
//! fuzzer) by `tests/hardening_spec_fuzz.rs` in the normal test suite.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("../spec_check.rs");

fuzz_target!(|data: &[u8]| {
    check_spec_bytes(data);
});

//! cargo-fuzz target: the scenario-file loader on arbitrary bytes.
//!
//!     cd fuzz && cargo +nightly fuzz run scenario corpus/scenario seeds/scenario -- -max_total_time=60
//!
//! The property lives in `fuzz/scenario_check.rs`, also run (proptest) by
//! `tests/hardening_scenario_fuzz.rs` in the normal test suite.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("../scenario_check.rs");

fuzz_target!(|data: &[u8]| {
    check_scenario_bytes(data);
});

//! cargo-fuzz target: the URDF importer on arbitrary bytes.
//!
//!     cd fuzz && cargo +nightly fuzz run urdf corpus/urdf seeds/urdf -- -max_total_time=60
//!
//! The property lives in `fuzz/urdf_check.rs`, also run (proptest) by
//! `tests/hardening_import_fuzz.rs` in the normal test suite.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("../urdf_check.rs");

fuzz_target!(|data: &[u8]| {
    check_urdf_bytes(data);
});

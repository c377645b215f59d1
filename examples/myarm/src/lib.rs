//! A user crate for a new manipulator: `build.rs` turns `robots/myarm.toml` into kernels, and
//! this crate exposes them (`myarm::pose`, `myarm::jacobian`, ..., and `myarm::Myarm`, which
//! implements `vjoint_runtime::Robot` so every runtime controller can drive it).
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

//! A user crate for a new manipulator: `build.rs` turns `robots/myarm.toml` into kernels, and
//! this crate exposes them (`myarm::pose`, `myarm::jacobian`, ..., and `myarm::Myarm`, which
//! implements `vjoint_kernel::Robot` so every controller of `vjoint-runtime` can drive it).
//!
//! Its dependencies are `vjoint-kernel` and `libm` only; the program that runs a controller on
//! it lives in its own crate (`examples/myarm-control`), as a user's would.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

//! # vjoint-generated
//!
//! The kernels of the robots vjoint ships, generated at build time from `robots/*.toml` by
//! `vjoint-codegen` (see `build.rs`): one module per spec, each with `pose`, `jacobian`,
//! `mass_matrix`, `gravity`, `bias`, `jdot_qdot`, `operational_space_inertia`,
//! `inverse_dynamics`, `mass_matrix_inverse` and `forward_dynamics`, the dimensions
//! as constants, and a unit type implementing [`vjoint_kernel::Robot`] (the trait the
//! controllers of `vjoint-runtime` drive).
//!
//! - [`puma560`]: the PUMA 560 with the paper's virtual joints (10-joint mechanism);
//! - [`puma560_plain`]: the same arm without virtual joints;
//! - [`planar2`]: the paper's two-link planar arm with one virtual prismatic joint.
//!
//! `no_std`, allocation-free, panic-free.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

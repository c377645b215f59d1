//! vjoint-codegen: the symbolic code generator of vjoint.
//!
//! The generator runs the robot algorithms (forward kinematics, Jacobian, composite-rigid-body
//! mass matrix, recursive Newton-Euler) symbolically on an expression graph ([`expr::Graph`]),
//! where hash-consing and local simplification share common subexpressions and remove what the
//! robot's zeros and right angles make trivial, and then writes the result as readable,
//! allocation-free, `no_std` Rust ([`expr::Emitter`], [`expr::format_source`]).
//!
//! The generated module needs two crates beside it: `vjoint-kernel`, whose `Robot` trait it
//! implements (and whose `RobotInfo`, `TwistRow`, `KernelError` and pivot tolerance it uses),
//! and `libm`. A robot crate adds `vjoint-runtime` only to run a controller; see [`builder`]
//! for the build-script setup.
#![warn(missing_docs)]

pub mod builder;
pub mod expr;
pub mod generate;
pub mod sym;

pub use builder::{BuildError, Builder, compile, configure};
pub use generate::{GenerateError, GenerateOptions, Generated, generate, generate_with};

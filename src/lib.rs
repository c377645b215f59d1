//! # vjoint
//!
//! Singularity-robust manipulator control with virtual joints (Oetomo, Ang, Lim): a robot spec,
//! an independent numeric reference, a kernel generator and controllers. This crate is the
//! facade and the `vjoint` command-line program; the pieces live in their own crates:
//!
//! - [`model`] (vjoint-model): the TOML robot spec and the validated [`model::Model`];
//! - [`reference`](mod@reference) (vjoint-reference): the generic faer reference of every quantity.
//!
//! Analysis here: [`singular`] finds and names the real arm's singular families, [`coverage`]
//! checks a virtual layout against them (`vjoint check`), [`suggest`] proposes one
//! (`vjoint suggest`).
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Small dense linear algebra (Jacobi sweeps, elimination) reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub use vjoint_model as model;
pub use vjoint_reference as reference;

pub mod cli;
pub mod coverage;
pub mod experiments;
pub mod singular;
pub mod spectrum;
pub mod suggest;

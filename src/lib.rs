//! # vjoint
//!
//! Singularity-robust manipulator control with virtual joints (Oetomo, Ang, Lim): a robot spec,
//! an independent numeric reference, a kernel generator and controllers. This crate is the
//! facade and the `vjoint` command-line program; the pieces live in their own crates:
//!
//! - [`model`] (vjoint-model): the TOML robot spec and the validated [`model::Model`];
//! - [`reference`](mod@reference) (vjoint-reference): the generic faer reference of every quantity;
//! - [`analysis`] (vjoint-analysis): [`singular`] finds and names the real arm's singular
//!   families, [`coverage`] checks a virtual layout against them (`vjoint check`), [`suggest`]
//!   proposes one (`vjoint suggest`);
//! - [`experiments`] (vjoint-experiments): scenario files, the controller registry, the run
//!   loop, reports and plots (`vjoint simulate`, `vjoint demo`).
//!
//! The paths `vjoint::singular`, `vjoint::coverage`, `vjoint::suggest`, `vjoint::spectrum` and
//! `vjoint::experiments::*` of earlier releases are re-exports of those crates.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub use vjoint_analysis as analysis;
pub use vjoint_analysis::{coverage, singular, spectrum, suggest};
pub use vjoint_experiments as experiments;
pub use vjoint_model as model;
pub use vjoint_reference as reference;

pub mod cli;

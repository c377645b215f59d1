//! # vjoint-analysis
//!
//! What a robot spec's real arm can lose, and whether its virtual joints give it back:
//!
//! - [`singular`] finds the real arm's singular families by a bounded Newton projection onto
//!   `sigma_min(J) = 0` and names them (`s5 = 0`, the elbow, the head);
//! - [`coverage`] checks a virtual-joint layout against them (the verdict of `vjoint check`);
//! - [`suggest`] proposes a layout that restores full rank at every family (`vjoint suggest`);
//! - [`spectrum`] holds the small symmetric eigen-problems both read.
//!
//! It depends on the model and the faer reference only (and the runtime's Jacobi solver), never
//! on the command-line program, so a binding or a test harness can call it directly.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Small dense linear algebra (Jacobi sweeps, elimination) reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod coverage;
pub mod singular;
pub mod spectrum;
pub mod suggest;

//! The robot's algorithms run symbolically on the expression graph: forward kinematics and the
//! Jacobian ([`kinematics`]), the composite-rigid-body mass matrix and Newton-Euler
//! ([`dynamics`]), the fixed-size factorisation behind Lambda ([`factor`]), all gathered per
//! robot in [`Kernels`]; the operational-space control step on their nodes ([`step`]).
//!
//! Nothing is expanded into closed form: every intermediate of the recursions is a graph node,
//! and hash-consing plus constant folding remove what the robot's zeros and right angles make
//! trivial (`docs/design.md`, sections 4 and 5).

// The recursions and factorisations index several arrays by the same joint index; written
// with explicit indices they read like the textbook formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod dynamics;
pub mod factor;
pub mod forward_dynamics;
pub mod kernels;
pub mod kinematics;
pub mod regroup;
pub mod robot;
pub mod spatial;
pub mod step;

pub use kernels::{Kernel, Kernels};
pub use step::Steps;

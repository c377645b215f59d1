//! # vjoint-test-support
//!
//! What vjoint's tests, benches and examples share, in one place: a seeded generator
//! ([`Rng`]), random chains built as models ([`chain`]) or written as spec text that goes
//! through the parser and the validator ([`spec`]), the shipped specs ([`shipped`]), the
//! PUMA 560's constants and singular configurations ([`puma`]), small rotation helpers
//! ([`pose`]), error measures ([`measure`]), a robot's kernels against another route's values
//! ([`kernels`]), wrappers that hide some of a robot's `Robot` methods ([`robots`]) and,
//! behind the `faer` feature, comparisons of faer matrices (`mat`).
//!
//! It depends on `vjoint-model` and the kernel contract (`vjoint-kernel`) only, never on the
//! reference, the generator or the runtime, so the generator's tests stay independent of the reference's implementation: the two routes they
//! compare share nothing but the model.
//!
//! ```
//! use vjoint_test_support::{Rng, spec::random_spec};
//! let mut rng = Rng::new(7);
//! let model = random_spec(&mut rng, "arm", 4, 2).model();
//! assert_eq!((model.n_real(), model.dof()), (4, 6));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod arm;
pub mod chain;
pub mod kernels;
#[cfg(feature = "faer")]
pub mod mat;
pub mod measure;
pub mod pose;
pub mod puma;
mod rng;
pub mod robots;
pub mod shipped;
pub mod spec;

pub use rng::{Rng, property_seed};

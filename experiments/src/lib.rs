//! The paper's experiments in simulation: scenarios read from scenario files (the shipped ones
//! by name), every controller on the same loop, tables, CSV and plots (`vjoint simulate`, and
//! the flagship demo of `cargo run --release`).
//!
//! A library of its own, above the simulator, so that the command-line program, the Python
//! package and a user's own harness run the same scenarios the same way.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

// From the bottom up: plain data, parsing, the run loop and the registry, the one entry
// point, then what reads the runs (reports, plots, files).
pub mod gains;
pub mod margins;
pub mod plant;
pub mod robots;
pub mod scenario;
pub mod trajectory;

pub mod scenario_file;
pub mod scenarios;

pub mod controllers;
pub mod run;

pub mod experiment;

pub mod output;
pub mod plot;
pub mod reach;
pub mod report;

// Above the entry point: every singular family of an arm, crossed (`vjoint tour`).
pub mod tour;

pub use experiment::{PlantChoice, RunError, RunOptions, run_scenario};
pub use scenario::Scenario;

//! The paper's experiments in simulation: named scenarios, every controller on the same loop,
//! tables, CSV and plots (`vjoint simulate`, and the flagship demo of `cargo run --release`).

pub mod controllers;
pub mod output;
pub mod plot;
pub mod report;
pub mod run;
pub mod scenarios;
pub mod trajectory;

//! # vjoint-runtime
//!
//! The controllers of vjoint, generic over any robot whose kernels the generator emitted (and
//! over the faer reference), through the [`Robot`] trait.
//!
//! `no_std`: the trait and the controllers use fixed-size arrays only and never allocate.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod robot;

pub use robot::{KernelError, Robot, RobotInfo};

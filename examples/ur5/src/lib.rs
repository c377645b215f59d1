//! A user crate for an arm that comes as URDF: `vjoint import` turned the UR5's URDF into
//! `robots/ur5.toml` (URDF-style joint placements), `build.rs` turns that spec into kernels,
//! and this crate exposes them (`ur5::pose`, `ur5::jacobian`, ..., and `ur5::Ur5`, which
//! implements `vjoint_kernel::Robot` so every runtime controller can drive it).
//!
//! The same build compiles four more imported arms (the PUMA 560 written as URDF, a SCARA with
//! continuous joints, an arm with a gripper and a camera on fixed joints, and a six-joint arm
//! with general rotations) and the UR5 written from its published DH table (`ur5_dh`), the test
//! data of the URDF placements.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

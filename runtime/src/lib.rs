//! # vjoint-runtime
//!
//! The controllers of vjoint, generic over any robot whose kernels the generator emitted (and
//! over the faer reference, `vjoint_sim::ReferenceRobot`), through the [`Robot`] trait of
//! `vjoint-kernel` (re-exported here with [`RobotInfo`], [`DynamicsTerms`], [`KernelError`],
//! [`TwistRow`] and [`RELATIVE_PIVOT_TOLERANCE`]).
//!
//! Every controller is an immutable configuration run against a caller-owned workspace through
//! the [`Controller`] trait, so one loop runs any of them:
//!
//! | controller | command | method |
//! |---|---|---|
//! | [`VirtualOsc`] | torque | operational space on the augmented model, virtual state and `V_0` (the paper, eqs. 6-7) |
//! | [`VirtualRrc`] | rate | resolved rate `qd = Jbar xd* + N qd_0`, weighting `M` or diagonal (eqs. 8-9) |
//! | [`PlainOsc`] | torque | Khatib 1987 on the real joints (blows up at singularities) |
//! | [`Dls`] | rate | damped least squares, fixed or adaptive damping (Nakamura & Hanafusa 1986, Wampler 1986) |
//! | [`SingularDirectionRemoval`] | rate | degenerate directions removed inside a switching region (Chiaverini 1997; Oetomo et al. 2001) |
//! | [`GravityCompensation`] | torque | `tau = g(q)` |
//! | [`VelocityToTorque`] | torque | a rate controller followed by a joint-level computed-torque velocity loop |
//!
//! The torque controllers take an optional task-space integral term ([`TaskIntegral`], off by
//! default) that removes the steady offset of model error without acting along a direction
//! the real joints have lost.
//!
//! Every gain's discrete-time bound at the control period is in [`margins`].
//!
//! `step` never allocates and never panics: non-finite inputs and failed factorisations are
//! reported in [`ControlOutput::fault`] with a safe command ([`SafeOutput`]); effort and
//! velocity limits from the spec are applied to every command, the safe one included, and
//! reported per joint.
//!
//! Baselines use the real columns/blocks of whatever robot they are given (with virtual
//! joints at zero those are the plain arm's quantities), so the augmented `Puma560` and the
//! plain `Puma560Plain` give them the same numbers and one loop runs every comparison.
//!
//! `no_std`, no features: fixed-size arrays only, [`linalg`] for the algebra, `libm` for the
//! transcendental functions. This crate holds only what runs on the robot; the simulator and
//! the faer reference behind the [`Robot`] trait (`std`, faer) live in `vjoint-sim`.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Matrix code indexes by row and column on purpose; every loop runs over const dimensions.
#![allow(clippy::needless_range_loop)]
// `!(x > t)` is the NaN-rejecting comparison, on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(test)]
extern crate std;

pub mod control;
mod dls;
mod gravity;
mod integral;
pub mod linalg;
pub mod margins;
pub mod osc;
mod plain_osc;
mod sdr;
mod velocity_loop;
mod virtual_osc;
mod virtual_rrc;

pub use control::{
    ArmState, CommandKind, ControlOutput, Controller, Fault, RateGuard, RealNullSpace, SafeOutput,
    TaskGains, TaskTarget,
};
pub use dls::{Damping, Dls, DlsConfig, DlsWorkspace};
pub use gravity::GravityCompensation;
pub use integral::{DEFAULT_LOST_SIGMA, IntegralState, TaskIntegral};
pub use margins::Margin;
pub use plain_osc::{PlainOsc, PlainOscConfig, PlainOscWorkspace};
pub use sdr::{SdrConfig, SdrWorkspace, SingularDirectionRemoval};
pub use velocity_loop::{
    DEFAULT_MAX_LEAD, JointVelocityLoop, VelocityToTorque, VelocityToTorqueWorkspace,
};
pub use virtual_osc::{
    VirtualOsc, VirtualOscConfig, VirtualOscWorkspace, VirtualState, offset_rotations,
    rotational_virtual_joints,
};
pub use virtual_rrc::{VirtualRrc, VirtualRrcConfig, VirtualRrcWorkspace, Weighting};

/// The kernel contract, from `vjoint-kernel` (re-exported so `vjoint_runtime::Robot` and
/// friends name the same items).
pub use vjoint_kernel::{
    DynamicsTerms, KernelError, OscStepInput, OscStepOutput, RELATIVE_PIVOT_TOLERANCE, Robot,
    RobotInfo, TwistRow,
};

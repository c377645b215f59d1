//! # vjoint-sim
//!
//! What runs beside a robot, never on it (`std`, faer through `vjoint-reference`): a simulator
//! of the real arm to close the loop around any `vjoint_runtime` controller, and the faer
//! reference behind the [`Robot`](vjoint_runtime::Robot) trait ([`ReferenceRobot`]), so that a
//! controller can run on the reference as well as on generated kernels.
//!
//! Kept apart from `vjoint-runtime` so that the crate a robot links holds only the `no_std`,
//! allocation-free controllers: `cargo tree -p vjoint-runtime` shows neither this crate nor
//! faer.
//!
//! - [`Simulator`]: `M(q) qdd + b(q, qd) + g(q) + F_v qd = tau`, fixed step (default 1 ms,
//!   classic RK4; semi-implicit Euler available), optional viscous friction, Gaussian sensor
//!   noise on the measured `q`, `qd` and a torque-command delay of whole steps;
//!   [`Simulator::run`] is the closed loop.
//! - Plants ([`Plant`]): [`ReferencePlant`] (the faer reference on the model without its
//!   virtual joints, the default: the controller on generated kernels and the plant come from
//!   independent code), [`RobotPlant`] (any robot's real blocks) and [`GeneratedPlant`] (a
//!   robot without virtual joints, through its generated forward dynamics: faster, not
//!   independent).
//! - Model error ([`ModelError`], [`perturb`]): a seeded perturbation of the plant's masses,
//!   inertias, centres of mass and rotor inertias, for plants that are not quite the
//!   controller's model.
//! - [`ReferenceRobot`]: a [`vjoint_model::Model`] evaluated by the faer reference, as a robot
//!   (allocates; for tests, simulation and offline tools).
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Matrix code indexes by row and column on purpose; every loop runs over const dimensions.
#![allow(clippy::needless_range_loop)]

mod model_error;
mod reference_robot;
mod simulator;

pub use model_error::{InvalidModelError, ModelError, is_physical_inertia, perturb};
pub use reference_robot::{DimensionMismatch, ReferenceRobot};
pub use simulator::{
    GeneratedPlant, Integrator, JointLimits, LimitCrossing, LimitKind, Plant, ReferencePlant,
    RobotPlant, Sample, SensorNoise, SimError, Simulator, WrongJointCount, position_error,
};

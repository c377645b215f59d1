//! # vjoint-reference
//!
//! The generic numeric reference of vjoint: forward kinematics, geometric Jacobian, mass
//! matrix, gravity and Coriolis torques, `Jdot qd` and the operational-space quantities of a
//! validated [`vjoint_model::Model`], for any number of real and virtual joints, with dynamic
//! sizes (faer). It is written the plain textbook way, independently of the symbolic
//! generator, so that the generated kernels can be checked against a different route.
//!
//! Conventions (see `docs/design.md` in the repository, section 2):
//! - Every function takes AUGMENTED vectors in chain order ([`vjoint_model::Model::chain`]),
//!   length `n + v`; build them with [`vjoint_model::Model::augment`]. Virtual joints normally
//!   sit at 0, but kinematics accept any value.
//! - Twists and Jacobian rows are `[v; w]` in the base frame.
//! - Matrices are faer [`faer::Mat<f64>`]; [`to_rows`] converts to row-major `Vec<Vec<f64>>`.
//!
//! One algorithm per module: [`kinematics`] (DH chain with virtual displacements),
//! [`jacobian`](mod@jacobian) (geometric Jacobian), [`crba`] (Featherstone's composite-rigid-body mass matrix),
//! [`rnea`] (recursive Newton-Euler: inverse dynamics, `g`, `b`), [`jdot`] (`Jdot qd`),
//! [`operational`] (Khatib's `Lambda`, `Jbar`, `N`, weighted inverse), [`evaluate`](mod@evaluate) (all of it).
//!
//! ```
//! let checked = vjoint_model::load(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../generated/robots/planar2.toml"
//! ))
//! .unwrap();
//! let model = &checked.model;
//! let q = model.augment(&[0.3, 0.0], 0.0); // straight arm: the real joints are singular
//! let j = vjoint_reference::task_jacobian(model, &q);
//! assert_eq!((j.nrows(), j.ncols()), (2, 3));
//! assert!(vjoint_reference::lambda(model, &q).is_ok()); // the virtual joint restores the rank
//! let plain = model.without_virtual_joints();
//! assert!(vjoint_reference::lambda(&plain, &[0.3, 0.0]).is_err());
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod convert;
pub mod crba;
pub mod evaluate;
pub mod jacobian;
pub mod jdot;
pub mod kinematics;
mod math;
pub mod operational;
pub mod rnea;
mod spatial;

pub use convert::{column, from_rows, to_rows, to_vec};
pub use crba::mass_matrix;
pub use evaluate::{Evaluation, evaluate};
pub use jacobian::{jacobian, link_jacobian, select_task_rows, task_jacobian};
pub use jdot::{jdot_qdot, jdot_qdot_full};
pub use kinematics::{
    JointAxis, Kinematics, Transform, chain_index_of_real, control_chain_len, dh_transform,
    forward_kinematics, joint_transform, link_coms, pose, urdf_transform, virtual_transform,
};
pub use operational::{
    InverseError, OperationalSpace, lambda, lambda_from, nullspace_projector, operational_space,
    operational_space_from, spd_inverse, weighted_inverse, weighted_inverse_diag,
};
pub use rnea::{bias_torques, gravity_torques, inverse_dynamics, rnea_with_gravity};

/// Potential energy `V(q) = -sum_i m_i gravity . c_i(q)` of the links in `model.gravity`
/// (J), with `c_i` the centre of mass of link `i` in the base frame; `q`: length `n + v`.
/// Its gradient is [`gravity_torques`].
pub fn potential_energy(model: &vjoint_model::Model, q: &[f64]) -> f64 {
    let kin = forward_kinematics(model, q);
    let coms = link_coms(model, &kin);
    model
        .joints
        .iter()
        .zip(coms)
        .map(|(j, c)| {
            -j.link.mass
                * (model.gravity[0] * c[0] + model.gravity[1] * c[1] + model.gravity[2] * c[2])
        })
        .sum()
}

/// Kinetic energy `T = 1/2 qd^T M(q) qd` (J); `q`, `qd`: length `n + v`.
pub fn kinetic_energy(model: &vjoint_model::Model, q: &[f64], qd: &[f64]) -> f64 {
    let m = mass_matrix(model, q);
    let n = model.dof();
    let mut t = 0.0;
    for i in 0..n {
        for j in 0..n {
            t += qd[i] * m[(i, j)] * qd[j];
        }
    }
    0.5 * t
}

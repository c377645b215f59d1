//! # vjoint-mjcf
//!
//! Writes the REAL arm of a validated [`vjoint_model::Model`] (its virtual joints left out) as
//! a MuJoCo model (MJCF XML), so that MuJoCo can serve as a plant written by someone else:
//!
//! - one body per real joint, nested in chain order, placed at its link frame with the joint
//!   at zero (`pos`, `quat`) and carrying one `hinge` or `slide` joint whose `axis` and `pos`
//!   reproduce the spec's motion (see [`body_placement`]);
//! - joint `range` only where the spec has position limits (`limited="false"` otherwise), the
//!   rotor inertia as `armature` (MuJoCo adds it to the diagonal of M, as vjoint does), no
//!   damping, friction or stiffness;
//! - the link's inertial as `<inertial>`: mass, centre of mass and the full inertia tensor
//!   about the centre of mass in the body (link) frame (`fullinertia`), with
//!   `inertiafromgeom="false"` so the geometry adds no mass; a tensor MuJoCo would refuse
//!   (a zero or triangle-breaking principal moment) is completed where that cannot change the
//!   dynamics, an error otherwise (see `inertia.rs`);
//! - one `motor` per joint (gear 1), its effort limit as `ctrlrange` and `forcerange`;
//! - the model's gravity, timestep 0.001 s, MuJoCo's default semi-implicit Euler integrator;
//! - a site `control_point` at the control point (offset and roll-pitch-yaw), whose
//!   `mj_jacSite` is vjoint's full 6-row Jacobian (`[v; w]`, world frame);
//! - capsules between consecutive joint origins (and from the last joint to the control point)
//!   for the picture only: `contype="0" conaffinity="0"`, no contacts.
//!
//! ```
//! let src = r#"
//! name = "one"
//! dh = "standard"
//! [[joints]]
//! name = "q1"
//! kind = "revolute"
//! a = 1.0
//! limits = { effort = 10.0 }
//! [joints.link]
//! mass = 1.0
//! com = [-0.5, 0.0, 0.0]
//! inertia = { xx = 0.001, yy = 0.08, zz = 0.08 }
//! [control_point]
//! frame = "q1"
//! [task]
//! rows = ["x", "y"]
//! "#;
//! let model = vjoint_model::from_toml_str(src, "one.toml").unwrap().model;
//! let xml = vjoint_mjcf::export(&model).unwrap();
//! assert!(xml.contains(r#"<joint name="q1" type="hinge""#));
//! assert!(xml.contains(r#"ctrlrange="-10 10""#));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod inertia;
mod placement;
mod xml;

pub use placement::{BodyPlacement, body_placement, quaternion};
pub use xml::{ExportError, export};

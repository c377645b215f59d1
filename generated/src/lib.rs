//! # vjoint-generated
//!
//! The kernels of the robots vjoint ships, generated at build time from `robots/*.toml` by
//! `vjoint-codegen` (see `build.rs`): one module per spec, each with `pose`, `jacobian`,
//! `mass_matrix`, `gravity`, `bias`, `jdot_qdot`, `operational_space_inertia`,
//! `inverse_dynamics`, `mass_matrix_inverse` and `forward_dynamics`, the dimensions
//! as constants, and a unit type implementing [`vjoint_kernel::Robot`] (the trait the
//! controllers of `vjoint-runtime` drive). The robots of [`BATCH_ROBOTS`] also have the batch
//! kernels: `<kernel>_lanes` over `vjoint_kernel::lanes::LANES` states at once and
//! `<kernel>_batch` over a slice of states, for M, g, the inverse dynamics, `M^-1`, the forward
//! dynamics and Lambda, each state bit for bit the one-state kernel's result.
//!
//! - [`puma560`]: the PUMA 560 with the paper's virtual joints (10-joint mechanism);
//! - [`puma560_plain`]: the same arm without virtual joints;
//! - [`planar2`]: the paper's two-link planar arm with one virtual prismatic joint;
//! - [`ur5e`]: the Universal Robots UR5e (UR's published DH table and masses, inertia tensors
//!   from UR's ROS 2 description) with the virtual layout `vjoint suggest` proposes;
//! - [`ur5e_plain`]: the same arm without virtual joints;
//! - [`panda`]: the Franka Emika Panda (7 joints, Franka's modified DH table, the inertial
//!   parameters identified by Gaz et al. 2019) with the virtual layout `vjoint suggest`
//!   proposes;
//! - [`panda_plain`]: the same arm without virtual joints.
//!
//! Every number of these specs cites its source in the spec's comments; the sources are listed
//! in `robots/SOURCES.md`.
//!
//! `no_std`, allocation-free, panic-free.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));
include!("batch_robots.rs");

/// The shipped specs these kernels were generated from, as `(path in the repository, TOML
/// text)`, for programs that show or rerun them (the `vjoint` CLI's shipped scenarios).
pub const SPECS: [(&str, &str); 7] = [
    (
        "generated/robots/puma560.toml",
        include_str!("../robots/puma560.toml"),
    ),
    (
        "generated/robots/puma560_plain.toml",
        include_str!("../robots/puma560_plain.toml"),
    ),
    (
        "generated/robots/planar2.toml",
        include_str!("../robots/planar2.toml"),
    ),
    (
        "generated/robots/ur5e.toml",
        include_str!("../robots/ur5e.toml"),
    ),
    (
        "generated/robots/ur5e_plain.toml",
        include_str!("../robots/ur5e_plain.toml"),
    ),
    (
        "generated/robots/panda.toml",
        include_str!("../robots/panda.toml"),
    ),
    (
        "generated/robots/panda_plain.toml",
        include_str!("../robots/panda_plain.toml"),
    ),
];

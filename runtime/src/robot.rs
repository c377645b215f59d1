//! The interface between generated kernels and the controllers.

use core::fmt;

/// Why a kernel could not produce a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelError {
    /// An input was NaN or infinite.
    NonFiniteInput,
    /// Pivot `index` of the mass matrix was not positive (chain order).
    NotPositiveDefinite {
        /// Pivot index.
        index: usize,
    },
    /// `J M^-1 J^T` lost rank: pivot `row` (task-row order) was numerically zero.
    RankDeficient {
        /// Pivot index.
        row: usize,
    },
}

impl fmt::Display for KernelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KernelError::NonFiniteInput => f.write_str("an input is NaN or infinite"),
            KernelError::NotPositiveDefinite { index } => {
                write!(
                    f,
                    "the mass matrix is not positive definite (pivot {index})"
                )
            }
            KernelError::RankDeficient { row } => write!(
                f,
                "J M^-1 J^T is singular (pivot {row}): the task Jacobian lost rank"
            ),
        }
    }
}

/// Static description of a robot: names, roles, null-space gains, limits.
///
/// `N`: real joints, `D`: augmented chain (`N` + virtual), `M`: task rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotInfo<const N: usize, const D: usize, const M: usize> {
    /// Robot name.
    pub name: &'static str,
    /// Joint names, chain order.
    pub joint_names: [&'static str; D],
    /// Whether each chain joint is virtual.
    pub is_virtual: [bool; D],
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Task rows (`x y z rx ry rz` subset), task order.
    pub task_rows: [&'static str; M],
    /// Gravity in the base frame (m/s^2).
    pub gravity: [f64; 3],
    /// Null-space stiffness `k_i` by chain index (0 for real joints).
    pub virtual_stiffness: [f64; D],
    /// Virtual-state damping by chain index (0 for real joints).
    pub virtual_damping: [f64; D],
    /// Velocity limit per real joint (infinite: none).
    pub velocity_limit: [f64; N],
    /// Effort limit per real joint (infinite: none).
    pub effort_limit: [f64; N],
    /// Lower position limit per real joint (-infinite: none).
    pub position_lower: [f64; N],
    /// Upper position limit per real joint (+infinite: none).
    pub position_upper: [f64; N],
}

/// The kernels a controller needs, at real joint positions `q` (virtual joints at 0).
///
/// `N`: real joints, `D`: augmented chain size, `M`: task rows. Matrices are row-major arrays.
/// Implementations must not allocate or panic.
pub trait Robot<const N: usize, const D: usize, const M: usize> {
    /// Names, roles, gains and limits.
    fn info(&self) -> &RobotInfo<N, D, M>;
    /// Control-point pose, 4 x 4 homogeneous, base frame.
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4];
    /// Task Jacobian (`M x D`), rows `[v; w]` restricted to the task rows, base frame.
    fn jacobian(&self, q: &[f64; N]) -> [[f64; D]; M];
    /// Augmented mass matrix (`D x D`).
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; D]; D];
    /// Gravity torques (`D`): the torques that hold the arm still.
    fn gravity(&self, q: &[f64; N]) -> [f64; D];
    /// Coriolis/centrifugal torques `b(q, qd)` (`D`); `qd` augmented, chain order.
    fn bias(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; D];
    /// `Jdot qd` on the task rows (`M`).
    fn jdot_qdot(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; M];
    /// `Lambda = (J M^-1 J^T)^-1` (`M x M`).
    fn operational_space_inertia(&self, q: &[f64; N]) -> Result<[[f64; M]; M], KernelError>;

    /// Pose, Jacobian, M, g, b and `Jdot qd` at one state. The default calls the six kernels;
    /// generated robots override it with one fused kernel that computes the forward kinematics
    /// and the joint sines once for all of them.
    fn dynamics_terms(&self, q: &[f64; N], qd: &[f64; D]) -> DynamicsTerms<N, D, M> {
        DynamicsTerms {
            pose: self.pose(q),
            jacobian: self.jacobian(q),
            mass: self.mass_matrix(q),
            gravity: self.gravity(q),
            bias: self.bias(q, qd),
            jdot_qdot: self.jdot_qdot(q, qd),
        }
    }
}

/// Everything a torque controller reads at one state, in one call.
///
/// `N`: real joints, `D`: augmented chain size, `M`: task rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicsTerms<const N: usize, const D: usize, const M: usize> {
    /// Control-point pose, 4 x 4 homogeneous, base frame.
    pub pose: [[f64; 4]; 4],
    /// Task Jacobian (`M x D`).
    pub jacobian: [[f64; D]; M],
    /// Augmented mass matrix (`D x D`).
    pub mass: [[f64; D]; D],
    /// Gravity torques (`D`).
    pub gravity: [f64; D],
    /// Coriolis/centrifugal torques (`D`).
    pub bias: [f64; D],
    /// `Jdot qd` (`M`).
    pub jdot_qdot: [f64; M],
}

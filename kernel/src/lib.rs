//! # vjoint-kernel
//!
//! The contract between the kernels `vjoint-codegen` generates for a robot and the code that
//! uses them (the controllers of `vjoint-runtime`, a user's own loop): the [`Robot`] trait,
//! the robot's static description [`RobotInfo`], the fused result [`DynamicsTerms`], the one
//! error type [`KernelError`], the twist rows a task controls ([`TwistRow`]) and the pivot
//! tolerance every factorisation in the project shares ([`RELATIVE_PIVOT_TOLERANCE`]), and a
//! tiny fixed-size [`Ldlt`] behind the trait's default `M^-1` and forward dynamics, the
//! inputs and outputs of the generated control step ([`OscStepInput`], [`OscStepOutput`]) and
//! the orientation error both the step and the runtime compute ([`rotation`]).
//!
//! A generated robot crate depends on this crate and `libm` only; it needs `vjoint-runtime`
//! only to run one of its controllers. `no_std`; `libm` and (on x86_64) `cpufeatures` its
//! dependencies; `unsafe` for two things only, both behind the CPU's own answer ([`dispatch`]): the
//! call of a kernel's AVX2 build, and the AVX2 intrinsics of that build's sines and cosines.
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

use core::fmt;

pub mod dispatch;
pub mod lanes;
pub mod ldlt;
pub mod osc;
pub mod rotation;
pub mod trig;
pub use ldlt::Ldlt;
pub use osc::{OscStepInput, OscStepOutput, finite_residue};
pub use trig::{sincos, sincos_all, sincos_lanes};

/// Relative pivot tolerance of every `L D L^T` / Cholesky factorisation in vjoint (generated
/// Lambda kernel, runtime solves, faer reference): a pivot at or below this fraction of the
/// largest diagonal entry of the factored matrix counts as zero (the matrix is not positive
/// definite, or the task Jacobian lost rank).
pub const RELATIVE_PIVOT_TOLERANCE: f64 = 1e-10;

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

impl core::error::Error for KernelError {}

/// One row of the 6-D twist `[v; w]` (base frame): a row a task can control.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TwistRow {
    /// Linear velocity along base x.
    X,
    /// Linear velocity along base y.
    Y,
    /// Linear velocity along base z.
    Z,
    /// Angular velocity about base x.
    Rx,
    /// Angular velocity about base y.
    Ry,
    /// Angular velocity about base z.
    Rz,
}

impl TwistRow {
    /// All six rows in twist order (`ALL[i].index() == i`).
    pub const ALL: [TwistRow; 6] = [
        TwistRow::X,
        TwistRow::Y,
        TwistRow::Z,
        TwistRow::Rx,
        TwistRow::Ry,
        TwistRow::Rz,
    ];

    /// Index of this row in the 6-D twist `[v; w]` (0..6).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The row at twist index `i`, if `i < 6`.
    pub const fn from_index(i: usize) -> Option<TwistRow> {
        if i < 6 { Some(TwistRow::ALL[i]) } else { None }
    }

    /// The spec keyword: `x y z rx ry rz`.
    pub const fn name(self) -> &'static str {
        match self {
            TwistRow::X => "x",
            TwistRow::Y => "y",
            TwistRow::Z => "z",
            TwistRow::Rx => "rx",
            TwistRow::Ry => "ry",
            TwistRow::Rz => "rz",
        }
    }

    /// The row a spec keyword names (`"ry"` gives [`TwistRow::Ry`]), the inverse of
    /// [`TwistRow::name`]; `None` for anything else (exact, case-sensitive).
    pub fn from_name(name: &str) -> Option<TwistRow> {
        match name {
            "x" => Some(TwistRow::X),
            "y" => Some(TwistRow::Y),
            "z" => Some(TwistRow::Z),
            "rx" => Some(TwistRow::Rx),
            "ry" => Some(TwistRow::Ry),
            "rz" => Some(TwistRow::Rz),
            _ => None,
        }
    }
}

impl fmt::Display for TwistRow {
    /// The spec keyword (`x`, `ry`, ...).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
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
    /// The twist row of each task row, task order.
    pub task_rows: [TwistRow; M],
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
    ///
    /// # Errors
    /// [`KernelError`]: a non-finite `q`, a mass matrix that is not positive definite, or a
    /// task Jacobian that lost rank (pivots judged by [`RELATIVE_PIVOT_TOLERANCE`]).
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

    /// Inverse dynamics `tau = M(q) qdd + b(q, qd) + g(q)` (`D`); `qd`, `qdd` augmented,
    /// chain order. The default evaluates three kernels; generated robots override it with one
    /// Newton-Euler pass.
    fn inverse_dynamics(&self, q: &[f64; N], qd: &[f64; D], qdd: &[f64; D]) -> [f64; D] {
        let m = self.mass_matrix(q);
        let b = self.bias(q, qd);
        let g = self.gravity(q);
        let mut tau = [0.0; D];
        for (i, t) in tau.iter_mut().enumerate() {
            let mut s = b[i] + g[i];
            for (mij, a) in m[i].iter().zip(qdd) {
                s += mij * a;
            }
            *t = s;
        }
        tau
    }

    /// Inverse mass matrix `M(q)^-1` (`D x D`). The default factors [`Robot::mass_matrix`]
    /// with [`Ldlt`]; generated robots override it with an unrolled `L D L^T`.
    ///
    /// # Errors
    /// [`KernelError::NonFiniteInput`] for a non-finite `q`;
    /// [`KernelError::NotPositiveDefinite`] for a pivot of M at or below
    /// [`RELATIVE_PIVOT_TOLERANCE`] times the largest.
    fn mass_matrix_inverse(&self, q: &[f64; N]) -> Result<[[f64; D]; D], KernelError> {
        if !q.iter().all(|x| x.is_finite()) {
            return Err(KernelError::NonFiniteInput);
        }
        Ok(Ldlt::factor(&self.mass_matrix(q))?.inverse())
    }

    /// Forward dynamics `qdd = M(q)^-1 (tau - b(q, qd) - g(q))` (`D`); `qd`, `tau`
    /// augmented, chain order. The default solves with [`Ldlt`] on three kernels; generated
    /// robots override it with one unrolled kernel.
    ///
    /// # Errors
    /// As [`Robot::mass_matrix_inverse`], and `NonFiniteInput` for a non-finite `qd` or `tau`.
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; D],
        tau: &[f64; D],
    ) -> Result<[f64; D], KernelError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(q) && finite(qd) && finite(tau)) {
            return Err(KernelError::NonFiniteInput);
        }
        let f = Ldlt::factor(&self.mass_matrix(q))?;
        let b = self.bias(q, qd);
        let g = self.gravity(q);
        let mut rhs = [0.0; D];
        for (i, r) in rhs.iter_mut().enumerate() {
            *r = tau[i] - b[i] - g[i];
        }
        Ok(f.solve(&rhs))
    }

    /// The core of one virtual-joint operational-space step (`vjoint_runtime::VirtualOsc`,
    /// full compensation) in one generated function: see [`osc`] for what it computes. `None`
    /// (the default): the robot has no generated step, or its step does not cover this input
    /// (a `rotation_only` flag on a joint other than a revolute virtual one), and the
    /// controller runs its own algebra on the kernels above. Generated robots with virtual
    /// joints override it.
    ///
    /// # Errors
    /// (Inside the `Some`) `NonFiniteInput` for a non-finite `q`, `qd`, `q_virtual` or target
    /// entry; `NotPositiveDefinite { index }` and `RankDeficient { row }` for the first
    /// pivot of `M`, `J M^-1 J^T` that is NaN, not positive or at or below `pivot_tolerance`
    /// times the largest diagonal entry of its matrix (the runtime's test).
    fn virtual_osc_step(
        &self,
        input: &OscStepInput<N, D, M>,
    ) -> Option<Result<OscStepOutput<D, M>, KernelError>> {
        let _ = input;
        None
    }

    /// The core of one plain operational-space step on the real joints
    /// (`vjoint_runtime::PlainOsc`, full compensation): the law of [`osc`] with the real
    /// columns of J, the real block of M and the real rows of g, `b(q, [qd; 0])` and
    /// `Jdot qd`. `None` (the default): no generated step. Every generated robot overrides it.
    ///
    /// # Errors
    /// As [`Robot::virtual_osc_step`].
    fn plain_osc_step(
        &self,
        input: &OscStepInput<N, N, M>,
    ) -> Option<Result<OscStepOutput<N, M>, KernelError>> {
        let _ = input;
        None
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

#[cfg(test)]
mod tests {
    use super::TwistRow;

    #[test]
    fn twist_rows_round_trip_through_their_index() {
        for (i, r) in TwistRow::ALL.into_iter().enumerate() {
            assert_eq!(r.index(), i);
            assert_eq!(TwistRow::from_index(i), Some(r));
        }
        assert_eq!(TwistRow::from_index(6), None);
        let names: [&str; 6] = TwistRow::ALL.map(TwistRow::name);
        assert_eq!(names, ["x", "y", "z", "rx", "ry", "rz"]);
    }

    #[test]
    fn twist_rows_round_trip_through_their_name() {
        for r in TwistRow::ALL {
            assert_eq!(TwistRow::from_name(r.name()), Some(r));
        }
        for bad in ["", "w", "X", "Rx", "rx ", "xy"] {
            assert_eq!(TwistRow::from_name(bad), None, "{bad:?}");
        }
    }
}

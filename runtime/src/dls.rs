//! Baseline: damped least-squares resolved-rate control on the real joints (Nakamura &
//! Hanafusa 1986; Wampler 1986).
//!
//! `qd = J_r^T (J_r J_r^T + lambda^2 I)^-1 xd*` (`N`), `xd* = xd_d + K e` (`M`), `J_r` the real
//! columns (`M x N`) of the robot's Jacobian. The damping is
//! - [`Damping::Fixed`]: a constant `lambda` (`lambda = 0`: the plain pseudo-inverse / inverse,
//!   which blows up at singularities like `1/sigma` and faults at an exact one);
//! - [`Damping::Adaptive`]: `lambda^2 = lambda_max^2 (1 - (sigma_min / epsilon)^2)` when the
//!   smallest singular value `sigma_min < epsilon`, else 0 (Nakamura & Hanafusa's schedule,
//!   in the form of Maciejewski & Klein 1988): exact away from singularities, damped as
//!   `sigma_min` falls. `sigma_min` from the Jacobi eigenvalues of `J_r J_r^T`.
//!
//! The price of damping: a task error of order `lambda^2 / sigma` along the weak direction,
//! everywhere (fixed) or inside the `epsilon` region (adaptive).

use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, SafeOutput, TaskGains,
    TaskTarget,
};
use crate::linalg::{self, Ldlt};
use crate::{KernelError, RELATIVE_PIVOT_TOLERANCE, Robot};

/// The damping schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    /// Constant `lambda` (same units as the Jacobian's singular values).
    Fixed(f64),
    /// `lambda^2 = lambda_max^2 (1 - (sigma_min/epsilon)^2)` inside `sigma_min < epsilon`.
    Adaptive {
        /// Damping at `sigma_min = 0`.
        lambda_max: f64,
        /// Size of the damped region.
        epsilon: f64,
    },
}

impl Damping {
    /// `lambda^2` at smallest singular value `sigma_min`.
    pub fn lambda_squared(&self, sigma_min: f64) -> f64 {
        match *self {
            Damping::Fixed(l) => l * l,
            Damping::Adaptive {
                lambda_max,
                epsilon,
            } => {
                if sigma_min < epsilon {
                    let r = sigma_min / epsilon;
                    lambda_max * lambda_max * (1.0 - r * r)
                } else {
                    0.0
                }
            }
        }
    }
}

/// Immutable configuration of [`Dls`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsConfig<const N: usize, const M: usize> {
    /// Task gains: `kp` is the closed-loop rate `K` (1/s).
    pub gains: TaskGains<M>,
    /// Damping schedule.
    pub damping: Damping,
    /// Velocity limit per real joint.
    pub velocity_limit: [f64; N],
    /// Output on a fault.
    pub safe: SafeOutput,
    /// Relative pivot tolerance of the `J J^T + lambda^2 I` solve.
    pub pivot_tolerance: f64,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
}

impl<const N: usize, const M: usize> DlsConfig<N, M> {
    /// Rate gain `k` (1/s), the given damping, limits from the spec.
    pub fn new<const D: usize, R: Robot<N, D, M>>(robot: &R, k: f64, damping: Damping) -> Self {
        let info = robot.info();
        DlsConfig {
            gains: TaskGains::uniform(info, k, 0.0),
            damping,
            velocity_limit: info.velocity_limit,
            safe: SafeOutput::Zero,
            pivot_tolerance: RELATIVE_PIVOT_TOLERANCE,
            real_index: info.real_index,
        }
    }
}

/// Diagnostics of the last [`Dls`] step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DlsWorkspace {
    /// Smallest singular value of `J_r` (computed for the adaptive schedule only; NaN otherwise).
    pub sigma_min: f64,
    /// The `lambda^2` used.
    pub lambda_squared: f64,
}

/// Damped least-squares resolved-rate control; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dls<const N: usize, const M: usize> {
    /// The configuration.
    pub config: DlsConfig<N, M>,
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M> for Dls<N, M> {
    type Workspace = DlsWorkspace;

    fn workspace(&self) -> Self::Workspace {
        DlsWorkspace {
            sigma_min: f64::NAN,
            lambda_squared: 0.0,
        }
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Velocity
    }

    fn step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut Self::Workspace,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N> {
        let c = &self.config;
        let kind = CommandKind::Velocity;
        if !control::inputs_finite(state, target) {
            return control::faulted(robot, kind, c.safe, &state.q, Fault::NonFiniteInput);
        }
        let q = &state.q;
        let j = control::real_columns(&c.real_index, &robot.jacobian(q));
        let mut a = linalg::mat_mat_t(&j);
        let sigma_min = match c.damping {
            Damping::Fixed(_) => f64::NAN,
            Damping::Adaptive { .. } => linalg::smallest_singular_value(&j),
        };
        let l2 = c.damping.lambda_squared(sigma_min);
        for (i, row) in a.iter_mut().enumerate() {
            if let Some(x) = row.get_mut(i) {
                *x += l2;
            }
        }
        ws.sigma_min = sigma_min;
        ws.lambda_squared = l2;
        let f = match Ldlt::factor(&a, c.pivot_tolerance) {
            Ok(f) => f,
            Err(e) => {
                let e = KernelError::RankDeficient { row: e.index };
                return control::faulted(robot, kind, c.safe, q, Fault::Kernel(e));
            }
        };
        let error = c.gains.pose_error(&robot.pose(q), target);
        let vel = c.gains.select(&target.velocity);
        let mut xd_star = [0.0; M];
        for i in 0..M {
            xd_star[i] = vel[i] + c.gains.kp[i] * error[i];
        }
        let y = f.solve(&xd_star);
        let raw = linalg::mat_t_vec(&j, &y);
        control::finish(robot, kind, c.safe, q, raw, &c.velocity_limit)
    }
}

//! Baseline: singular-direction removal with a switching region (Chiaverini & Egeland 1990;
//! Chiaverini 1997; Oetomo, Ang & Lim 2001): the family the virtual-joint paper argues against.
//!
//! With `J_r J_r^T = U diag(sigma_i^2) U^T` (`M x M`, cyclic Jacobi) and `xd* = xd_d + K e`:
//! - outside the singular region (every `sigma_i >= sigma_switch`): the exact inverse,
//!   `qd = J_r^T (J_r J_r^T)^-1 xd* = sum_i J_r^T u_i (u_i^T xd*) / sigma_i^2`;
//! - inside it: the same sum with the degenerate directions (`sigma_i < sigma_switch`)
//!   removed from the task: no motion is commanded along them.
//!
//! Bounded (`|qd| <= |xd*| / sigma_switch`), but the command jumps by up to
//! `|u^T xd*| / sigma_switch` when a singular value crosses `sigma_switch`: the discontinuity
//! of region-switching schemes. The workspace counts the switches.

use crate::Robot;
use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, SafeOutput, TaskGains,
    TaskTarget,
};
use crate::linalg;

/// Immutable configuration of [`SingularDirectionRemoval`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdrConfig<const N: usize, const M: usize> {
    /// Task gains: `kp` is the closed-loop rate `K` (1/s).
    pub gains: TaskGains<M>,
    /// Singular values below this are removed.
    pub sigma_switch: f64,
    /// Velocity limit per real joint.
    pub velocity_limit: [f64; N],
    /// Output on a fault.
    pub safe: SafeOutput,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
}

impl<const N: usize, const M: usize> SdrConfig<N, M> {
    /// Rate gain `k` (1/s), threshold `sigma_switch`, limits from the spec.
    pub fn new<const D: usize, R: Robot<N, D, M>>(robot: &R, k: f64, sigma_switch: f64) -> Self {
        let info = robot.info();
        SdrConfig {
            gains: TaskGains::uniform(info, k, 0.0),
            sigma_switch,
            velocity_limit: info.velocity_limit,
            safe: SafeOutput::Zero,
            real_index: info.real_index,
        }
    }
}

/// State of [`SingularDirectionRemoval`]: region and switch count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SdrWorkspace {
    /// Whether the last step was inside the singular region.
    pub in_region: bool,
    /// Number of directions removed at the last step.
    pub removed: usize,
    /// How many times the region was entered or left.
    pub switches: u32,
}

/// Singular-direction removal; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularDirectionRemoval<const N: usize, const M: usize> {
    /// The configuration.
    pub config: SdrConfig<N, M>,
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M>
    for SingularDirectionRemoval<N, M>
{
    type Workspace = SdrWorkspace;

    fn workspace(&self) -> Self::Workspace {
        SdrWorkspace::default()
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
        let (sigma, u) = linalg::singular_values(&j);
        let error = c.gains.pose_error(&robot.pose(q), target);
        let vel = c.gains.select(&target.velocity);
        let mut xd_star = [0.0; M];
        for i in 0..M {
            xd_star[i] = vel[i] + c.gains.kp[i] * error[i];
        }
        // y = sum over kept directions of u_k (u_k^T xd*) / sigma_k^2; qd = J^T y.
        let mut y = [0.0; M];
        let mut removed = 0;
        for (k, &s) in sigma.iter().enumerate() {
            if !(s >= c.sigma_switch && s > 0.0) {
                removed += 1;
                continue;
            }
            let mut proj = 0.0;
            for i in 0..M {
                proj += u[i][k] * xd_star[i];
            }
            let w = proj / (s * s);
            for i in 0..M {
                y[i] += u[i][k] * w;
            }
        }
        let in_region = removed > 0;
        if in_region != ws.in_region {
            ws.switches = ws.switches.saturating_add(1);
        }
        ws.in_region = in_region;
        ws.removed = removed;
        let raw = linalg::mat_t_vec(&j, &y);
        control::finish(robot, kind, c.safe, q, raw, &c.velocity_limit)
    }
}

//! Operational-space torque control with virtual joints (Oetomo, Ang & Lim; the paper's
//! eqs. 6-7), on the augmented model.
//!
//! Per step, with `D` augmented joints (chain order), `N` real, `M` task rows:
//! 1. `J` (`M x D`), `M(q)` (`D x D`), `g`, `b(q, qd)`, `Jdot qd` from the robot at the real `q`
//!    (virtual joints at 0 in the kinematics), with `qd = [qd_real; qd_v]` (the virtual state);
//! 2. the task error `e = [p_d - p; log(R_d R^T)] - J q_v` and velocity `xd = J qd`: the
//!    virtual displacement counts as task motion (first order; `virtual_feedback`), so that
//!    at a singularity the unreachable part of the error is absorbed by a BOUNDED virtual
//!    displacement instead of being integrated without end;
//! 3. `Gamma = J^T F + N^T Gamma_0` by Khatib's law ([`crate::osc`] docs), with
//!    `Gamma_0 = -grad V_0 - c qd_v = -k_i q_v,i - c_i qd_v,i` on virtual rows (`V_0` of the
//!    paper, eq. 2; `k_i`, `c_i` from the spec) plus the optional real-joint posture and
//!    joint-limit terms ([`RealNullSpace`]);
//! 4. the virtual state integrates the virtual rows of the augmented model's own response,
//!    `qdd = M^-1 (Gamma - b - g)`, by semi-implicit Euler at the controller period `dt`;
//! 5. the real rows of `Gamma` go to the motors, clipped to the effort limits.
//!
//! References: Khatib 1987 (operational space, unified motion/force); Chang & Khatib 1995
//! (dynamically consistent inverse `Jbar = M^-1 J^T Lambda`); Oetomo, Ang & Lim (virtual joints).

use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, RealNullSpace, SafeOutput,
    TaskGains, TaskTarget,
};
use crate::integral::{IntegralState, TaskIntegral};
use crate::linalg;
use crate::osc::{OscTerms, force_rows, osc_torque, rows_match};
use crate::{KernelError, OscStepInput, RELATIVE_PIVOT_TOLERANCE, Robot};

/// Position and velocity of the virtual joints, by chain index (real entries stay 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualState<const D: usize> {
    /// Virtual positions `q_v` (m or rad).
    pub q: [f64; D],
    /// Virtual velocities `qd_v`.
    pub qd: [f64; D],
}

impl<const D: usize> Default for VirtualState<D> {
    fn default() -> Self {
        VirtualState {
            q: [0.0; D],
            qd: [0.0; D],
        }
    }
}

impl<const D: usize> VirtualState<D> {
    /// Largest `|q_v|`.
    pub fn max_abs_q(&self) -> f64 {
        linalg::max_abs(&self.q)
    }
}

/// Immutable configuration of [`VirtualOsc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualOscConfig<const N: usize, const D: usize, const M: usize> {
    /// Task gains and motion/force selection.
    pub gains: TaskGains<M>,
    /// Controller period (s).
    pub dt: f64,
    /// `k_i` of `V_0` by chain index (spec defaults).
    pub virtual_stiffness: [f64; D],
    /// Virtual damping `c_i` by chain index (spec defaults).
    pub virtual_damping: [f64; D],
    /// Whether the task error includes the virtual displacement `J q_v` (see module docs).
    pub virtual_feedback: bool,
    /// Real-joint null-space terms.
    pub real_null: RealNullSpace<N>,
    /// Effort limit per real joint (spec).
    pub effort_limit: [f64; N],
    /// The spec's velocity limits, applied as braking (see [`control::RateGuard`]).
    pub rate_guard: control::RateGuard<N>,
    /// Compensate `b + g` in joint space, null space included (default); `false`: the
    /// literal `F = Lambda f* + mu + p` (see [`crate::osc`]).
    pub full_compensation: bool,
    /// Output on a fault.
    pub safe: SafeOutput,
    /// Relative pivot tolerance of the factorisations.
    pub pivot_tolerance: f64,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Whether each chain joint is virtual.
    pub is_virtual: [bool; D],
    /// Optional task-space integral term, projected off the real arm's lost directions
    /// ([`TaskIntegral`]; off by default).
    pub integral: TaskIntegral<M>,
}

impl<const N: usize, const D: usize, const M: usize> VirtualOscConfig<N, D, M> {
    /// Uniform gains `kp` (1/s^2), `kv` (1/s) on all rows; everything else from the spec.
    pub fn new<R: Robot<N, D, M>>(robot: &R, kp: f64, kv: f64, dt: f64) -> Self {
        let info = robot.info();
        VirtualOscConfig {
            gains: TaskGains::uniform(info, kp, kv),
            dt,
            virtual_stiffness: info.virtual_stiffness,
            virtual_damping: info.virtual_damping,
            virtual_feedback: true,
            real_null: RealNullSpace::off(info),
            effort_limit: info.effort_limit,
            rate_guard: control::RateGuard::from_limits(info.velocity_limit),
            full_compensation: true,
            safe: SafeOutput::GravityCompensation,
            pivot_tolerance: RELATIVE_PIVOT_TOLERANCE,
            real_index: info.real_index,
            is_virtual: info.is_virtual,
            integral: TaskIntegral::off(),
        }
    }
}

/// Caller-owned state of [`VirtualOsc`]: the virtual state and the last step's diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualOscWorkspace<const D: usize, const M: usize> {
    /// The integrated virtual joint state.
    pub virtual_state: VirtualState<D>,
    /// Last augmented torque `Gamma` (`D`, virtual rows included).
    pub gamma: [f64; D],
    /// Last task error (task rows).
    pub error: [f64; M],
    /// Last `Lambda`.
    pub lambda: [[f64; M]; M],
    /// State of the integral term (untouched while it is off).
    pub integral: IntegralState<M>,
}

/// Operational-space control with virtual joints; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualOsc<const N: usize, const D: usize, const M: usize> {
    /// The configuration.
    pub config: VirtualOscConfig<N, D, M>,
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M> for VirtualOsc<N, D, M> {
    type Workspace = VirtualOscWorkspace<D, M>;

    fn workspace(&self) -> Self::Workspace {
        VirtualOscWorkspace {
            virtual_state: VirtualState::default(),
            gamma: [0.0; D],
            error: [0.0; M],
            lambda: [[0.0; M]; M],
            integral: IntegralState::default(),
        }
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Torque
    }

    /// [`VirtualOsc::core_step`] behind the integral term, which adds its task acceleration
    /// to the target first (nothing when it is off).
    fn step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut Self::Workspace,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N> {
        let c = &self.config;
        let parts = (&c.real_index, &c.gains);
        let core = |ws: &mut _, t: &_| self.core_step(robot, ws, state, t);
        let qv = |w: &Self::Workspace| w.virtual_state.q;
        (c.integral).around(
            robot,
            parts,
            ws,
            |w| &mut w.integral,
            qv,
            state,
            target,
            core,
        )
    }
}

impl<const N: usize, const D: usize, const M: usize> VirtualOsc<N, D, M> {
    /// The law of the module docs, without the integral term (what [`Controller::step`] runs
    /// when [`VirtualOscConfig::integral`] is off).
    pub fn core_step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut VirtualOscWorkspace<D, M>,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N> {
        let c = &self.config;
        let kind = CommandKind::Torque;
        if !control::inputs_finite(state, target) {
            return control::faulted(robot, kind, c.safe, &state.q, Fault::NonFiniteInput);
        }
        let vs = &mut ws.virtual_state;
        if !(linalg::all_finite(&vs.q) && linalg::all_finite(&vs.qd)) {
            *vs = VirtualState::default();
        }
        let q = &state.q;
        let qd = control::augment(&c.real_index, &state.qd, &vs.qd);
        let mut gamma0 = [0.0; D];
        for (k, g0) in gamma0.iter_mut().enumerate() {
            if c.is_virtual[k] {
                *g0 = -c.virtual_stiffness[k] * vs.q[k] - c.virtual_damping[k] * vs.qd[k];
            }
        }
        for (i, &k) in c.real_index.iter().enumerate() {
            if let Some(g0) = gamma0.get_mut(k) {
                *g0 += c.real_null.term(i, state.q[i], state.qd[i]);
            }
        }
        let q_virtual = if c.virtual_feedback { vs.q } else { [0.0; D] };
        let core = match generated_core(robot, c, state, target, &qd, &q_virtual, &gamma0) {
            Some(Ok(core)) => core,
            Some(Err(e)) => return control::faulted(robot, kind, c.safe, q, Fault::Kernel(e)),
            None => match runtime_core(robot, c, state, target, &qd, &q_virtual, &gamma0) {
                Ok(core) => core,
                Err(fault) => return control::faulted(robot, kind, c.safe, q, fault),
            },
        };
        let Core {
            gamma,
            qdd,
            error,
            lambda,
            mass_diagonal,
        } = core;
        if !linalg::all_finite(&gamma) {
            return control::faulted(robot, kind, c.safe, q, Fault::NonFiniteOutput);
        }
        let mut next = *vs;
        for k in 0..D {
            if c.is_virtual[k] {
                next.qd[k] += c.dt * qdd[k];
                next.q[k] += c.dt * next.qd[k];
            }
        }
        if !(linalg::all_finite(&next.q) && linalg::all_finite(&next.qd)) {
            return control::faulted(robot, kind, c.safe, q, Fault::NonFiniteOutput);
        }
        *vs = next;
        ws.gamma = gamma;
        ws.error = error;
        ws.lambda = lambda;
        let mut raw = control::real_rows(&c.real_index, &gamma);
        let inertia = control::real_rows(&c.real_index, &mass_diagonal);
        let braked = c.rate_guard.apply(&mut raw, &state.qd, &inertia);
        control::finish_guarded(robot, kind, c.safe, q, raw, &c.effort_limit, braked)
    }
}

/// What the core of a step produces, by either route: `Gamma` (`D`), `qdd = M^-1 (Gamma - b -
/// g)` (read on the virtual rows), the task error, Lambda and the diagonal of M.
struct Core<const D: usize, const M: usize> {
    gamma: [f64; D],
    qdd: [f64; D],
    error: [f64; M],
    lambda: [[f64; M]; M],
    mass_diagonal: [f64; D],
}

/// The robot's generated step ([`Robot::virtual_osc_step`]), where it has one and the
/// configuration is one it covers (full compensation, the robot's own task rows); `None`
/// otherwise.
fn generated_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &VirtualOscConfig<N, D, M>,
    state: &ArmState<N>,
    target: &TaskTarget,
    qd: &[f64; D],
    q_virtual: &[f64; D],
    gamma0: &[f64; D],
) -> Option<Result<Core<D, M>, KernelError>> {
    if !(c.full_compensation && rows_match(&c.gains, robot.info())) {
        return None;
    }
    let input = OscStepInput {
        q: state.q,
        qd: *qd,
        q_virtual: *q_virtual,
        gamma0: *gamma0,
        position: target.position,
        rotation: target.rotation,
        velocity: c.gains.select(&target.velocity),
        acceleration: c.gains.select(&target.acceleration),
        force: force_rows(&c.gains, target, &state.wrench),
        kp: c.gains.kp,
        kv: c.gains.kv,
        motion: c.gains.motion,
        pivot_tolerance: c.pivot_tolerance,
    };
    let out = robot.virtual_osc_step(&input)?;
    Some(out.map(|o| Core {
        gamma: o.gamma,
        qdd: o.qdd,
        error: o.error,
        lambda: o.lambda,
        mass_diagonal: o.mass_diagonal,
    }))
}

/// The step's core on the robot's kernels and the runtime's own algebra (eqs. 6-7 as in the
/// module docs): `dynamics_terms`, `dynamically_consistent`, `osc_torque`, an `L D L^T` solve.
fn runtime_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &VirtualOscConfig<N, D, M>,
    state: &ArmState<N>,
    target: &TaskTarget,
    qd: &[f64; D],
    q_virtual: &[f64; D],
    gamma0: &[f64; D],
) -> Result<Core<D, M>, Fault> {
    let terms = robot.dynamics_terms(&state.q, qd);
    let (j, mass, g, b, jdq) = (
        terms.jacobian,
        terms.mass,
        terms.gravity,
        terms.bias,
        terms.jdot_qdot,
    );
    let (fm, inv) =
        control::dynamically_consistent(&j, &mass, c.pivot_tolerance).map_err(Fault::Kernel)?;
    let mut error = c.gains.pose_error(&terms.pose, target);
    if c.virtual_feedback {
        let jq_v = linalg::mat_vec(&j, q_virtual);
        for (e, d) in error.iter_mut().zip(jq_v.iter()) {
            *e -= d;
        }
    }
    let xd = linalg::mat_vec(&j, qd);
    let osc = OscTerms {
        j: &j,
        inv: &inv,
        b: &b,
        g: &g,
        jdot_qdot: &jdq,
        error: &error,
        xd: &xd,
        gamma0,
        full_compensation: c.full_compensation,
    };
    let (gamma, _f_star) = osc_torque(&c.gains, target, &state.wrench, &osc);
    // The augmented model's response (the caller reads the virtual rows).
    let mut rhs = gamma;
    for ((r, bk), gk) in rhs.iter_mut().zip(b.iter()).zip(g.iter()) {
        *r -= bk + gk;
    }
    let qdd = fm.solve(&rhs);
    Ok(Core {
        gamma,
        qdd,
        error,
        lambda: inv.lambda,
        mass_diagonal: core::array::from_fn(|k| {
            mass.get(k)
                .and_then(|row| row.get(k))
                .copied()
                .unwrap_or(0.0)
        }),
    })
}

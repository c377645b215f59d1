//! Baseline: plain operational-space control (Khatib 1987) on the REAL joints only.
//!
//! The same law as [`crate::VirtualOsc`] ([`crate::osc`] docs) with `J_r` (`M x N`, the real
//! columns of the robot's Jacobian), `M_r` (`N x N`, the real-real block of its mass matrix),
//! and the real rows of `g`, `b(q, [qd; 0])`, `Jdot qd`: with virtual joints at zero and at
//! rest these are exactly the plain arm's quantities, so this controller runs on the augmented
//! robot (one loop for every comparison) or on a plain one (`D = N`) with the same numbers.
//!
//! `Lambda_r = (J_r M_r^-1 J_r^T)^-1` grows like `1/sigma^2` as the smallest singular value
//! `sigma` of `J_r` falls, and `Gamma = J_r^T F` like `1/sigma` wherever the command has a
//! component along the lost direction: the classic blow-up. At an exact singularity the
//! factorisation fails and the step reports [`Fault::Kernel`] with the safe output.
//! Optional real-joint null-space terms (redundant arms only; `N = M` has no null space).

use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, RealNullSpace, SafeOutput,
    TaskGains, TaskTarget,
};
use crate::integral::{IntegralState, TaskIntegral};
use crate::linalg;
use crate::osc::{CoreArgs, OscTerms, osc_torque, rows_match};
use crate::{KernelError, OscStepOutput, RELATIVE_PIVOT_TOLERANCE, Robot};

/// Immutable configuration of [`PlainOsc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlainOscConfig<const N: usize, const M: usize> {
    /// Task gains and motion/force selection.
    pub gains: TaskGains<M>,
    /// Real-joint null-space terms.
    pub real_null: RealNullSpace<N>,
    /// Effort limit per real joint.
    pub effort_limit: [f64; N],
    /// The spec's velocity limits, applied as braking (see [`crate::control::RateGuard`]).
    pub rate_guard: control::RateGuard<N>,
    /// Compensate `b + g` in joint space, null space included (default); `false`: the
    /// literal `F = Lambda f* + mu + p` (see [`crate::osc`]).
    pub full_compensation: bool,
    /// Output on a fault.
    pub safe: SafeOutput,
    /// Relative pivot tolerance.
    pub pivot_tolerance: f64,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Optional task-space integral term, projected off the lost directions of `J_r`
    /// ([`TaskIntegral`]; off by default).
    pub integral: TaskIntegral<M>,
}

impl<const N: usize, const M: usize> PlainOscConfig<N, M> {
    /// Uniform gains `kp` (1/s^2), `kv` (1/s); limits from the spec.
    pub fn new<const D: usize, R: Robot<N, D, M>>(robot: &R, kp: f64, kv: f64) -> Self {
        let info = robot.info();
        PlainOscConfig {
            gains: TaskGains::uniform(info, kp, kv),
            real_null: RealNullSpace::off(info),
            effort_limit: info.effort_limit,
            rate_guard: control::RateGuard::from_limits(info.velocity_limit),
            full_compensation: true,
            safe: SafeOutput::GravityCompensation,
            pivot_tolerance: RELATIVE_PIVOT_TOLERANCE,
            real_index: info.real_index,
            integral: TaskIntegral::off(),
        }
    }
}

/// Diagnostics of the last [`PlainOsc`] step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlainOscWorkspace<const M: usize> {
    /// Last task error.
    pub error: [f64; M],
    /// Last `Lambda_r`.
    pub lambda: [[f64; M]; M],
    /// State of the integral term (untouched while it is off).
    pub integral: IntegralState<M>,
}

/// Plain operational-space control; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlainOsc<const N: usize, const M: usize> {
    /// The configuration.
    pub config: PlainOscConfig<N, M>,
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M> for PlainOsc<N, M> {
    type Workspace = PlainOscWorkspace<M>;

    fn workspace(&self) -> Self::Workspace {
        PlainOscWorkspace {
            error: [0.0; M],
            lambda: [[0.0; M]; M],
            integral: IntegralState::default(),
        }
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Torque
    }

    /// [`PlainOsc::core_step`] behind the integral term, which adds its task acceleration to
    /// the target first (nothing when it is off).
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
        let qv = |_: &Self::Workspace| [0.0; D];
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

impl<const N: usize, const M: usize> PlainOsc<N, M> {
    /// The law of the module docs, without the integral term (what [`Controller::step`] runs
    /// when [`PlainOscConfig::integral`] is off).
    pub fn core_step<const D: usize, R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut PlainOscWorkspace<M>,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N> {
        let c = &self.config;
        let kind = CommandKind::Torque;
        if !control::inputs_finite(state, target) {
            return control::faulted(robot, kind, c.safe, &state.q, Fault::NonFiniteInput);
        }
        let q = &state.q;
        let gamma0 = c.real_null.terms(&state.q, &state.qd);
        let args = CoreArgs {
            state,
            target,
            qd: &state.qd,
            q_virtual: &[0.0; N],
            gamma0: &gamma0,
        };
        // (Borrowed, not moved: the step's output stays where it was returned.)
        let mut generated = generated_core(robot, c, &args);
        let mut fallback;
        let result = match &mut generated {
            Some(result) => result,
            None => {
                fallback = runtime_core(robot, c, &args);
                &mut fallback
            }
        };
        let core = match result {
            Ok(core) => core,
            Err(e) => return control::faulted(robot, kind, c.safe, q, Fault::Kernel(*e)),
        };
        ws.error = core.error;
        // Row by row: moves in registers, not a call to `memcpy` (callgrind: -100 Ir a step).
        for (w, l) in ws.lambda.iter_mut().zip(core.lambda.iter()) {
            *w = *l;
        }
        let braked = c
            .rate_guard
            .apply(&mut core.gamma, &state.qd, &core.mass_diagonal);
        control::finish_guarded(robot, kind, c.safe, q, core.gamma, &c.effort_limit, braked)
    }
}

/// The robot's generated step ([`Robot::plain_osc_step`]), where it has one and the
/// configuration is one it covers (full compensation, the robot's own task rows); `None`
/// otherwise.
fn generated_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &PlainOscConfig<N, M>,
    args: &CoreArgs<'_, N, N>,
) -> Option<Result<OscStepOutput<N, M>, KernelError>> {
    if !(c.full_compensation && rows_match(&c.gains, robot.info())) {
        return None;
    }
    let input = args.step_input(&c.gains, c.pivot_tolerance, &[1.0; N], &[false; N]);
    robot.plain_osc_step(&input)
}

/// The step's core on the robot's kernels and the runtime's own algebra (module docs), in the
/// generated step's output (`qdd` zero, the diagonal of `M_r`).
fn runtime_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &PlainOscConfig<N, M>,
    args: &CoreArgs<'_, N, N>,
) -> Result<OscStepOutput<N, M>, KernelError> {
    let CoreArgs {
        state,
        target,
        gamma0,
        ..
    } = *args;
    let qd_aug = control::augment(&c.real_index, &state.qd, &[0.0; D]);
    let terms = robot.dynamics_terms(&state.q, &qd_aug);
    let j = control::real_columns(&c.real_index, &terms.jacobian);
    let mass = control::real_block(&c.real_index, &terms.mass);
    let g = control::real_rows(&c.real_index, &terms.gravity);
    let b = control::real_rows(&c.real_index, &terms.bias);
    let jdq = terms.jdot_qdot;
    let (_, inv) = control::dynamically_consistent(&j, &mass, c.pivot_tolerance)?;
    let error = c.gains.pose_error(&terms.pose, target);
    let xd = linalg::mat_vec(&j, &state.qd);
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
    let (gamma, _) = osc_torque(&c.gains, target, &state.wrench, &osc);
    Ok(OscStepOutput {
        gamma,
        qdd: [0.0; N],
        error,
        lambda: inv.lambda,
        mass_diagonal: core::array::from_fn(|i| mass[i][i]),
    })
}

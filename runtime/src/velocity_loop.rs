//! A joint-level inner loop that tracks a velocity command with torques, so that the
//! resolved-rate controllers run in the same torque-controlled simulation as the
//! operational-space ones.
//!
//! Computed torque on the real joints (`N`), with the robot's own kernels (real blocks):
//! `tau = M_r(q) (kv (qd_c - qd) + kp (q_ref - q)) + b_r(q, qd) + g_r(q)`, where the reference
//! `q_ref` integrates the command, `q_ref += dt qd_c` (initialised to the measured `q` at the
//! first step), so that the loop does not drift, and is kept within `max_lead` of the measured
//! `q` (anti-windup: see [`JointVelocityLoop::max_lead`]). No command-acceleration feed-forward: a
//! switching controller's jumps would turn into torque spikes.

use crate::Robot;
use crate::control::{self, ArmState, CommandKind, ControlOutput, Controller, Fault, TaskTarget};
use crate::linalg;

/// Default [`JointVelocityLoop::max_lead`] (rad or m): at `omega = 40 rad/s` the position term
/// then asks for at most `kp * 0.02 = 32 rad/s^2`. A loop that tracks leads by far less: the
/// virtual-joint and damped-least-squares runs of the experiments never reach it (their figures
/// are bit-identical with and without the bound); singular-direction removal, whose switching
/// saturates the torques, does (combined: max error 14.2 -> 11.9 mm, peak rate 3.94 -> 3.26
/// rad/s).
pub const DEFAULT_MAX_LEAD: f64 = 0.02;

/// Gains of the inner loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointVelocityLoop<const N: usize> {
    /// Position gain per joint (1/s^2).
    pub kp: [f64; N],
    /// Velocity gain per joint (1/s).
    pub kv: [f64; N],
    /// Period (s).
    pub dt: f64,
    /// Effort limit per real joint.
    pub effort_limit: [f64; N],
    /// Braking past the spec's rate limits (the outer controller clips its commands to them;
    /// this catches the loop's own overshoot).
    pub rate_guard: control::RateGuard<N>,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Anti-windup: the most the reference `q_ref` may lead the measured `q`, per joint (rad
    /// or m; infinite: unbounded). While the torques saturate, the arm cannot follow the
    /// command and an unbounded reference winds up: `kp (q_ref - q)` then keeps the torques
    /// saturated after the command has turned, the arm overshoots, and near a singularity
    /// it can land on another inverse-kinematics branch (the soak's head crossing,
    /// `tests/soak_head_crossing.rs`: q1 off by pi, 0.6 m of error).
    pub max_lead: [f64; N],
}

impl<const N: usize> JointVelocityLoop<N> {
    /// Critically damped loop of natural frequency `omega` (rad/s): `kp = omega^2`,
    /// `kv = 2 omega`; limits from the spec.
    pub fn new<const D: usize, const M: usize, R: Robot<N, D, M>>(
        robot: &R,
        omega: f64,
        dt: f64,
    ) -> Self {
        let info = robot.info();
        JointVelocityLoop {
            kp: [omega * omega; N],
            kv: [2.0 * omega; N],
            dt,
            effort_limit: info.effort_limit,
            rate_guard: control::RateGuard::at_limits(info.velocity_limit),
            real_index: info.real_index,
            max_lead: [DEFAULT_MAX_LEAD; N],
        }
    }
}

/// A velocity controller `C` followed by [`JointVelocityLoop`]: a torque controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityToTorque<C, const N: usize> {
    /// The velocity controller.
    pub outer: C,
    /// The inner loop.
    pub inner: JointVelocityLoop<N>,
}

/// Workspace of [`VelocityToTorque`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityToTorqueWorkspace<W, const N: usize> {
    /// The outer controller's workspace.
    pub outer: W,
    /// Integrated joint reference.
    pub q_ref: [f64; N],
    /// Whether `q_ref` was initialised.
    pub started: bool,
    /// The last velocity command (the outer controller's output).
    pub last_rate: ControlOutput<N>,
}

impl<C, const N: usize, const D: usize, const M: usize> Controller<N, D, M>
    for VelocityToTorque<C, N>
where
    C: Controller<N, D, M>,
{
    type Workspace = VelocityToTorqueWorkspace<C::Workspace, N>;

    fn workspace(&self) -> Self::Workspace {
        VelocityToTorqueWorkspace {
            outer: self.outer.workspace(),
            q_ref: [0.0; N],
            started: false,
            last_rate: ControlOutput {
                kind: CommandKind::Velocity,
                command: [0.0; N],
                raw: [0.0; N],
                saturated: [false; N],
                fault: None,
            },
        }
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Torque
    }

    fn step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut Self::Workspace,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N> {
        let kind = CommandKind::Torque;
        let safe = control::SafeOutput::GravityCompensation;
        let rate = self.outer.step(robot, &mut ws.outer, state, target);
        ws.last_rate = rate;
        // A non-finite input anywhere (the outer controller also reads the target and the
        // wrench) gets the safe output, not an inner-loop hold toward a stale reference.
        if rate.fault == Some(Fault::NonFiniteInput)
            || !(linalg::all_finite(&state.q) && linalg::all_finite(&state.qd))
        {
            return control::faulted(robot, kind, safe, &state.q, Fault::NonFiniteInput);
        }
        // A torque outer controller passes through unchanged.
        if rate.kind == CommandKind::Torque {
            return rate;
        }
        if !ws.started || !linalg::all_finite(&ws.q_ref) {
            ws.q_ref = state.q;
            ws.started = true;
        }
        let l = &self.inner;
        let qd_c = &rate.command;
        let mut acc = [0.0; N];
        for i in 0..N {
            acc[i] = l.kv[i] * (qd_c[i] - state.qd[i]) + l.kp[i] * (ws.q_ref[i] - state.q[i]);
        }
        let q = &state.q;
        let qd_aug = control::augment(&l.real_index, &state.qd, &[0.0; D]);
        let mass = control::real_block(&l.real_index, &robot.mass_matrix(q));
        let b = control::real_rows(&l.real_index, &robot.bias(q, &qd_aug));
        let g = control::real_rows(&l.real_index, &robot.gravity(q));
        let mut tau = linalg::mat_vec(&mass, &acc);
        for ((t, bi), gi) in tau.iter_mut().zip(b.iter()).zip(g.iter()) {
            *t += bi + gi;
        }
        for i in 0..N {
            let lead = l.max_lead[i];
            let r = ws.q_ref[i] + l.dt * qd_c[i];
            ws.q_ref[i] = if lead >= 0.0 && lead.is_finite() {
                r.clamp(q[i] - lead, q[i] + lead)
            } else {
                r
            };
        }
        let inertia: [f64; N] = core::array::from_fn(|i| mass[i][i]);
        let braked = l.rate_guard.apply(&mut tau, &state.qd, &inertia);
        let mut out = control::finish_guarded(robot, kind, safe, q, tau, &l.effort_limit, braked);
        if out.fault.is_none() {
            out.fault = rate.fault;
        }
        for (s, &sv) in out.saturated.iter_mut().zip(rate.saturated.iter()) {
            *s |= sv;
        }
        out
    }
}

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
//! 5. the real rows of `Gamma` go to the motors within the effort limits
//!    ([`VirtualOscConfig::limit_scaling`]: the null-space part is cut first, then the task
//!    acceleration scaled, before anything is clipped).
//!
//! **Null-space damping as a rate.** [`VirtualOscConfig::null_space_damping_rate`] adds
//! `-r_i M_ii(q) qd_i` to `Gamma_0` on real joint `i` (`M_ii` the diagonal of the mass matrix,
//! the last step's, so it costs nothing): the joint's velocity decays by `r_i dt` of itself
//! per period whatever the arm, so the sampled loop's margin ([`crate::margins`]) is `r dt`,
//! not `c dt / M_ii`. An absolute damping `c` (`RealNullSpace::kd_posture`) is unstable on
//! any joint lighter than `c dt` (a wrist of `M_jj = 8e-4 kg m^2` with `c = 2 N m s/rad` at 1
//! kHz: `c dt / M_jj = 2.5`, diverged in 0.66 s); a rate is not.
//!
//! **Limits: what is given up first.** With the real rows split into what holds the arm
//! (`b + g`, the task-space `Lambda Jdot qd` and force rows, the rate guard's braking), the
//! task part `J^T Lambda f*` and the null-space part `N^T Gamma_0`, every piece is affine in
//! its factor: `tau(s, r) = tau_hold + s tau_task + r tau_null`. When the nominal command
//! (`s = r = 1`) would exceed an effort limit, the step takes the largest `r` in `[0, 1]` with
//! `s = 1` that keeps every `|tau_i| <= limit_i` (the null space is a preference, the task is
//! the job), and if even `r = 0` does not fit, `r = 0` and the largest such `s`: the task
//! acceleration shrinks along its own direction instead of being distorted joint by joint
//! by clipping, and the virtual state integrates the augmented response to the torques
//! actually sent (same factors on every row of `Gamma` and `qdd`). Each factor is one pass over
//! the joints (the intersection of intervals that all contain 0), exact; the two extra
//! evaluations of the step (without `Gamma_0`, and without `f*`) run only on such a step. Only
//! when `s = 0` does not fit either (the arm cannot hold itself) is the command clipped. A
//! step with `s < 1` reports the binding joints as saturated.
//!
//! **Offset virtual rotations.** The error a virtual revolute joint absorbs is its rotation
//! `theta` about its axis; if the axis misses the control point by `r`, the augmented
//! control point also moves by `theta (a x r)`. Left in the law, that lever arm makes the
//! joint a cheap POSITION joint (the UR5e's `v1`, 0.08 kg m^2 at 0.14 m: 4 kg along the lever,
//! a tenth of the prismatic joints' 40 kg), which then takes the lost radial motion at the
//! elbow while its feedback counts it as rotation (the UR5e tour's elbow: 17 mm, the joint
//! ringing at 0.1 rad), and fed back as `J q_v` its displacement is left as position error of
//! the real arm (1.6 mm at a 5 mrad tilt through the wrist). Such joints
//! ([`VirtualOscConfig::rotation_only`], found in [`VirtualOscConfig::new`]) are taken as
//! rotations about a parallel axis through the control point: the position rows of their
//! Jacobian columns are zero in the whole law (`Lambda`, `J^T F`, the feedback `J q_v` and
//! the velocity `J qd`; the generated step takes the flags as an input and covers them on
//! the revolute virtual joints). At a lost
//! orientation the lost left singular direction of the real Jacobian is a pure rotation
//! whatever the control point (moving the point adds angular rows to the linear ones, which
//! leaves a null vector `[0; a]` unchanged), so the real arm can still do the position: the
//! absorbed error lands in orientation, bounded by the rotation the path asks for.
//!
//! **The virtual joints' weight.** Along a direction the real Jacobian is losing (singular
//! value `sigma`, the real joints' inertia along it `m_q`), the law shares the task
//! acceleration between the real arm and a virtual joint of inertia `m_v` in proportion to
//! their mobilities `sigma^2 / m_q` and `1 / m_v`: the real arm takes
//! `rho = sigma^2 m_v / (m_q + sigma^2 m_v)`, and the virtual joint's return (its `V_0`,
//! through the null space) acts at `rho` times its own rate. The two are even at
//! `sigma* = sqrt(m_q / m_v)`. [`VirtualOscConfig::virtual_weight`] `w` multiplies the virtual
//! joint's own entry of `M` and its `k` and `c` (the return frequency `sqrt(k / m)` and the
//! damping ratio stay the spec's, and so do the margins of [`crate::margins::virtual_joint`]):
//! `sigma*` shrinks by `sqrt(w)`, the virtual joint takes only what the real arm nearly cannot
//! do and hands it back as soon as it can. What it costs is the real rate along the lost
//! direction, `v / (2 sigma*)` at most for a lost-direction speed `v`, which grows as `sqrt(w)`.
//! The generated step takes the weights as an input (`OscStepInput::virtual_weight`).
//!
//! References: Khatib 1987 (operational space, unified motion/force); Chang & Khatib 1995
//! (dynamically consistent inverse `Jbar = M^-1 J^T Lambda`); Oetomo, Ang & Lim (virtual joints).

use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, RealNullSpace, SafeOutput,
    TaskGains, TaskTarget,
};
use crate::integral::{IntegralState, TaskIntegral};
use crate::linalg;
use crate::osc::{CoreArgs, OscTerms, osc_torque, rows_match};
use crate::{KernelError, OscStepOutput, RELATIVE_PIVOT_TOLERANCE, Robot};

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
    /// Whether every position and velocity is finite (one pass).
    fn is_finite(&self) -> bool {
        linalg::finite_residue(&self.q) + linalg::finite_residue(&self.qd) == 0.0
    }

    /// One semi-implicit Euler step of the virtual joints (`is_virtual`, chain order) at the
    /// accelerations `qdd` over `dt`; real entries unchanged.
    #[inline]
    fn integrated(mut self, is_virtual: &[bool; D], dt: f64, qdd: &[f64; D]) -> Self {
        for k in 0..D {
            if is_virtual[k] {
                self.qd[k] += dt * qdd[k];
                self.q[k] += dt * self.qd[k];
            }
        }
        self
    }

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
    /// Null-space damping per real joint as a rate (1/s): `-r_i M_ii(q) qd_i` (module docs;
    /// 0: off, the default).
    pub null_space_damping_rate: [f64; N],
    /// Keep the command within the effort limits by cutting the null-space part, then scaling
    /// the task acceleration (module docs; default on). Off: clip joint by joint.
    pub limit_scaling: bool,
    /// Virtual joints (chain index) taken as rotations about an axis through the control
    /// point: the position rows of their Jacobian columns are zero in the law (module docs;
    /// found by [`VirtualOscConfig::new`]).
    pub rotation_only: [bool; D],
    /// The virtual joints' weight `w` by chain index (default 1, the spec's): their own
    /// entries of the augmented mass matrix and their `V_0` stiffness and damping are taken
    /// `w` times the spec's (module docs; real entries unused).
    pub virtual_weight: [f64; D],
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
            null_space_damping_rate: [0.0; N],
            limit_scaling: true,
            rotation_only: offset_rotations(robot),
            virtual_weight: [1.0; D],
        }
    }
}

/// The virtual joints of `robot` whose Jacobian column has angular task rows (a revolute
/// joint) and position rows that are not zero (its axis misses the control point), at the
/// middle of the joint ranges and at `q = 0`. None on an arm without angular task rows.
pub fn offset_rotations<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
) -> [bool; D] {
    classify_virtual_columns(robot, |lin, ang| ang > 0.0 && lin > 1e-12 * ang)
}

/// The virtual joints of `robot` whose Jacobian column has angular task rows: the joints that
/// absorb orientation error (at the middle of the joint ranges or at `q = 0`).
pub fn rotational_virtual_joints<
    const N: usize,
    const D: usize,
    const M: usize,
    R: Robot<N, D, M>,
>(
    robot: &R,
) -> [bool; D] {
    classify_virtual_columns(robot, |_, ang| ang > 0.0)
}

/// Virtual joints for which `test(lin, ang)` holds at the middle of the joint ranges or at
/// `q = 0`, `lin` and `ang` the squared norms of the position and angular task rows of the
/// joint's Jacobian column.
fn classify_virtual_columns<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    test: impl Fn(f64, f64) -> bool,
) -> [bool; D] {
    let info = robot.info();
    let mid: [f64; N] = core::array::from_fn(|i| {
        let (lo, hi) = (info.position_lower[i], info.position_upper[i]);
        if lo.is_finite() && hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            0.0
        }
    });
    let mut out = [false; D];
    for q in [mid, [0.0; N]] {
        let j = robot.jacobian(&q);
        for (k, o) in out.iter_mut().enumerate() {
            if !info.is_virtual[k] {
                continue;
            }
            let (mut lin, mut ang) = (0.0f64, 0.0f64);
            for (row, r) in j.iter().zip(info.task_rows.iter()) {
                let x = row[k] * row[k];
                if r.index() < 3 { lin += x } else { ang += x }
            }
            // (offset_rotations: a lever arm above a micrometre per radian.)
            *o |= test(lin, ang);
        }
    }
    out
}

/// The relative margin inside an effort or rate limit that [`largest_fitting`] aims at: far
/// above the rounding of the affine mix (a few ulps), far below the 1e-9 at which a joint
/// counts as binding.
const FIT_MARGIN: f64 = 1e-10;

/// Largest `t` in `[0, 1]` with `|base_i + t d_i| <= limit_i` for every joint (a non-finite or
/// non-positive limit is none); `None` if `t = 0` already does not fit. The feasible set of
/// each joint is an interval containing 0, so the answer is the smallest upper end.
pub(crate) fn largest_fitting<const N: usize>(
    base: &[f64; N],
    d: &[f64; N],
    limit: &[f64; N],
) -> Option<f64> {
    let mut t = 1.0f64;
    for i in 0..N {
        let l = limit[i];
        if !(l.is_finite() && l > 0.0) {
            continue;
        }
        if !(base[i].abs() <= l) || !d[i].is_finite() {
            return None;
        }
        // Aim a hair inside the limit, so that the command the factor gives is within it
        // after rounding (and is not reported as clipped on one route and not on another).
        let aim = l * (1.0 - FIT_MARGIN);
        if d[i] > 0.0 {
            t = t.min((aim - base[i]) / d[i]);
        } else if d[i] < 0.0 {
            t = t.min((-aim - base[i]) / d[i]);
        }
    }
    Some(t.max(0.0))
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
    /// The last step's diagonal of the augmented mass matrix (the null-space damping rate's
    /// inertias; zero before the first step).
    pub mass_diagonal: [f64; D],
    /// The last step's task scale `s` and null-space scale `r` (module docs; 1 when the
    /// nominal command fitted).
    pub scales: (f64, f64),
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
            mass_diagonal: [0.0; D],
            scales: (1.0, 1.0),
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
        if !ws.virtual_state.is_finite() {
            ws.virtual_state = VirtualState::default();
        }
        let q = &state.q;
        // (The two arrays apart: each copy is a few moves, the whole state a `memcpy` call.)
        let (vq, vqd) = (ws.virtual_state.q, ws.virtual_state.qd);
        let qd = control::augment(&c.real_index, &state.qd, &vqd);
        let gamma0 = self.null_space_torque(robot, ws, state);
        let q_virtual = if c.virtual_feedback { vq } else { [0.0; D] };
        let args = CoreArgs {
            state,
            target,
            qd: &qd,
            q_virtual: &q_virtual,
            gamma0: &gamma0,
        };
        // Each evaluation stays in its slot and is borrowed, not moved (every move of the
        // step's output was a `memcpy` call: about 300 Ir a step).
        let generated = generated_core(robot, c, &args);
        let mut fallback = None;
        let nominal = match settle(&generated, &mut fallback, robot, c, &args) {
            Ok(core) => core,
            Err(fault) => return control::faulted(robot, kind, c.safe, q, fault),
        };
        let inertia = control::real_rows(&c.real_index, &nominal.mass_diagonal);
        let mut brake = [0.0; N];
        let braked = c.rate_guard.apply(&mut brake, &state.qd, &inertia);
        // The command sent: the real rows of Gamma with the brake.
        let sent = |g: &[f64; D]| -> [f64; N] {
            core::array::from_fn(|i| g.get(c.real_index[i]).copied().unwrap_or(0.0) + brake[i])
        };
        let tau = sent(&nominal.gamma);
        let fitted = self.fit_limits(robot, &args, nominal, &tau, &sent);
        let fitted = match &fitted {
            Ok(fitted) => fitted,
            Err(fault) => return control::faulted(robot, kind, c.safe, q, *fault),
        };
        let (core, raw, flagged) = match fitted {
            Some((core, scales, binding)) => {
                ws.scales = *scales;
                let flagged: [bool; N] = core::array::from_fn(|i| braked[i] | binding[i]);
                (core, sent(&core.gamma), flagged)
            }
            None => {
                ws.scales = (1.0, 1.0);
                (nominal, tau, braked)
            }
        };
        let next = VirtualState { q: vq, qd: vqd }.integrated(&c.is_virtual, c.dt, &core.qdd);
        if !next.is_finite() {
            return control::faulted(robot, kind, c.safe, q, Fault::NonFiniteOutput);
        }
        ws.virtual_state.q = next.q;
        ws.virtual_state.qd = next.qd;
        ws.gamma = core.gamma;
        ws.error = core.error;
        // Row by row: moves in registers, not a call to `memcpy`.
        for (w, l) in ws.lambda.iter_mut().zip(core.lambda.iter()) {
            *w = *l;
        }
        ws.mass_diagonal = core.mass_diagonal;
        control::finish_guarded(robot, kind, c.safe, q, raw, &c.effort_limit, flagged)
    }

    /// `Gamma_0` (`D`): the virtual rows' `-k q_v - c qd_v`, the real rows' [`RealNullSpace`]
    /// terms and the null-space damping rate `-r_i M_ii qd_i` (the last step's `M_ii`; the
    /// mass matrix at `q` on the first step).
    fn null_space_torque<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut VirtualOscWorkspace<D, M>,
        state: &ArmState<N>,
    ) -> [f64; D] {
        let c = &self.config;
        let vs = &ws.virtual_state;
        let mut gamma0 = [0.0; D];
        for (k, g0) in gamma0.iter_mut().enumerate() {
            if c.is_virtual[k] {
                *g0 = -c.virtual_weight[k]
                    * (c.virtual_stiffness[k] * vs.q[k] + c.virtual_damping[k] * vs.qd[k]);
            }
        }
        let rated = c.null_space_damping_rate.iter().any(|&r| r != 0.0);
        if rated && !ws.mass_diagonal.iter().any(|&m| m > 0.0) {
            let m = robot.mass_matrix(&state.q);
            ws.mass_diagonal = core::array::from_fn(|k| m[k][k]);
        }
        let real = c.real_null.terms(&state.q, &state.qd);
        for (i, &k) in c.real_index.iter().enumerate() {
            let mkk = ws.mass_diagonal.get(k).copied().unwrap_or(0.0);
            if let Some(g0) = gamma0.get_mut(k) {
                *g0 += real[i];
                if rated && mkk.is_finite() {
                    *g0 -= c.null_space_damping_rate[i] * mkk * state.qd[i];
                }
            }
        }
        gamma0
    }

    /// The limit fitting of the module docs: `None` when the nominal command `tau` (with the
    /// brake; `sent` gives it for any `Gamma`) fits or scaling is off; else the scaled core,
    /// `(s, r)` and the joints that bind when `s < 1`.
    #[allow(clippy::type_complexity)]
    fn fit_limits<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        args: &CoreArgs<'_, N, D>,
        nominal: &Core<D, M>,
        tau: &[f64; N],
        sent: &impl Fn(&[f64; D]) -> [f64; N],
    ) -> Result<Option<(Core<D, M>, (f64, f64), [bool; N])>, Fault> {
        let c = &self.config;
        // (Every joint, branch-free: `&`, `|`. An infinite limit needs no test of its own: a
        // finite `|t|` is within it, and a non-finite `tau` returns `None` below either way.)
        let fits = tau
            .iter()
            .zip(c.effort_limit.iter())
            .fold(true, |f, (t, l)| f & (!(*l > 0.0) | (t.abs() <= *l)));
        if !c.limit_scaling || fits || !linalg::all_finite(tau) {
            return Ok(None);
        }
        // Without Gamma_0, and without Gamma_0 and f* (kp = kv = 0, no feed-forward).
        let no_null = CoreArgs {
            gamma0: &[0.0; D],
            ..*args
        };
        let task_generated = generated_core(robot, c, &no_null);
        let mut task_fallback = None;
        let task_only = settle(&task_generated, &mut task_fallback, robot, c, &no_null)?;
        let mut hold_config = *c;
        hold_config.gains.kp = [0.0; M];
        hold_config.gains.kv = [0.0; M];
        let mut hold_target = *args.target;
        hold_target.acceleration = [0.0; 6];
        let hold_args = CoreArgs {
            target: &hold_target,
            ..no_null
        };
        let hold_generated = generated_core(robot, &hold_config, &hold_args);
        let mut hold_fallback = None;
        let hold = settle(
            &hold_generated,
            &mut hold_fallback,
            robot,
            &hold_config,
            &hold_args,
        )?;
        let (t_hold, t_task) = (sent(&hold.gamma), sent(&task_only.gamma));
        let d_task: [f64; N] = core::array::from_fn(|i| t_task[i] - t_hold[i]);
        let d_null: [f64; N] = core::array::from_fn(|i| tau[i] - t_task[i]);
        let (s, r) = match largest_fitting(&t_task, &d_null, &c.effort_limit) {
            Some(r) => (1.0, r),
            None => (
                largest_fitting(&t_hold, &d_task, &c.effort_limit).unwrap_or(0.0),
                0.0,
            ),
        };
        let mix = |h: &[f64; D], t: &[f64; D], n: &[f64; D]| -> [f64; D] {
            core::array::from_fn(|k| h[k] + s * (t[k] - h[k]) + r * (n[k] - t[k]))
        };
        let core = Core {
            gamma: mix(&hold.gamma, &task_only.gamma, &nominal.gamma),
            qdd: mix(&hold.qdd, &task_only.qdd, &nominal.qdd),
            ..*nominal
        };
        let sent = sent(&core.gamma);
        let binding: [bool; N] = core::array::from_fn(|i| {
            let l = c.effort_limit[i];
            s < 1.0 && l.is_finite() && sent[i].abs() >= l * (1.0 - 1e-9)
        });
        Ok(Some((core, (s, r), binding)))
    }
}

/// One evaluation of the law's core, borrowed where it was returned (not moved: every move of
/// the step's output, a struct literal holding it included, was a `memcpy` call): the robot's
/// generated step's answer `generated` ([`generated_core`]), or where it has none the runtime
/// algebra's, put in `fallback`. A non-finite `Gamma` or `qdd` is a fault.
fn settle<'a, const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    generated: &'a Option<Result<Core<D, M>, KernelError>>,
    fallback: &'a mut Option<Core<D, M>>,
    robot: &R,
    c: &VirtualOscConfig<N, D, M>,
    args: &CoreArgs<'_, N, D>,
) -> Result<&'a Core<D, M>, Fault> {
    let core = match generated {
        Some(Ok(core)) => core,
        Some(Err(e)) => return Err(Fault::Kernel(*e)),
        None => fallback.insert(runtime_core(robot, c, args)?),
    };
    if linalg::finite_residue(&core.gamma) + linalg::finite_residue(&core.qdd) == 0.0 {
        Ok(core)
    } else {
        Err(Fault::NonFiniteOutput)
    }
}

/// What the core of a step produces, by either route: `Gamma` (`D`), `qdd = M^-1 (Gamma - b -
/// g)` (read on the virtual rows), the task error, Lambda and the diagonal of M (the
/// generated step's output).
type Core<const D: usize, const M: usize> = OscStepOutput<D, M>;

/// The robot's generated step ([`Robot::virtual_osc_step`]), where it has one and the
/// configuration is one it covers (full compensation, the robot's own task rows, and the
/// robot's step covering the `rotation_only` flags); `None` otherwise.
fn generated_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &VirtualOscConfig<N, D, M>,
    args: &CoreArgs<'_, N, D>,
) -> Option<Result<Core<D, M>, KernelError>> {
    if !(c.full_compensation && rows_match(&c.gains, robot.info())) {
        return None;
    }
    let input = args.step_input(
        &c.gains,
        c.pivot_tolerance,
        &c.virtual_weight,
        &c.rotation_only,
    );
    robot.virtual_osc_step(&input)
}

/// The step's core on the robot's kernels and the runtime's own algebra (eqs. 6-7 as in the
/// module docs): `dynamics_terms`, `dynamically_consistent`, `osc_torque`, an `L D L^T` solve.
fn runtime_core<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    c: &VirtualOscConfig<N, D, M>,
    args: &CoreArgs<'_, N, D>,
) -> Result<Core<D, M>, Fault> {
    let CoreArgs {
        state,
        target,
        qd,
        q_virtual,
        gamma0,
    } = *args;
    let mut terms = robot.dynamics_terms(&state.q, qd);
    for (k, row) in terms.mass.iter_mut().enumerate() {
        if c.is_virtual[k] {
            row[k] *= c.virtual_weight[k];
        }
    }
    for (row, &i) in terms.jacobian.iter_mut().zip(c.gains.twist_index.iter()) {
        if i < 3 {
            for (x, &r) in row.iter_mut().zip(c.rotation_only.iter()) {
                if r {
                    *x = 0.0;
                }
            }
        }
    }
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

//! Resolved-rate (velocity) control with virtual joints (the paper's eqs. 8-9).
//!
//! `qd = Jbar xd* + N qd_0` (`D`), `xd* = xd_d + K e` (`M`), `N = I - Jbar J` (`D x D`), with the
//! weighted right inverse `Jbar = W^-1 J^T (J W^-1 J^T)^-1` (`D x M`) for
//! - [`Weighting::Inertia`]: `W = M(q)`, the dynamically consistent inverse (Chang & Khatib 1995);
//! - [`Weighting::Diagonal`]: a constant diagonal `W`. With six virtual joints at the control
//!   point (prismatic along, revolute about, three orthogonal axes) of weight `w` and unit
//!   weights on the real joints, the real rows of `Jbar` are the damped least-squares inverse
//!   `J_r^T (J_r J_r^T + (1/w) I)^-1` (`docs/design.md`, section 1; tested).
//!
//! The task error is `e = [p_d - p; log(R_d R^T)] - J q_v` (the virtual displacement counts as
//! task motion, `virtual_feedback`; see [`crate::VirtualOsc`]). The null-space rate is
//! `qd_0 = -(k_i / c_i) q_v,i` on virtual rows: the gradient of the paper's `V_0` divided by the
//! virtual damping `c_i`, i.e. the overdamped (first-order) limit `c qd = -k q` of the virtual
//! mass-spring-damper, a rate of `k/c` (5 1/s for the shipped PUMA); overridable
//! (`virtual_gain`). Plus optional real-joint posture and joint-limit terms. The virtual state
//! integrates `q_v += dt qd_v`; the real rows of `qd` are the command, within the velocity
//! limits.
//!
//! **Limits.** `qd = qd_task + qd_null` with `qd_task = Jbar xd*` and `qd_null = qd_0 -
//! Jbar J qd_0`, each linear in its factor; when the nominal rates would exceed a velocity
//! limit, the null-space part is cut first (the largest `r` in `[0, 1]` that fits with the
//! whole task), then the task rate scaled (`s`, with `r = 0`), as the torque controller does
//! with its effort limits ([`crate::VirtualOsc`]): the commanded task velocity shrinks along
//! its own direction instead of being bent by per-joint clipping, and the virtual state
//! integrates the rates actually commanded. A step with `s < 1` reports the binding joints as
//! saturated.
//!
//! **Return.** Once the arm leaves a singular region, the return hands the virtual
//! displacement `x_v = J_v q_v` back to the real arm: the real rows of the projected return
//! move the control point by `-J_v qd_v,ret`, so the real arm closes `x_v` at a rate
//! `g (1 - beta)` (`beta` the virtual joints' share of the direction), an outer-loop gain of
//! the cascade like `K`. Deep in the singular region `1 - beta` is small and the return fast
//! in `q_v` (`g` up to `0.5 / dt`); on the way out `g (1 - beta)` passes `K`, and a return faster
//! than the joint velocity loop behind the controller can follow rings (phase margin: a loop
//! gain of 12 times the velocity loop's bandwidth leaves under 10 degrees). So the return is
//! scaled, per step, so that `x_v` decays along itself at most at
//! [`VirtualRrcConfig::return_rate_cap`] (the velocity loop's bandwidth, as the experiments set
//! it; no cap by default): `rate = -(x_v . J_v qd_v,ret) / |x_v|^2`, factor `min(1, cap /
//! rate)`.
//!
//! **Offset virtual rotations.** As in [`crate::VirtualOsc`]: the virtual revolute joints
//! whose axis misses the control point ([`VirtualRrcConfig::rotation_only`]) count in the
//! feedback `J q_v` as a rotation about an axis through the control point (their columns'
//! position rows left out), so the error they absorb lands in orientation.

use crate::control::{
    self, ArmState, CommandKind, ControlOutput, Controller, Fault, RealNullSpace, SafeOutput,
    TaskGains, TaskTarget,
};
use crate::linalg::{self, Ldlt};
use crate::virtual_osc::VirtualState;
use crate::{KernelError, RELATIVE_PIVOT_TOLERANCE, Robot};

/// The weighting of the right inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting<const D: usize> {
    /// `W = M(q)`: dynamically consistent.
    Inertia,
    /// `W = diag(w)`, `w` by chain index, all > 0.
    Diagonal([f64; D]),
}

/// Immutable configuration of [`VirtualRrc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualRrcConfig<const N: usize, const D: usize, const M: usize> {
    /// Task gains: `kp` is the closed-loop rate `K` (1/s); `kv`, `motion`, `kf` are unused.
    pub gains: TaskGains<M>,
    /// Weighting of the inverse.
    pub weighting: Weighting<D>,
    /// Controller period (s).
    pub dt: f64,
    /// Null-space rate gain by chain index: `qd_0,i = -virtual_gain_i q_v,i` (virtual rows).
    pub virtual_gain: [f64; D],
    /// Whether the task error includes the virtual displacement `J q_v`.
    pub virtual_feedback: bool,
    /// Real-joint null-space terms (posture; joint limits).
    pub real_null: RealNullSpace<N>,
    /// Velocity limit per real joint.
    pub velocity_limit: [f64; N],
    /// Output on a fault (always a zero rate for velocity control).
    pub safe: SafeOutput,
    /// Relative pivot tolerance.
    pub pivot_tolerance: f64,
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Whether each chain joint is virtual.
    pub is_virtual: [bool; D],
    /// Cut the null-space rate, then scale the task rate, to stay within the velocity limits
    /// (module docs; default on). Off: clip joint by joint.
    pub limit_scaling: bool,
    /// Virtual joints whose displacement counts as a rotation about an axis through the
    /// control point (module docs; [`crate::virtual_osc::offset_rotations`]).
    pub rotation_only: [bool; D],
    /// [`Weighting::Inertia`] only: the virtual joints' diagonal entries of `M` times this
    /// factor (>= 1; 1, the default: `W = M`). A heavier virtual joint takes a smaller share
    /// `beta = 1 / (1 + sigma^2 w_v / w_r)` of a weak direction, and its null-space return
    /// acts at `g (1 - beta)`.
    pub virtual_weight: f64,
    /// The largest rate (1/s) at which the null-space return may take back the virtual
    /// displacement `J_v q_v` (module docs, **Return**): behind a joint velocity loop, that
    /// loop's bandwidth. Default infinite (no cap): the controller does not know the loop it
    /// runs behind.
    pub return_rate_cap: f64,
}

impl<const N: usize, const D: usize, const M: usize> VirtualRrcConfig<N, D, M> {
    /// Rate gain `k` (1/s) on all rows, inertia weighting, `virtual_gain = k_i / c_i` from the
    /// spec (0 where `c_i = 0`), limits from the spec.
    pub fn new<R: Robot<N, D, M>>(robot: &R, k: f64, dt: f64) -> Self {
        let info = robot.info();
        let mut virtual_gain = [0.0; D];
        for (k, vg) in virtual_gain.iter_mut().enumerate() {
            let c = info.virtual_damping[k];
            if info.is_virtual[k] && c > 0.0 {
                *vg = info.virtual_stiffness[k] / c;
            }
        }
        VirtualRrcConfig {
            gains: TaskGains::uniform(info, k, 0.0),
            weighting: Weighting::Inertia,
            dt,
            virtual_gain,
            virtual_feedback: true,
            real_null: RealNullSpace::off(info),
            velocity_limit: info.velocity_limit,
            safe: SafeOutput::Zero,
            pivot_tolerance: RELATIVE_PIVOT_TOLERANCE,
            real_index: info.real_index,
            is_virtual: info.is_virtual,
            limit_scaling: true,
            rotation_only: crate::virtual_osc::offset_rotations(robot),
            virtual_weight: 1.0,
            return_rate_cap: f64::INFINITY,
        }
    }
}

/// Caller-owned state of [`VirtualRrc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualRrcWorkspace<const D: usize, const M: usize> {
    /// The integrated virtual state (`qd` holds the last virtual rates).
    pub virtual_state: VirtualState<D>,
    /// Last augmented rate `qd` (`D`).
    pub qd: [f64; D],
    /// Last task error.
    pub error: [f64; M],
}

/// Resolved-rate control with virtual joints; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualRrc<const N: usize, const D: usize, const M: usize> {
    /// The configuration.
    pub config: VirtualRrcConfig<N, D, M>,
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M> for VirtualRrc<N, D, M> {
    type Workspace = VirtualRrcWorkspace<D, M>;

    fn workspace(&self) -> Self::Workspace {
        VirtualRrcWorkspace {
            virtual_state: VirtualState::default(),
            qd: [0.0; D],
            error: [0.0; M],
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
        let vs = &mut ws.virtual_state;
        if !linalg::all_finite(&vs.q) {
            *vs = VirtualState::default();
        }
        let q = &state.q;
        let j = robot.jacobian(q);
        let winv_jt = match c.weighting {
            Weighting::Inertia => match Ldlt::factor(&self.weight(robot, q), c.pivot_tolerance) {
                Ok(f) => f.solve_transposed(&j),
                Err(e) => {
                    let e = KernelError::NotPositiveDefinite { index: e.index };
                    return control::faulted(robot, kind, c.safe, q, Fault::Kernel(e));
                }
            },
            Weighting::Diagonal(w) => {
                let mut out = [[0.0; M]; D];
                for (k, row) in out.iter_mut().enumerate() {
                    let wk = w[k];
                    if !(wk > 0.0 && wk.is_finite()) {
                        let e = KernelError::NotPositiveDefinite { index: k };
                        return control::faulted(robot, kind, c.safe, q, Fault::Kernel(e));
                    }
                    for (i, x) in row.iter_mut().enumerate() {
                        *x = j[i][k] / wk;
                    }
                }
                out
            }
        };
        let inv = match control::weighted_inverse_from(&j, &winv_jt, c.pivot_tolerance) {
            Ok(inv) => inv,
            Err(e) => return control::faulted(robot, kind, c.safe, q, Fault::Kernel(e)),
        };
        let mut error = c.gains.pose_error(&robot.pose(q), target);
        if c.virtual_feedback {
            for (i, (e, row)) in error.iter_mut().zip(j.iter()).enumerate() {
                let position_row = c.gains.twist_index[i] < 3;
                for k in 0..D {
                    if !(position_row && c.rotation_only[k]) {
                        *e -= row[k] * vs.q[k];
                    }
                }
            }
        }
        let vel = c.gains.select(&target.velocity);
        let mut xd_star = [0.0; M];
        for i in 0..M {
            xd_star[i] = vel[i] + c.gains.kp[i] * error[i];
        }
        // qd_0 in two parts: the virtual return and the real-joint terms.
        let mut qd0_return = [0.0; D];
        for (k, x) in qd0_return.iter_mut().enumerate() {
            if c.is_virtual[k] {
                *x = -c.virtual_gain[k] * vs.q[k];
            }
        }
        let mut qd0_real = [0.0; D];
        for (i, &k) in c.real_index.iter().enumerate() {
            if let Some(x) = qd0_real.get_mut(k) {
                *x = c.real_null.term(i, state.q[i], 0.0);
            }
        }
        // qd = Jbar xd* + (qd_0 - Jbar J qd_0): the task part and the null-space part, the
        // return slowed to the rate cap (module docs).
        let qd_task = linalg::mat_vec(&inv.jbar, &xd_star);
        let project = |qd0: &[f64; D]| -> [f64; D] {
            let jbar_jqd0 = linalg::mat_vec(&inv.jbar, &linalg::mat_vec(&j, qd0));
            core::array::from_fn(|k| qd0[k] - jbar_jqd0[k])
        };
        let qd_return = project(&qd0_return);
        let qd_real = project(&qd0_real);
        let cap = return_scale(&j, &vs.q, &qd_return, &c.is_virtual, c.return_rate_cap);
        let qd_null: [f64; D] = core::array::from_fn(|k| cap * qd_return[k] + qd_real[k]);
        if !(linalg::all_finite(&qd_task) && linalg::all_finite(&qd_null)) {
            return control::faulted(robot, kind, c.safe, q, Fault::NonFiniteOutput);
        }
        let (s, r) = self.scales(&qd_task, &qd_null);
        let qd: [f64; D] = core::array::from_fn(|k| s * qd_task[k] + r * qd_null[k]);
        for k in 0..D {
            if c.is_virtual[k] {
                vs.qd[k] = qd[k];
                vs.q[k] += c.dt * qd[k];
            }
        }
        ws.qd = qd;
        ws.error = error;
        let raw = control::real_rows(&c.real_index, &qd);
        let binding: [bool; N] = core::array::from_fn(|i| {
            let l = c.velocity_limit[i];
            s < 1.0 && l.is_finite() && raw[i].abs() >= l * (1.0 - 1e-9)
        });
        control::finish_guarded(robot, kind, c.safe, q, raw, &c.velocity_limit, binding)
    }
}

/// The factor in `[0, 1]` on the projected virtual return `qd_ret` that keeps the rate at which
/// it takes back the virtual displacement `x_v = J_v q_v` (task space) at most `cap` (1/s):
/// `rate = -(x_v . J_v qd_ret_v) / |x_v|^2`, the decay rate of `x_v` along itself (the real
/// rows of `qd_ret` move the control point by `-J_v qd_ret_v`: the null-space motion moves
/// nothing in all). 1 when `x_v` is zero, the rate is within the cap, or the cap is not a
/// positive finite number.
fn return_scale<const D: usize, const M: usize>(
    j: &[[f64; D]; M],
    q_v: &[f64; D],
    qd_ret: &[f64; D],
    is_virtual: &[bool; D],
    cap: f64,
) -> f64 {
    if !(cap.is_finite() && cap > 0.0) {
        return 1.0;
    }
    let (mut xx, mut xv) = (0.0, 0.0);
    for row in j {
        let (mut x, mut v) = (0.0, 0.0);
        for k in 0..D {
            if is_virtual[k] {
                x += row[k] * q_v[k];
                v += row[k] * qd_ret[k];
            }
        }
        xx += x * x;
        xv += x * v;
    }
    let rate = -xv / xx;
    if xx > 0.0 && rate.is_finite() && rate > cap {
        cap / rate
    } else {
        1.0
    }
}

impl<const N: usize, const D: usize, const M: usize> VirtualRrc<N, D, M> {
    /// The inertia weighting: `M(q)` with the virtual diagonal times
    /// [`VirtualRrcConfig::virtual_weight`].
    fn weight<R: Robot<N, D, M>>(&self, robot: &R, q: &[f64; N]) -> [[f64; D]; D] {
        let c = &self.config;
        let mut w = robot.mass_matrix(q);
        if c.virtual_weight > 1.0 && c.virtual_weight.is_finite() {
            for k in 0..D {
                if c.is_virtual[k] {
                    w[k][k] *= c.virtual_weight;
                }
            }
        }
        w
    }

    /// `(s, r)` of the module docs: `(1, 1)` when the nominal rates fit or scaling is off.
    fn scales(&self, qd_task: &[f64; D], qd_null: &[f64; D]) -> (f64, f64) {
        let c = &self.config;
        if !c.limit_scaling {
            return (1.0, 1.0);
        }
        let task = control::real_rows(&c.real_index, qd_task);
        let null = control::real_rows(&c.real_index, qd_null);
        match crate::virtual_osc::largest_fitting(&task, &null, &c.velocity_limit) {
            Some(r) => (1.0, r),
            None => (
                crate::virtual_osc::largest_fitting(&[0.0; N], &task, &c.velocity_limit)
                    .unwrap_or(0.0),
                0.0,
            ),
        }
    }
}

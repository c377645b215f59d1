//! The operational-space law shared by [`crate::VirtualOsc`] (on the augmented model) and
//! [`crate::PlainOsc`] (on the real joints): Khatib 1987, unified motion/force control.
//!
//! With `K` joint-space dimensions (the augmented `D`, or the real `N`) and `M` task rows:
//! - `Lambda = (J M^-1 J^T)^-1` (`M x M`), `Jbar = M^-1 J^T Lambda` (`K x M`), Chang & Khatib 1995;
//! - motion rows: `f*_i = xdd_d,i + kv_i (xd_d,i - xd_i) + kp_i e_i`; force rows: `f*_i = -kv_i xd_i`
//!   (damping), `F_force,i = F_d,i + kf_i (F_d,i - F_measured,i)`;
//! - `F = Lambda f* + (I - Omega) F_force + mu + p`, `mu = Jbar^T b - Lambda Jdot qd`, `p = Jbar^T g`;
//! - `Gamma = J^T F + N^T Gamma_0`, `N^T Gamma_0 = Gamma_0 - J^T (Jbar^T Gamma_0)`.
//!
//! With `full_compensation` (the default of the controllers), `b + g` is also compensated in
//! the null space: `Gamma = J^T F + N^T (Gamma_0 + b + g)`, which simplifies (since
//! `J^T Jbar^T + N^T = I`) to `Gamma = J^T (Lambda (f* - Jdot qd) + (I - Omega) F_force) + b + g
//! + N^T Gamma_0`. The task-space behaviour is the same; the difference is that gravity does
//! not act in the null space. On the augmented model this matters: the literal form leaves
//! `N^T g` uncompensated, so the virtual vertical joint sags under the arm's weight until
//! `k q_v` balances it (3 cm on the shipped PUMA), and the real rows of `Gamma` carry that
//! error; with full compensation the real rows get exactly the real arm's `g_r`.

use crate::control::{ArmState, Inverse, TaskGains, TaskTarget};
use crate::linalg;
use crate::{OscStepInput, RobotInfo};

/// The operands of one evaluation of the law's core (the joint space `K`: the augmented `D`
/// or the real `N`), by reference: what both routes (the generated step and the runtime's
/// algebra) read besides the configuration.
#[derive(Clone, Copy)]
pub(crate) struct CoreArgs<'a, const N: usize, const K: usize> {
    /// The measured state (real joints).
    pub(crate) state: &'a ArmState<N>,
    /// The task target.
    pub(crate) target: &'a TaskTarget,
    /// Joint rates of the law's joint space.
    pub(crate) qd: &'a [f64; K],
    /// The virtual displacement fed back as `J q_v` (zeros: none).
    pub(crate) q_virtual: &'a [f64; K],
    /// Null-space torque `Gamma_0`.
    pub(crate) gamma0: &'a [f64; K],
}

impl<const N: usize, const K: usize> CoreArgs<'_, N, K> {
    /// The generated step's input for these operands, `gains` and `pivot_tolerance`, with the
    /// virtual joints' `virtual_weight` and `rotation_only` (ones and `false` for the plain
    /// step, which reads neither).
    #[inline]
    pub(crate) fn step_input<const M: usize>(
        &self,
        gains: &TaskGains<M>,
        pivot_tolerance: f64,
        virtual_weight: &[f64; K],
        rotation_only: &[bool; K],
    ) -> OscStepInput<N, K, M> {
        let t = self.target;
        OscStepInput {
            q: self.state.q,
            qd: *self.qd,
            q_virtual: *self.q_virtual,
            gamma0: *self.gamma0,
            position: t.position,
            rotation: t.rotation,
            velocity: gains.select(&t.velocity),
            acceleration: gains.select(&t.acceleration),
            force: force_rows(gains, t, &self.state.wrench),
            kp: gains.kp,
            kv: gains.kv,
            motion: gains.motion,
            virtual_weight: *virtual_weight,
            rotation_only: *rotation_only,
            pivot_tolerance,
        }
    }
}

/// Inputs of one OSC evaluation (all in the `K`-dimensional joint space of the law).
pub(crate) struct OscTerms<'a, const K: usize, const M: usize> {
    pub(crate) j: &'a [[f64; K]; M],
    pub(crate) inv: &'a Inverse<K, M>,
    pub(crate) b: &'a [f64; K],
    pub(crate) g: &'a [f64; K],
    pub(crate) jdot_qdot: &'a [f64; M],
    /// Task-row pose error.
    pub(crate) error: &'a [f64; M],
    /// Task-row velocity `J qd`.
    pub(crate) xd: &'a [f64; M],
    /// Null-space torque `Gamma_0`.
    pub(crate) gamma0: &'a [f64; K],
    /// Compensate `b + g` in joint space (see the module docs).
    pub(crate) full_compensation: bool,
}

/// `(Gamma, f*)` of the law above.
pub(crate) fn osc_torque<const K: usize, const M: usize>(
    gains: &TaskGains<M>,
    target: &TaskTarget,
    measured_wrench: &[f64; 6],
    t: &OscTerms<'_, K, M>,
) -> ([f64; K], [f64; M]) {
    let acc = gains.select(&target.acceleration);
    let vel = gains.select(&target.velocity);
    let wd = gains.select(&target.wrench);
    let wm = gains.select(measured_wrench);
    let mut f_star = [0.0; M];
    let mut f_force = [0.0; M];
    for i in 0..M {
        if gains.motion[i] {
            f_star[i] = acc[i] + gains.kv[i] * (vel[i] - t.xd[i]) + gains.kp[i] * t.error[i];
        } else {
            f_star[i] = -gains.kv[i] * t.xd[i];
            f_force[i] = wd[i] + gains.kf[i] * (wd[i] - wm[i]);
        }
    }
    let lf = linalg::mat_vec(&t.inv.lambda, &f_star);
    let (mu_b, p) = if t.full_compensation {
        ([0.0; M], [0.0; M])
    } else {
        (
            linalg::mat_t_vec(&t.inv.jbar, t.b),
            linalg::mat_t_vec(&t.inv.jbar, t.g),
        )
    };
    let l_jdq = linalg::mat_vec(&t.inv.lambda, t.jdot_qdot);
    let mut f = [0.0; M];
    for i in 0..M {
        f[i] = lf[i] + f_force[i] - l_jdq[i];
        if !t.full_compensation {
            f[i] += mu_b[i] + p[i];
        }
    }
    // Gamma = J^T (F - Jbar^T Gamma_0) + Gamma_0.
    let jbt_g0 = linalg::mat_t_vec(&t.inv.jbar, t.gamma0);
    let mut f_net = [0.0; M];
    for i in 0..M {
        f_net[i] = f[i] - jbt_g0[i];
    }
    let mut gamma = linalg::mat_t_vec(t.j, &f_net);
    for k in 0..K {
        gamma[k] += t.gamma0[k];
        if t.full_compensation {
            gamma[k] += t.b[k] + t.g[k];
        }
    }
    (gamma, f_star)
}

/// `F_force` on the task rows: `F_d + kf (F_d - F_measured)` on force rows, 0 on motion rows
/// (the term [`osc_torque`] adds after Lambda), for the generated step's input.
#[inline]
pub(crate) fn force_rows<const M: usize>(
    gains: &TaskGains<M>,
    target: &TaskTarget,
    measured_wrench: &[f64; 6],
) -> [f64; M] {
    let mut f = [0.0; M];
    // (Motion rows only, the usual case: no wrench is read.)
    if gains.motion.iter().all(|&m| m) {
        return f;
    }
    let wd = gains.select(&target.wrench);
    let wm = gains.select(measured_wrench);
    for i in 0..M {
        if !gains.motion[i] {
            f[i] = wd[i] + gains.kf[i] * (wd[i] - wm[i]);
        }
    }
    f
}

/// Whether the gains select the robot's own task rows (what a generated step computes its
/// pose error and Jacobian rows on).
pub(crate) fn rows_match<const N: usize, const D: usize, const M: usize>(
    gains: &TaskGains<M>,
    info: &RobotInfo<N, D, M>,
) -> bool {
    gains
        .twist_index
        .iter()
        .zip(info.task_rows.iter())
        .all(|(&i, r)| i == r.index())
}

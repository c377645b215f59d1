//! An optional task-space integral term for the torque controllers ([`crate::VirtualOsc`],
//! [`crate::PlainOsc`]): it removes the steady offset that model error (a plant whose masses,
//! inertias or friction differ from the controller's kernels) leaves behind a PD law, without
//! acting along a direction the real joints cannot move.
//!
//! It sits in front of the step: it reads the pose and the Jacobian at the measured `q`,
//! updates its state (in the caller's workspace) and adds a task acceleration to the commanded
//! `target.acceleration` (the feed-forward of the operational-space law, motion rows only), so
//! the law behind it is untouched, whatever computes it. With `f* = xdd_d + kv (xd_d - xd) +
//! kp e`, the added `a_I = ki z` turns PD into PID on each row: `z` is the integral of the
//! error the law acts on, the pose error `e = [p_d - p; log(R_d R^T)]` less the virtual
//! displacement `J q_v` for [`crate::VirtualOsc`] (integrating the raw pose error instead, the
//! term winds up along the weak direction while the virtual joints absorb the unreachable
//! error there: 3.7 mm on the wrist path with a perfect plant, against 0.11 mm without it).
//!
//! # Not along a lost direction
//!
//! With `J_r` the real columns of the task Jacobian and `J_r J_r^T = sum_k sigma_k^2 u_k u_k^T`
//! (the runtime's Jacobi eigen-solver, [`crate::linalg::jacobi_eigen`]), the weighted projector
//! `P = sum_k w(sigma_k) u_k u_k^T` keeps the directions the real joints can move:
//! `w(sigma) = 0` for `sigma <= sigma_lost` ([`TaskIntegral::lost_sigma`]), `1` from
//! `2 sigma_lost` on, a smooth cubic between (so that the term does not jump as a direction is
//! lost). Both the integration and the output go through it: `z += dt P e` and
//! `a_I = P (ki z)`. At a singular configuration the output has no component along the lost
//! direction `u_k` (the per-row clamp below can leave a share of `z` along it; the output's
//! projection removes that too); what was integrated along it before the singularity is kept and acts again
//! once the direction is regained. Away from singularities (every `sigma_k >= 2 sigma_lost`,
//! tested by an `L D L^T` of `J_r J_r^T - 4 sigma_lost^2 1`, about 100 operations) `P = 1`
//! and no eigen-decomposition runs. Otherwise the eigenvectors are warm-started from the last
//! step's (kept in [`IntegralState::basis`]): the sweeps run on `U^T (J_r J_r^T) U`, nearly
//! diagonal already, so about two sweeps suffice instead of five.
//!
//! # Anti-windup
//!
//! Conditional integration with a clamped state (Åström & Hägglund, *Advanced PID Control*,
//! ISA 2006, section 3.5, "Integrator windup": conditional integration and limiting the
//! integrator): the integration is frozen for a step after a step whose command saturated an
//! effort limit, was braked by the rate guard (both reported in `ControlOutput::saturated`) or
//! faulted, since a larger integral could not have been executed anyway; and the state is
//! clamped per row so that `|ki_i z_i| <= max_acceleration_i`, a bound on the term's
//! authority whatever the error does. No leak: a leak would leave a residual offset.
//!
//! # Faults
//!
//! A non-finite state or target: nothing is integrated or added (the step behind reports
//! [`Fault::NonFiniteInput`]); a non-finite pose, Jacobian or integral: the state is reset,
//! nothing is added, and [`IntegralState::fault`] says why. No allocation, no panic.

use crate::Robot;
use crate::control::{self, ArmState, ControlOutput, Fault, TaskGains, TaskTarget};
use crate::linalg::{self, Ldlt};

/// Configuration of the task-space integral term (off by default: see [`TaskIntegral::off`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskIntegral<const M: usize> {
    /// Whether the term acts at all. Off, the step is exactly the law without it.
    pub enabled: bool,
    /// Integral gain per task row (1/s^3: an acceleration per unit of integrated error,
    /// m/s^2 per m s). With `kp = 400`, `kv = 40` the closed loop `s^3 + kv s^2 + kp s + ki`
    /// is stable for `ki < kv kp = 16000`; `ki = 5000` (the experiments) keeps a margin of 3.2.
    pub ki: [f64; M],
    /// Clamp of the term per task row (m/s^2 or rad/s^2): `|ki_i z_i| <= max_acceleration_i`.
    pub max_acceleration: [f64; M],
    /// Singular values of `J_r` below this are lost directions (the term has no component
    /// along them); full weight from twice this on.
    pub lost_sigma: f64,
    /// Integration step (s): the controller period.
    pub dt: f64,
}

impl<const M: usize> TaskIntegral<M> {
    /// Off (the default of the controllers): no gain, no state change, nothing added.
    pub const fn off() -> Self {
        TaskIntegral {
            enabled: false,
            ki: [0.0; M],
            max_acceleration: [0.0; M],
            lost_sigma: DEFAULT_LOST_SIGMA,
            dt: 1e-3,
        }
    }

    /// On, with gain `ki` (1/s^3) and clamp `max_acceleration` on every row, lost directions
    /// below [`DEFAULT_LOST_SIGMA`], period `dt` (s).
    pub const fn new(ki: f64, max_acceleration: f64, dt: f64) -> Self {
        TaskIntegral {
            enabled: true,
            ki: [ki; M],
            max_acceleration: [max_acceleration; M],
            lost_sigma: DEFAULT_LOST_SIGMA,
            dt,
        }
    }
}

/// Default [`TaskIntegral::lost_sigma`]: the threshold below which the experiments count a
/// direction of `J_r` as lost (`vjoint::experiments::run::LOST_DIRECTION_SIGMA`).
pub const DEFAULT_LOST_SIGMA: f64 = 0.02;

/// Caller-owned state of the integral term (in the controller's workspace).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegralState<const M: usize> {
    /// The integrated, projected task error `z` (m s, rad s), task rows.
    pub z: [f64; M],
    /// The task acceleration added at the last step (task rows; `P (ki z)`).
    pub acceleration: [f64; M],
    /// Whether the next step's integration is frozen (the last command saturated, was braked
    /// or faulted).
    pub frozen: bool,
    /// Eigenvectors of `J_r J_r^T` at the last step (columns), the warm start of the next.
    pub basis: [[f64; M]; M],
    /// The weight `w(sigma_k)` of each column of `basis` at the last step.
    pub weight: [f64; M],
    /// Jacobi sweeps the last step's eigen-decomposition made (0: the fast path away from
    /// singularities; warm-started, about 2).
    pub sweeps: usize,
    /// Why the last step added nothing, if it could not compute the term.
    pub fault: Option<Fault>,
}

impl<const M: usize> Default for IntegralState<M> {
    fn default() -> Self {
        IntegralState {
            z: [0.0; M],
            acceleration: [0.0; M],
            frozen: false,
            basis: identity(),
            weight: [0.0; M],
            sweeps: 0,
            fault: None,
        }
    }
}

fn identity<const M: usize>() -> [[f64; M]; M] {
    let mut u = [[0.0; M]; M];
    for (k, row) in u.iter_mut().enumerate() {
        row[k] = 1.0;
    }
    u
}

/// `w(sigma)`: 0 up to `lost`, 1 from `2 lost`, the smooth cubic `3 s^2 - 2 s^3` between.
fn weight(sigma: f64, lost: f64) -> f64 {
    if !(sigma > lost) {
        return 0.0;
    }
    if !(lost > 0.0) || sigma >= 2.0 * lost {
        return 1.0;
    }
    let s = (sigma - lost) / lost;
    s * s * (3.0 - 2.0 * s)
}

/// `P v = sum_k w_k u_k (u_k . v)`, `u_k` the columns of `basis`.
fn project<const M: usize>(basis: &[[f64; M]; M], w: &[f64; M], v: &[f64; M]) -> [f64; M] {
    let along = linalg::mat_t_vec(basis, v);
    let mut out = [0.0; M];
    for k in 0..M {
        let c = w[k] * along[k];
        if c != 0.0 {
            for i in 0..M {
                out[i] += c * basis[i][k];
            }
        }
    }
    out
}

impl<const M: usize> TaskIntegral<M> {
    /// The projector's eigenvectors and weights at `J_r` (`M x N`), warm-started from
    /// `basis`, and the sweeps made; `None` if anything is non-finite. Fast path: when
    /// `J_r J_r^T - (2 sigma_lost)^2 1` has an `L D L^T` with positive pivots, every singular
    /// value is above `2 sigma_lost`, every weight is 1 and no eigen-decomposition is needed
    /// (`P = U U^T = 1` for the kept orthonormal `basis`).
    fn directions<const N: usize>(
        &self,
        j_r: &[[f64; N]; M],
        basis: &[[f64; M]; M],
    ) -> Option<([[f64; M]; M], [f64; M], usize)> {
        let a = linalg::mat_mat_t(j_r);
        if !linalg::all_finite_mat(&a) {
            return None;
        }
        let start = if linalg::all_finite_mat(basis) {
            *basis
        } else {
            identity()
        };
        let full = 4.0 * self.lost_sigma * self.lost_sigma;
        let mut shifted = a;
        for (k, row) in shifted.iter_mut().enumerate() {
            row[k] -= full;
        }
        if Ldlt::factor(&shifted, 0.0).is_ok() {
            return Some((start, [1.0; M], 0));
        }
        // B = U^T A U, nearly diagonal when U is the last step's eigenbasis.
        let mut b = linalg::mat_mul(&linalg::transpose(&start), &linalg::mat_mul(&a, &start));
        let mut w = [[0.0; M]; M];
        // Both slices hold M * M entries: the shape check cannot fail.
        let sweeps = linalg::jacobi_eigen_in_place(M, b.as_flattened_mut(), w.as_flattened_mut())
            .unwrap_or(linalg::JACOBI_MAX_SWEEPS);
        let mut lambda = [0.0; M];
        for (k, l) in lambda.iter_mut().enumerate() {
            *l = b[k][k];
        }
        let u = linalg::mat_mul(&start, &w);
        let mut weights = [0.0; M];
        for (wk, &l) in weights.iter_mut().zip(lambda.iter()) {
            *wk = weight(libm::sqrt(l.max(0.0)), self.lost_sigma);
        }
        (linalg::all_finite_mat(&u) && linalg::all_finite(&lambda)).then_some((u, weights, sweeps))
    }

    /// The target with the integral's task acceleration added (motion rows of `gains`), after
    /// updating `ist` from the measured `state`; `target` itself (a copy) when off or when the
    /// term cannot be computed (see the module docs). `real_index`: the chain index of each
    /// real joint, as in the controllers' configurations. `virtual_q`: the controller's
    /// virtual displacement by chain index (zero on real rows; all zero for [`crate::PlainOsc`]):
    /// the integrated error is the one the law acts on, `e - J q_v` (see
    /// [`crate::VirtualOsc`]), so that the term does not fight the virtual joints while they
    /// absorb an unreachable error; at rest `q_v` returns to 0 and it is the pose error.
    #[allow(clippy::too_many_arguments)]
    pub fn target<R, const N: usize, const D: usize>(
        &self,
        robot: &R,
        real_index: &[usize; N],
        gains: &TaskGains<M>,
        ist: &mut IntegralState<M>,
        state: &ArmState<N>,
        virtual_q: &[f64; D],
        target: &TaskTarget,
    ) -> TaskTarget
    where
        R: Robot<N, D, M>,
    {
        if !self.enabled {
            return *target;
        }
        if !control::inputs_finite(state, target) {
            ist.fault = Some(Fault::NonFiniteInput);
            return *target;
        }
        if !(linalg::all_finite(&ist.z) && self.dt.is_finite()) {
            *ist = IntegralState::default();
        }
        let pose = robot.pose(&state.q);
        let j = robot.jacobian(&state.q);
        let j_r = control::real_columns(real_index, &j);
        let mut error = gains.pose_error(&pose, target);
        let jq_v = linalg::mat_vec(&j, virtual_q);
        for (e, d) in error.iter_mut().zip(jq_v.iter()) {
            *e -= d;
        }
        let Some((basis, w, sweeps)) = self.directions(&j_r, &ist.basis) else {
            *ist = IntegralState {
                fault: Some(Fault::NonFiniteOutput),
                ..IntegralState::default()
            };
            return *target;
        };
        if !linalg::all_finite(&error) {
            *ist = IntegralState {
                fault: Some(Fault::NonFiniteOutput),
                ..IntegralState::default()
            };
            return *target;
        }
        let mut z = ist.z;
        if !ist.frozen {
            let pe = project(&basis, &w, &error);
            for i in 0..M {
                if gains.motion[i] {
                    z[i] += self.dt * pe[i];
                }
            }
        }
        let mut kz = [0.0; M];
        for i in 0..M {
            let (ki, cap) = (self.ki[i], self.max_acceleration[i]);
            if gains.motion[i] && ki != 0.0 && cap.is_finite() && cap > 0.0 {
                let bound = cap / libm::fabs(ki);
                z[i] = z[i].clamp(-bound, bound);
                kz[i] = ki * z[i];
            } else {
                z[i] = 0.0;
            }
        }
        let a = project(&basis, &w, &kz);
        if !(linalg::all_finite(&a) && linalg::all_finite(&z)) {
            *ist = IntegralState {
                fault: Some(Fault::NonFiniteOutput),
                ..IntegralState::default()
            };
            return *target;
        }
        *ist = IntegralState {
            z,
            acceleration: a,
            frozen: ist.frozen,
            basis,
            weight: w,
            sweeps,
            fault: None,
        };
        let mut out = *target;
        for (i, &k) in gains.twist_index.iter().enumerate() {
            if gains.motion[i]
                && let Some(x) = out.acceleration.get_mut(k)
            {
                *x += a[i];
            }
        }
        out
    }

    /// A controller's step behind the term, the one piece both torque controllers share:
    /// off, `core(ws, target)` as it is; on, [`TaskIntegral::target`] first (its state is
    /// `integral(ws)`), `core` on the target it returns, then [`TaskIntegral::observe`] of
    /// the output. `virtual_q` as in [`TaskIntegral::target`], read only when on.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn around<R, W, const N: usize, const D: usize>(
        &self,
        robot: &R,
        (real_index, gains): (&[usize; N], &TaskGains<M>),
        ws: &mut W,
        integral: impl Fn(&mut W) -> &mut IntegralState<M>,
        virtual_q: impl FnOnce(&W) -> [f64; D],
        state: &ArmState<N>,
        target: &TaskTarget,
        core: impl FnOnce(&mut W, &TaskTarget) -> ControlOutput<N>,
    ) -> ControlOutput<N>
    where
        R: Robot<N, D, M>,
    {
        if !self.enabled {
            return core(ws, target);
        }
        let qv = virtual_q(ws);
        let t = self.target(robot, real_index, gains, integral(ws), state, &qv, target);
        let out = core(ws, &t);
        self.observe(integral(ws), &out);
        out
    }

    /// After the step: freeze the next integration if `out` saturated (effort limit or rate
    /// guard) or faulted, release it otherwise.
    pub fn observe<const N: usize>(&self, ist: &mut IntegralState<M>, out: &ControlOutput<N>) {
        if self.enabled {
            ist.frozen = out.any_saturated() || out.fault.is_some();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_weight_is_zero_below_the_threshold_one_above_twice_and_continuous() {
        assert_eq!(weight(0.0, 0.02), 0.0);
        assert_eq!(weight(0.02, 0.02), 0.0);
        assert_eq!(weight(0.04, 0.02), 1.0);
        assert_eq!(weight(f64::NAN, 0.02), 0.0);
        assert!((weight(0.03, 0.02) - 0.5).abs() < 1e-15);
        let mut last = 0.0;
        for k in 0..=1000 {
            let w = weight(0.02 + 0.02 * k as f64 / 1000.0, 0.02);
            assert!(w >= last && w - last < 2e-3, "monotone, continuous");
            last = w;
        }
    }

    #[test]
    fn away_from_singularities_the_fast_path_keeps_every_direction() {
        // sigma = 1 and 0.05 > 2 * 0.02: the fast path; sigma = 0.039 < 0.04: the sweeps.
        let t = TaskIntegral::<2>::new(1.0, 1.0, 1e-3);
        let (cr, sr) = (libm::cos(0.4), libm::sin(0.4));
        let j = |s2: f64| -> [[f64; 3]; 2] { [[cr, -s2 * sr, 0.0], [sr, s2 * cr, 0.0]] };
        let (u, w, sweeps) = t.directions(&j(0.05), &identity()).unwrap();
        assert_eq!((u, w, sweeps), (identity(), [1.0; 2], 0));
        let (_, w, sweeps) = t.directions(&j(0.039), &identity()).unwrap();
        assert!(sweeps > 0);
        let mut w = w;
        w.sort_by(f64::total_cmp);
        assert!(w[0] > 0.9 && w[0] < 1.0 && w[1] == 1.0, "{w:?}");
    }

    #[test]
    fn the_warm_start_gives_the_cold_eigenvalues() {
        // J = R diag(1, 0.03) (columns 1, 2), R a rotation by 0.4: sigma = 1 and 0.03, the
        // second direction half-weighted (w(0.03) = 0.5 at the default threshold).
        let (cr, sr) = (libm::cos(0.4), libm::sin(0.4));
        let j: [[f64; 3]; 2] = [[cr, -0.03 * sr, 0.0], [sr, 0.03 * cr, 0.0]];
        let t = TaskIntegral::<2>::new(1.0, 1.0, 1e-3);
        let (u0, w0, _) = t.directions(&j, &identity()).unwrap();
        // A slightly rotated start.
        let (c, s) = (libm::cos(0.1), libm::sin(0.1));
        let (u1, w1, _) = t.directions(&j, &[[c, -s], [s, c]]).unwrap();
        let p = |u: &[[f64; 2]; 2], w: &[f64; 2], v: [f64; 2]| project(u, w, &v);
        for v in [[1.0, 0.0], [0.3, -2.0]] {
            let (a, b) = (p(&u0, &w0, v), p(&u1, &w1, v));
            // P = u1 u1^T + 0.5 u2 u2^T with u1, u2 the columns of R.
            let (d1, d2) = (cr * v[0] + sr * v[1], -sr * v[0] + cr * v[1]);
            let want = [d1 * cr - 0.5 * d2 * sr, d1 * sr + 0.5 * d2 * cr];
            for i in 0..2 {
                assert!((a[i] - want[i]).abs() < 1e-12, "{a:?} {want:?}");
                assert!((b[i] - want[i]).abs() < 1e-12, "{b:?} {want:?}");
            }
        }
    }
}

//! What every controller shares: the measured state, the desired task, the output with its
//! fault and saturation report, the [`Controller`] trait, per-row task gains, real-joint
//! null-space terms, and the helpers that pick the real joints out of an augmented model.

use crate::linalg::{self, Ldlt};
use crate::{KernelError, Robot, RobotInfo};

/// Measured state of the REAL arm (`N` joints), as the sensors report it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmState<const N: usize> {
    /// Joint positions (rad or m).
    pub q: [f64; N],
    /// Joint velocities.
    pub qd: [f64; N],
    /// Measured wrench at the control point, base frame, `[f; m]` (N, N m); only force rows
    /// of [`TaskGains::motion`] read it.
    pub wrench: [f64; 6],
}

impl<const N: usize> ArmState<N> {
    /// At rest at `q`, no contact wrench.
    pub fn at_rest(q: [f64; N]) -> Self {
        ArmState {
            q,
            qd: [0.0; N],
            wrench: [0.0; 6],
        }
    }

    /// [`linalg::finite_residue`] of every entry.
    #[inline]
    fn finite_residue(&self) -> f64 {
        linalg::finite_residue(&self.q)
            + linalg::finite_residue(&self.qd)
            + linalg::finite_residue(&self.wrench)
    }
}

/// The desired task at one instant, in the full 6-D twist space `[x y z rx ry rz]` (base
/// frame). A robot whose task has fewer rows reads the rows it has (`RobotInfo::task_rows`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskTarget {
    /// Desired control-point position (m).
    pub position: [f64; 3],
    /// Desired control-frame orientation (rotation matrix, base frame).
    pub rotation: [[f64; 3]; 3],
    /// Desired twist `[v; w]` (feed-forward velocity).
    pub velocity: [f64; 6],
    /// Desired twist rate `[a; alpha]` (feed-forward acceleration; torque controllers only).
    pub acceleration: [f64; 6],
    /// Desired wrench `[f; m]` on force rows (N, N m).
    pub wrench: [f64; 6],
}

impl TaskTarget {
    /// Hold a pose: `pose` is 4 x 4 homogeneous, zero velocity, acceleration and wrench.
    pub fn hold(pose: &[[f64; 4]; 4]) -> Self {
        let mut rotation = [[0.0; 3]; 3];
        let mut position = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                rotation[i][j] = pose[i][j];
            }
            position[i] = pose[i][3];
        }
        TaskTarget {
            position,
            rotation,
            velocity: [0.0; 6],
            acceleration: [0.0; 6],
            wrench: [0.0; 6],
        }
    }

    /// [`linalg::finite_residue`] of every entry.
    #[inline]
    fn finite_residue(&self) -> f64 {
        linalg::finite_residue(&self.position)
            + self
                .rotation
                .iter()
                .map(linalg::finite_residue)
                .sum::<f64>()
            + linalg::finite_residue(&self.velocity)
            + linalg::finite_residue(&self.acceleration)
            + linalg::finite_residue(&self.wrench)
    }
}

/// What kind of command a controller produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandKind {
    /// Joint torques (N m / N), straight to the motors.
    Torque,
    /// Joint rates (rad/s, m/s), for a joint-level velocity loop (see
    /// [`crate::JointVelocityLoop`]).
    Velocity,
}

/// Why a step did not produce its nominal command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// A state or target entry was NaN or infinite.
    NonFiniteInput,
    /// A kernel or a factorisation failed (a plain arm at an exact singularity gives
    /// [`KernelError::RankDeficient`]).
    Kernel(KernelError),
    /// The computed command was not finite (overflow near a singularity).
    NonFiniteOutput,
}

/// What a controller sends when a step faults (clipped to the spec's effort limits for
/// torques, velocity limits for rates, the clipped joints reported as saturated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SafeOutput {
    /// Zero torque / zero rate.
    Zero,
    /// Torque controllers: the gravity torques of the real joints (if `q` is finite; zero
    /// otherwise), within the effort limits. Velocity controllers: zero rate.
    #[default]
    GravityCompensation,
}

/// One step's result. `command` holds real-joint torques or rates (after saturation),
/// `raw` the same before saturation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<const N: usize> {
    /// Torques or rates, see `kind`.
    pub kind: CommandKind,
    /// The command to send (saturated), real joints in joint order.
    pub command: [f64; N],
    /// The command before saturation (on a fault: the safe output before it was clipped).
    pub raw: [f64; N],
    /// Per joint: whether `command` was clipped to its effort/velocity limit.
    pub saturated: [bool; N],
    /// Why the nominal command could not be produced; `command` is then the safe output,
    /// clipped to the limits like any command.
    pub fault: Option<Fault>,
}

impl<const N: usize> ControlOutput<N> {
    /// Whether any joint saturated.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}

/// A controller: an immutable configuration (`self`) run against a caller-owned workspace.
///
/// `N` real joints, `D` augmented chain, `M` task rows; `R` any [`Robot`] with those sizes (the
/// generated kernels or `vjoint_sim::ReferenceRobot`). `step` never allocates and never panics.
pub trait Controller<const N: usize, const D: usize, const M: usize> {
    /// Caller-owned mutable state (virtual joint state, inner-loop references, diagnostics).
    type Workspace;
    /// A fresh workspace (virtual state at zero).
    fn workspace(&self) -> Self::Workspace;
    /// Torque or velocity.
    fn kind(&self) -> CommandKind;
    /// One control period.
    fn step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        ws: &mut Self::Workspace,
        state: &ArmState<N>,
        target: &TaskTarget,
    ) -> ControlOutput<N>;
}

/// Per-task-row gains and the motion/force selection of unified control (Khatib 1987).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskGains<const M: usize> {
    /// Index in the 6-D twist of each task row (`RobotInfo::task_rows`, [`crate::TwistRow::index`]).
    pub twist_index: [usize; M],
    /// Proportional gain per row (1/s^2 for torque control, 1/s for velocity control).
    pub kp: [f64; M],
    /// Velocity gain per row (1/s; torque control only).
    pub kv: [f64; M],
    /// Selection `Omega`: `true` = motion-controlled row, `false` = force-controlled row.
    pub motion: [bool; M],
    /// Force-error gain per force row (dimensionless): `F = F_d + kf (F_d - F_measured)`.
    pub kf: [f64; M],
}

impl<const M: usize> TaskGains<M> {
    /// Gains `kp`, `kv` on every row, all rows motion-controlled, `kf = 0`.
    pub fn uniform<const N: usize, const D: usize>(
        info: &RobotInfo<N, D, M>,
        kp: f64,
        kv: f64,
    ) -> Self {
        TaskGains {
            twist_index: info.task_rows.map(|r| r.index()),
            kp: [kp; M],
            kv: [kv; M],
            motion: [true; M],
            kf: [0.0; M],
        }
    }

    /// The task rows of a 6-D vector.
    pub fn select(&self, v6: &[f64; 6]) -> [f64; M] {
        let mut out = [0.0; M];
        for (o, &i) in out.iter_mut().zip(self.twist_index.iter()) {
            *o = v6.get(i).copied().unwrap_or(0.0);
        }
        out
    }

    /// 6-D pose error `[p_d - p; log(R_d R^T)]` at `pose` (4 x 4), restricted to the task rows.
    pub fn pose_error(&self, pose: &[[f64; 4]; 4], target: &TaskTarget) -> [f64; M] {
        let mut r = [[0.0; 3]; 3];
        let mut e = [0.0; 6];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = pose[i][j];
            }
            e[i] = target.position[i] - pose[i][3];
        }
        let eo = linalg::orientation_error(&target.rotation, &r);
        e[3] = eo[0];
        e[4] = eo[1];
        e[5] = eo[2];
        self.select(&e)
    }
}

/// Optional null-space terms on the REAL joints, added to `Gamma_0` (torque) or `qd_0`
/// (velocity) and projected like the virtual-joint potential:
/// - posture: `-kp_posture (q - q_rest) - kd_posture qd` (the `qd` term only in torque control);
/// - joint limits: `-k_limit * dV_l/dq`, `V_l = 1/2 sum (q - (upper - margin))^2` over joints
///   past `upper - margin` (and symmetrically at the lower limit): zero inside the safe band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealNullSpace<const N: usize> {
    /// Rest posture.
    pub q_rest: [f64; N],
    /// Posture stiffness per joint (0: off).
    pub kp_posture: [f64; N],
    /// Posture damping per joint (torque control).
    pub kd_posture: [f64; N],
    /// Joint-limit gain (0: off).
    pub k_limit: f64,
    /// Width of the band below each limit where the limit term acts (rad or m).
    pub limit_margin: f64,
    /// Lower limits (from the spec).
    pub lower: [f64; N],
    /// Upper limits (from the spec).
    pub upper: [f64; N],
}

impl<const N: usize> RealNullSpace<N> {
    /// All terms off; limits from `info`.
    pub fn off<const D: usize, const M: usize>(info: &RobotInfo<N, D, M>) -> Self {
        RealNullSpace {
            q_rest: [0.0; N],
            kp_posture: [0.0; N],
            kd_posture: [0.0; N],
            k_limit: 0.0,
            limit_margin: 0.1,
            lower: info.position_lower,
            upper: info.position_upper,
        }
    }

    /// The term for real joint `i` at `q`, `qd` (pass `qd = 0` for velocity control).
    pub fn term(&self, i: usize, q: f64, qd: f64) -> f64 {
        let get = |a: &[f64; N]| a.get(i).copied().unwrap_or(0.0);
        let t = -get(&self.kp_posture) * (q - get(&self.q_rest)) - get(&self.kd_posture) * qd;
        self.with_limit(t, q, get(&self.lower), get(&self.upper))
    }

    /// [`RealNullSpace::term`] of every real joint at once (the same numbers), the
    /// joint-limit test skipped when its gain is 0.
    pub fn terms(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        let mut t: [f64; N] = core::array::from_fn(|i| {
            -self.kp_posture[i] * (q[i] - self.q_rest[i]) - self.kd_posture[i] * qd[i]
        });
        if self.k_limit != 0.0 {
            for (i, t) in t.iter_mut().enumerate() {
                *t = self.with_limit(*t, q[i], self.lower[i], self.upper[i]);
            }
        }
        t
    }

    /// `t` with the joint-limit term of a joint at `q` within `[lower, upper]`.
    #[inline]
    fn with_limit(&self, mut t: f64, q: f64, lower: f64, upper: f64) -> f64 {
        if self.k_limit != 0.0 {
            let hi = upper - self.limit_margin;
            let lo = lower + self.limit_margin;
            if q > hi && hi.is_finite() {
                t -= self.k_limit * (q - hi);
            } else if q < lo && lo.is_finite() {
                t -= self.k_limit * (q - lo);
            }
        }
        t
    }
}

/// Clip `raw` to `+-limit` per joint (a non-finite or non-positive limit means none).
pub(crate) fn saturate<const N: usize>(raw: &[f64; N], limit: &[f64; N]) -> ([f64; N], [bool; N]) {
    let mut out = *raw;
    let mut sat = [false; N];
    // Branch-free per joint (`&`, not `&&`): `|x| > l > 0` makes `x` non-zero, so `l` with
    // `x`'s sign is the limit on its side. (`l` finite needs no test of its own: no `|x|`
    // exceeds `+inf`, and `-inf` and NaN fail `l > 0`.)
    for ((o, s), &l) in out.iter_mut().zip(sat.iter_mut()).zip(limit.iter()) {
        let over = (l > 0.0) & (libm::fabs(*o) > l);
        *o = if over { l.copysign(*o) } else { *o };
        *s = over;
    }
    (out, sat)
}

/// Output of a faulted step: the configured safe output, clipped like any command to the
/// spec's limits (effort limits for torques, velocity limits for rates; the clipped joints are
/// reported as saturated, `raw` holds the safe output before clipping).
pub(crate) fn faulted<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    kind: CommandKind,
    safe: SafeOutput,
    q: &[f64; N],
    fault: Fault,
) -> ControlOutput<N> {
    let info = robot.info();
    let mut raw = [0.0; N];
    if kind == CommandKind::Torque
        && safe == SafeOutput::GravityCompensation
        && linalg::all_finite(q)
    {
        let g = robot.gravity(q);
        let real = real_rows(&info.real_index, &g);
        if linalg::all_finite(&real) {
            raw = real;
        }
    }
    let limit = match kind {
        CommandKind::Torque => &info.effort_limit,
        CommandKind::Velocity => &info.velocity_limit,
    };
    let (command, saturated) = saturate(&raw, limit);
    ControlOutput {
        kind,
        command,
        raw,
        saturated,
        fault: Some(fault),
    }
}

/// Successful output: saturate `raw` against `limit`; a non-finite `raw` is a fault.
pub(crate) fn finish<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    kind: CommandKind,
    safe: SafeOutput,
    q: &[f64; N],
    raw: [f64; N],
    limit: &[f64; N],
) -> ControlOutput<N> {
    finish_guarded(robot, kind, safe, q, raw, limit, [false; N])
}

/// [`finish`] with joints already flagged (a rate guard acted on them).
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish_guarded<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    kind: CommandKind,
    safe: SafeOutput,
    q: &[f64; N],
    raw: [f64; N],
    limit: &[f64; N],
    flagged: [bool; N],
) -> ControlOutput<N> {
    if !linalg::all_finite(&raw) {
        return faulted(robot, kind, safe, q, Fault::NonFiniteOutput);
    }
    let (command, mut saturated) = saturate(&raw, limit);
    for (s, f) in saturated.iter_mut().zip(flagged) {
        *s |= f;
    }
    ControlOutput {
        kind,
        command,
        raw,
        saturated,
        fault: None,
    }
}

/// Joint-rate guard of the torque controllers: the spec's velocity limits applied as braking.
///
/// A torque controller cannot clip a rate directly; above `onset * limit` it adds
/// `-inertia_i * gain * (|qd_i| - onset * limit_i) sign(qd_i)` to joint `i` (the joint's own
/// diagonal inertia, so the deceleration is `gain` per unit of excess rate whatever the joint)
/// and reports the joint as saturated. Inside `onset * limit` it does nothing.
///
/// [`RateGuard::from_limits`] is the torque controllers' default; the joint velocity loop behind
/// the rate controllers (which clip their commands to the limits already) uses
/// [`RateGuard::at_limits`], braking only near the limits themselves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateGuard<const N: usize> {
    /// Velocity limit per real joint (infinite: no guard on that joint).
    pub limit: [f64; N],
    /// Fraction of the limit where braking starts.
    pub onset: f64,
    /// Braking rate (1/s).
    pub gain: f64,
}

impl<const N: usize> RateGuard<N> {
    /// The spec's velocity limits, braking from half of them at 400 1/s: a soft-limit band
    /// wide enough that a torque controller, whose braking is itself bounded by the effort
    /// limits, stops a joint at its limit (the 10^6-step soak: peak 1.01x with these; 1.06x
    /// braking from 60 %, 1.57x from 80 % at 200 1/s, 3.6x with no guard).
    pub fn from_limits(limit: [f64; N]) -> Self {
        RateGuard {
            limit,
            onset: 0.5,
            gain: 400.0,
        }
    }

    /// The spec's velocity limits, braking from 90 % of them at 400 1/s (for a loop whose
    /// commands are already clipped to the limits).
    pub fn at_limits(limit: [f64; N]) -> Self {
        RateGuard {
            limit,
            onset: 0.9,
            gain: 400.0,
        }
    }

    /// No guard.
    pub fn off() -> Self {
        RateGuard {
            limit: [f64::INFINITY; N],
            onset: 1.0,
            gain: 0.0,
        }
    }

    /// Add the braking torques to `tau`; returns which joints were braked.
    pub fn apply(&self, tau: &mut [f64; N], qd: &[f64; N], inertia: &[f64; N]) -> [bool; N] {
        let mut braked = [false; N];
        for i in 0..N {
            let threshold = self.onset * self.limit[i];
            let excess = qd[i].abs() - threshold;
            // (`threshold` finite without a test of its own: an infinite limit leaves no
            // excess, a NaN one fails the comparison; only `-inf` needs one.)
            if (excess > 0.0) & (threshold > f64::NEG_INFINITY) {
                tau[i] -= inertia[i] * self.gain * excess * qd[i].signum();
                braked[i] = true;
            }
        }
        braked
    }
}

/// Input check shared by all controllers.
pub(crate) fn inputs_finite<const N: usize>(state: &ArmState<N>, target: &TaskTarget) -> bool {
    state.finite_residue() + target.finite_residue() == 0.0
}

/// The real rows of an augmented vector (`D`), real joint order.
pub fn real_rows<const N: usize, const D: usize>(
    real_index: &[usize; N],
    v: &[f64; D],
) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, &k) in out.iter_mut().zip(real_index.iter()) {
        *o = v.get(k).copied().unwrap_or(0.0);
    }
    out
}

/// Augmented vector (`D`) from real values, virtual entries from `virtual_values` (its real
/// entries are overwritten).
pub fn augment<const N: usize, const D: usize>(
    real_index: &[usize; N],
    real: &[f64; N],
    virtual_values: &[f64; D],
) -> [f64; D] {
    let mut out = *virtual_values;
    for (&k, &x) in real_index.iter().zip(real.iter()) {
        if let Some(o) = out.get_mut(k) {
            *o = x;
        }
    }
    out
}

/// The real columns of an augmented Jacobian (`M x D` to `M x N`).
pub fn real_columns<const N: usize, const D: usize, const M: usize>(
    real_index: &[usize; N],
    j: &[[f64; D]; M],
) -> [[f64; N]; M] {
    let mut out = [[0.0; N]; M];
    for (orow, jrow) in out.iter_mut().zip(j.iter()) {
        *orow = real_rows(real_index, jrow);
    }
    out
}

/// The real-real block of an augmented mass matrix (`D x D` to `N x N`): the real arm's mass
/// matrix, since virtual joints sit at zero.
pub fn real_block<const N: usize, const D: usize>(
    real_index: &[usize; N],
    m: &[[f64; D]; D],
) -> [[f64; N]; N] {
    let mut out = [[0.0; N]; N];
    for (orow, &k) in out.iter_mut().zip(real_index.iter()) {
        if let Some(mrow) = m.get(k) {
            *orow = real_rows(real_index, mrow);
        }
    }
    out
}

/// `M^-1 J^T` (`D x M`) and `Lambda = (J M^-1 J^T)^-1` (`M x M`) by two `L D L^T` solves;
/// `jbar = M^-1 J^T Lambda` (`D x M`). Works for any weight `W` in place of `M` (the weighted
/// inverse `W^-1 J^T (J W^-1 J^T)^-1` of resolved-rate control). Chang & Khatib 1995.
pub(crate) struct Inverse<const D: usize, const M: usize> {
    pub(crate) lambda: [[f64; M]; M],
    pub(crate) jbar: [[f64; M]; D],
}

/// Weighted right inverse of `j` (`M x D`) given `W^-1 J^T` (`D x M`).
pub(crate) fn weighted_inverse_from<const D: usize, const M: usize>(
    j: &[[f64; D]; M],
    winv_jt: &[[f64; M]; D],
    tolerance: f64,
) -> Result<Inverse<D, M>, KernelError> {
    let a = linalg::mat_mul(j, winv_jt);
    let f = Ldlt::factor(&a, tolerance).map_err(|e| KernelError::RankDeficient { row: e.index })?;
    let lambda = f.inverse();
    let jbar = linalg::mat_mul(winv_jt, &lambda);
    Ok(Inverse { lambda, jbar })
}

/// Dynamically consistent inverse: factor `m` (`D x D`) and form `M^-1 J^T`, `Lambda`, `Jbar`.
pub(crate) fn dynamically_consistent<const D: usize, const M: usize>(
    j: &[[f64; D]; M],
    m: &[[f64; D]; D],
    tolerance: f64,
) -> Result<(Ldlt<D>, Inverse<D, M>), KernelError> {
    let fm = Ldlt::factor(m, tolerance)
        .map_err(|e| KernelError::NotPositiveDefinite { index: e.index })?;
    let minv_jt = fm.solve_transposed(j);
    let inv = weighted_inverse_from(j, &minv_jt, tolerance)?;
    Ok((fm, inv))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TwistRow;

    #[test]
    fn the_null_space_terms_of_every_joint_are_the_per_joint_terms() {
        let mut ns = RealNullSpace {
            q_rest: [0.1, -0.2, 0.3],
            kp_posture: [2.0, 0.0, 5.0],
            kd_posture: [0.5, 1.5, 0.0],
            k_limit: 0.0,
            limit_margin: 0.1,
            lower: [-1.0, f64::NEG_INFINITY, -2.0],
            upper: [1.0, f64::INFINITY, 2.0],
        };
        let (q, qd) = ([0.95, 7.0, -1.97], [0.3, -0.4, 0.2]);
        for k_limit in [0.0, 40.0] {
            ns.k_limit = k_limit;
            let each: [f64; 3] = core::array::from_fn(|i| ns.term(i, q[i], qd[i]));
            assert_eq!(ns.terms(&q, &qd), each, "k_limit {k_limit}");
        }
        // By hand, joint 0 past `upper - margin = 0.9`: -2 (0.95 - 0.1) - 0.5 0.3 - 40 (0.05).
        let t0 = ns.terms(&q, &qd)[0];
        assert!(
            (t0 - (-2.0 * 0.85 - 0.15 - 40.0 * 0.05)).abs() < 1e-12,
            "{t0}"
        );
    }

    #[test]
    fn saturation_clips_to_the_limit_on_each_side_and_ignores_non_limits() {
        let raw = [3.0, -3.0, 0.5, 9.0, -9.0, 9.0];
        let limit = [2.0, 2.0, 2.0, f64::INFINITY, f64::NAN, 0.0];
        let (out, sat) = saturate(&raw, &limit);
        assert_eq!(out, [2.0, -2.0, 0.5, 9.0, -9.0, 9.0]);
        assert_eq!(sat, [true, true, false, false, false, false]);
    }

    #[test]
    fn uniform_gains_select_the_typed_task_rows() {
        let info: RobotInfo<1, 1, 2> = RobotInfo {
            name: "t",
            joint_names: ["q1"],
            is_virtual: [false],
            real_index: [0],
            task_rows: [TwistRow::Y, TwistRow::Rz],
            gravity: [0.0; 3],
            virtual_stiffness: [0.0],
            virtual_damping: [0.0],
            velocity_limit: [1.0],
            effort_limit: [1.0],
            position_lower: [-1.0],
            position_upper: [1.0],
        };
        let gains = TaskGains::uniform(&info, 4.0, 2.0);
        assert_eq!(gains.twist_index, [1, 5]);
        assert_eq!(
            gains.select(&[10.0, 11.0, 12.0, 13.0, 14.0, 15.0]),
            [11.0, 15.0]
        );
        assert_eq!(
            (gains.kp, gains.kv, gains.motion),
            ([4.0; 2], [2.0; 2], [true; 2])
        );
    }
}

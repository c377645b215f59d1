//! Reachability of a scenario's path on the real arm, before any run: a path that leaves the
//! workspace or the joint limits is the file's mistake, reported as such, not a controller
//! that "diverges".
//!
//! The path is followed by continuation: from the start configuration, each sample's pose is
//! solved by damped least squares (Levenberg-Marquardt) from the previous sample's solution,
//!
//! `dq = J^T (J J^T + lambda I)^-1 e`, `q <- clamp(q + dq)` if it lowers `|e|`, else `lambda *= 10`,
//!
//! on the task rows of the real arm (virtual joints removed), each joint clamped to its position
//! limits where the spec has them (projected Levenberg-Marquardt; Nocedal & Wright, *Numerical
//! Optimization*, 2nd ed., section 10.3). The accept-or-damp rule makes `|e|` fall monotonically,
//! so where a pose is out of reach the iteration settles on the nearest pose the arm reaches
//! from there (a local minimum of the task error): its distance is what the message reports.
//! The samples are at most [`STEP_LENGTH`] of path and [`STEP_ANGLE`] of turn apart (at least
//! [`MIN_SAMPLES`], at most [`MAX_SAMPLES`] per segment), so consecutive solutions are close
//! and the continuation keeps the branch the arm is on, as a tracking controller would.

use vjoint_runtime::linalg::{Ldlt, mat_mat_t, mat_t_vec};
use vjoint_runtime::{Robot, TaskGains, TaskTarget};

use crate::robots::RobotJob;
use crate::trajectory::TaskPath;

/// Largest task error (norm over the task rows: m and rad) at which a sample counts as reached:
/// a millimetre, far below any path's scale and far above the solver's residual (1e-10).
pub const REACH_TOLERANCE: f64 = 1e-3;
/// Most path length between two samples (m).
pub const STEP_LENGTH: f64 = 0.01;
/// Most turn between two samples (rad).
pub const STEP_ANGLE: f64 = 0.02;
/// Fewest samples per segment.
pub const MIN_SAMPLES: usize = 8;
/// Most samples per segment (a 2.5 m segment at 1 cm).
pub const MAX_SAMPLES: usize = 256;
/// Most solver iterations per sample (warm-started samples take 2-5).
const MAX_ITERATIONS: usize = 60;

/// Where the path leaves what the arm reaches.
#[derive(Clone, Debug, PartialEq)]
pub struct Unreachable {
    /// The segment (index into the path).
    pub segment: usize,
    /// How far along the segment, as a fraction of its duration (0..=1).
    pub fraction: f64,
    /// The scenario time of that pose (s).
    pub t: f64,
    /// Distance of the position from the nearest position reached there (m).
    pub position_gap: f64,
    /// Angle between the orientation and the nearest one reached there (rad; 0 without
    /// orientation rows).
    pub orientation_gap: f64,
    /// The joints at a position limit in the nearest configuration (spec order), when the
    /// limits are what stops the arm.
    pub at_limits: Vec<usize>,
}

/// The job: follow `path` from `q0` on the real arm (see the module docs).
pub struct PathReach<'a> {
    /// The path.
    pub path: &'a TaskPath,
    /// The start configuration (real joints, spec order).
    pub q0: &'a [f64],
}

impl RobotJob for PathReach<'_> {
    type Output = Result<(), Unreachable>;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Self::Output
    where
        R: Robot<N, D, M>,
    {
        let info = robot.info();
        let solver = Solver {
            robot,
            gains: TaskGains::uniform(info, 1.0, 1.0),
            lower: info.position_lower,
            upper: info.position_upper,
        };
        let mut q = [0.0; N];
        for (o, &x) in q.iter_mut().zip(self.q0) {
            *o = x;
        }
        let mut t0 = 0.0;
        for (k, seg) in self.path.segments.iter().enumerate() {
            let duration = seg.path.duration();
            let by_length = seg.path.length() / STEP_LENGTH;
            let by_angle = seg.turn.angle.abs() / STEP_ANGLE;
            let n = (by_length.max(by_angle).ceil() as usize).clamp(MIN_SAMPLES, MAX_SAMPLES);
            for i in 1..=n {
                let fraction = i as f64 / n as f64;
                let target = seg.target(fraction * duration);
                let e = solver.solve(&target, &mut q);
                if norm(&e) > REACH_TOLERANCE {
                    let (position_gap, orientation_gap) = split(&e, info);
                    let at_limits = (0..N)
                        .filter(|&j| q[j] <= solver.lower[j] || q[j] >= solver.upper[j])
                        .collect();
                    return Err(Unreachable {
                        segment: k,
                        fraction,
                        t: t0 + fraction * duration,
                        position_gap,
                        orientation_gap,
                        at_limits,
                    });
                }
            }
            t0 += duration;
        }
        Ok(())
    }
}

/// Projected Levenberg-Marquardt on the task rows, within the position limits.
struct Solver<'r, R, const N: usize, const M: usize> {
    robot: &'r R,
    gains: TaskGains<M>,
    lower: [f64; N],
    upper: [f64; N],
}

impl<R, const N: usize, const M: usize> Solver<'_, R, N, M> {
    /// Move `q` towards `target`; returns the task error left.
    fn solve<const D: usize>(&self, target: &TaskTarget, q: &mut [f64; N]) -> [f64; M]
    where
        R: Robot<N, D, M>,
    {
        let info = self.robot.info();
        let mut e = self.gains.pose_error(&self.robot.pose(q), target);
        let mut lambda = 1e-6;
        for _ in 0..MAX_ITERATIONS {
            if norm(&e) < 1e-10 || lambda > 1e6 {
                break;
            }
            let jac = self.robot.jacobian(q);
            let mut j = [[0.0; N]; M];
            for (row, full) in j.iter_mut().zip(&jac) {
                for (o, &c) in row.iter_mut().zip(&info.real_index) {
                    *o = full[c];
                }
            }
            let mut a = mat_mat_t(&j);
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += lambda;
            }
            let Ok(f) = Ldlt::factor(&a, 0.0) else {
                lambda *= 10.0;
                continue;
            };
            let dq = mat_t_vec(&j, &f.solve(&e));
            let mut trial = *q;
            for i in 0..N {
                // max/min, not clamp: no panic whatever the limits hold.
                trial[i] = (q[i] + dq[i]).max(self.lower[i]).min(self.upper[i]);
            }
            let e_trial = self.gains.pose_error(&self.robot.pose(&trial), target);
            if norm(&e_trial) < norm(&e) {
                *q = trial;
                e = e_trial;
                lambda = (lambda * 0.1).max(1e-12);
            } else {
                lambda *= 10.0;
            }
        }
        e
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The position and orientation parts of a task error.
fn split<const N: usize, const D: usize, const M: usize>(
    e: &[f64; M],
    info: &vjoint_runtime::RobotInfo<N, D, M>,
) -> (f64, f64) {
    let (mut p, mut o) = (0.0, 0.0);
    for (x, row) in e.iter().zip(&info.task_rows) {
        if row.index() < 3 {
            p += x * x;
        } else {
            o += x * x;
        }
    }
    (p.sqrt(), o.sqrt())
}

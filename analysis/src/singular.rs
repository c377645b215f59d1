//! Singular families of the real arm: found numerically with bounded work, clustered, named.
//!
//! # Method
//!
//! The real task Jacobian `J(q)` (task rows x real joints) loses rank where its smallest
//! singular value `sigma(q)` (the `min(m, n)`-th) is zero. For a square Jacobian `det J` is a
//! product of one factor per *family* (PUMA: `s5 (d4 c3 - a3 s3) (a2 c2 + d4 s23 + a3 c23)`);
//! each factor depends on only some of the joints. The analysis recovers that structure
//! numerically, so it also works for redundant arms and position-only tasks:
//!
//! 1. **Search** (bounded): from seeded random starts inside the position limits, a
//!    Newton projection onto `sigma = 0`: `dq = -sigma g / |g|^2` with the analytic derivative
//!    of a simple singular value, `g_i = u^T (dJ/dq_i) v` (`u`, `v` the singular vectors;
//!    `dJ/dq_i` by central differences of the reference Jacobian), a backtracking line search
//!    and a trust region of 0.5 per step. A redundant arm (fewer task rows than joints) loses
//!    rank on sets of codimension two or more, where `sigma` is a narrow cone and that step
//!    crawls: there the step is first the minimum-norm Gauss-Newton step that zeroes the
//!    linearised rank residual `J^T u` (all its components at once; the same differences give
//!    its derivative), with the Newton step as the fallback. Each start stops on the
//!    *objective*: converged when `sigma <= 1e-12 scale`, stalled when `sigma` fell by less
//!    than 1 % over the last five iterations, or out of iterations
//!    ([`SearchOptions::max_iterations`]); a start that gives up is recorded with what it did
//!    ([`GiveUp`]). The projection goes to the nearest zero set, not to the widest basin, so
//!    random starts reach every family.
//! 2. **Cluster** by dependency: at each singular point, joint `i` belongs to the family's
//!    condition if moving `q_i` alone by two finite amounts (0.37 and -0.61 rad, or 0.11 and
//!    -0.17 m) leaves the arm non-singular; a factor that does not contain `q_i` stays zero
//!    whatever `q_i` does. Points with the same set of joints form one family. A group whose
//!    joints are a strict subset of another group's, and whose points share that group's
//!    pinned joints (below), is merged into it (the dependency test missed a joint there).
//! 3. **Name**: a family depending on one revolute joint is scanned over a full turn of that
//!    joint; roots `pi` apart make the condition `sin(q_i - phi) = 0`, printed as `s5 = 0`,
//!    `c3 = 0`, or with the DH lengths whose ratio gives `phi` (`d4 c3 - a3 s3 = 0`). In a
//!    family of several joints, a joint that every point (at least two) holds at one value,
//!    modulo pi, is *pinned*: its part of the condition is `s2 = 0` (with "the axes of q1 and
//!    q3 aligned" where its neighbours' axes are parallel: label `alignment`), `c5 = 0`, or
//!    `q4 = v` (with "the arm stretched at q4" where the distance between two frame origins
//!    on either side is extremal in `q4`: label `elbow`). The joints left are described
//!    geometrically when a test matches a position loss: the classic head/shoulder condition
//!    (a point carried past the family's joints, the control point or a frame origin not on
//!    either axis, lying in the plane of two intersecting axes, `q1` and `q2`: label
//!    `shoulder (head)`), or, for an arm whose first three axes meet (a spherical shoulder),
//!    the lost direction's line through that centre meeting every later axis (a force along
//!    it does no work: label `shoulder line`).
//!
//! How complete: every family whose zero set the starts reach within the limits (with the
//! default 24 starts, the three families of the PUMA 560, UR5, UR5e and the planar arm, and
//! the Panda's three, every time in the tests; on the Panda about a fifth of the starts give
//! up near a family and are listed); families that share a dependency set are merged (the
//! same factor's branches, such as `q3` stretched and folded, are one family by design, but
//! two different factors in the same joints would be reported as one); points where two
//! families meet are classified by the joints of both. Conditions are printed symbolically for
//! single-joint families and pinned joints; the rest of a multi-joint family is described by
//! its joints and the geometric test when one matches.

use vjoint_model::{DhConvention, JointKind, JointPlacement, Model};
use vjoint_reference::kinematics::forward_kinematics;

use crate::spectrum::symmetric_eigen;

/// Bounds of the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchOptions {
    /// Seeded random starts.
    pub starts: usize,
    /// Newton iterations per start.
    pub max_iterations: usize,
    /// Seed of the starts.
    pub seed: u64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            starts: 24,
            max_iterations: 40,
            seed: 0x5eed_cafe_f00d_u64,
        }
    }
}

/// A start that did not reach a singular configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct GiveUp {
    /// Index of the start.
    pub start: usize,
    /// Iterations done.
    pub iterations: usize,
    /// Smallest singular value reached.
    pub sigma: f64,
    /// Why it stopped: `"stalled"` (objective no longer decreasing) or `"iterations"`.
    pub reason: &'static str,
}

/// What the search did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// Starts run.
    pub starts: usize,
    /// Newton iterations over all starts.
    pub iterations: usize,
    /// Evaluations of the real task Jacobian (the unit of work).
    pub jacobian_evaluations: usize,
    /// Starts that converged to a singular configuration.
    pub converged: usize,
    /// Starts that gave up.
    pub gave_up: Vec<GiveUp>,
}

/// One singular configuration of a family.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyPoint {
    /// Real joint positions.
    pub q: Vec<f64>,
    /// Smallest singular value of the real task Jacobian there.
    pub sigma: f64,
    /// The lost task direction (unit, task-row order): the left singular vector.
    pub lost_direction: Vec<f64>,
    /// The joint motion that does nothing along the lost direction (unit, real joints): the
    /// right singular vector; for a square Jacobian `J v = 0`.
    pub null_motion: Vec<f64>,
    /// The lost direction as a base-frame axis (unit): for a [`Loss::Position`] family the
    /// linear velocity the control point cannot have (left null vector of the linear rows), for
    /// a [`Loss::Orientation`] family the rotation axis the arm cannot turn about while the
    /// control point stands still.
    pub lost_axis: [f64; 3],
}

/// What the family loses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loss {
    /// The linear rows of the task Jacobian lose rank: a position is lost.
    Position,
    /// The linear rows keep their rank: an orientation is lost.
    Orientation,
}

impl Loss {
    /// `a position` or `an orientation` (what the arm loses, for reports).
    pub fn what(self) -> &'static str {
        match self {
            Loss::Position => "a position",
            Loss::Orientation => "an orientation",
        }
    }
}

/// One singular family: configurations where the same condition holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// Short label: `wrist` (an orientation lost), `elbow` (a position lost, one joint in the
    /// condition, or a pinned joint where the arm is stretched), `alignment` (a pinned
    /// `s_i = 0` aligning two axes), `shoulder (head)` (a position lost, the head/shoulder
    /// plane test matched), `shoulder line` (the spherical-shoulder force-line test matched)
    /// or `position` (a position lost, several joints, no test matched).
    pub label: String,
    /// The condition, e.g. `s5 = 0`, `d4 c3 - a3 s3 = 0`, or a description.
    pub condition: String,
    /// Real joints (indices) the condition depends on.
    pub joints: Vec<usize>,
    /// Position or orientation loss (every point's).
    pub loss: Loss,
    /// Distinct configurations found, most singular first.
    pub points: Vec<FamilyPoint>,
}

/// The result of [`analyse`].
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Largest singular value seen over random configurations (the scale of "zero").
    pub scale: f64,
    /// Singular values below `zero` count as zero (`RANK_TOLERANCE * scale`).
    pub zero: f64,
    /// The families found.
    pub families: Vec<Family>,
    /// What the search did.
    pub stats: SearchStats,
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The real arm's task Jacobian with an evaluation counter.
struct Arm<'a> {
    plain: &'a Model,
    evaluations: usize,
}

/// Smallest (the `min(m, n)`-th) singular value with its left and right vectors.
struct Sv {
    sigma: f64,
    u: Vec<f64>,
    /// The right singular vector from `J^T J` (the null motion at a singularity).
    v: Vec<f64>,
    /// The right vector paired with `u` (`J^T u / sigma`), for the derivative.
    vp: Vec<f64>,
}

fn transpose(j: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let cols = j.first().map_or(0, |r| r.len());
    (0..cols)
        .map(|c| j.iter().map(|r| r[c]).collect())
        .collect()
}

fn smallest(j: &[Vec<f64>]) -> Sv {
    let m = j.len();
    let n = j.first().map_or(0, |r| r.len());
    let r = m.min(n);
    if r == 0 {
        return Sv {
            sigma: 0.0,
            u: vec![0.0; m],
            v: vec![0.0; n],
            vp: vec![0.0; n],
        };
    }
    let (lu, vu) = symmetric_eigen(&crate::spectrum::gram(j));
    let (_, vv) = symmetric_eigen(&crate::spectrum::gram(&transpose(j)));
    if lu.len() != m || vv.len() != n {
        return Sv {
            sigma: f64::NAN,
            u: vec![0.0; m],
            v: vec![0.0; n],
            vp: vec![0.0; n],
        };
    }
    let iu = m - r;
    let iv = n - r;
    let mut u: Vec<f64> = vu.iter().map(|row| row[iu]).collect();
    let v: Vec<f64> = vv.iter().map(|row| row[iv]).collect();
    let mut vp = v.clone();
    // The Gram matrix squares the error near zero (a floor of about 1e-8 of the largest
    // singular value): take the singular vector of the smaller side and the norm of its image,
    // `|J^T u|` (or `|J v|`), accurate to rounding and never below the true value; the other
    // vector is that image, normalised, so that `u` and `v` are a pair.
    let sigma;
    if m <= n {
        let jt_u: Vec<f64> = (0..n)
            .map(|c| (0..m).map(|k| j[k][c] * u[k]).sum())
            .collect();
        sigma = jt_u.iter().map(|x| x * x).sum::<f64>().sqrt();
        if sigma > 0.0 {
            vp = jt_u.iter().map(|x| x / sigma).collect();
        }
    } else {
        let j_v: Vec<f64> = j
            .iter()
            .map(|row| row.iter().zip(&v).map(|(a, b)| a * b).sum())
            .collect();
        sigma = j_v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if sigma > 0.0 {
            u = j_v.iter().map(|x| x / sigma).collect();
        }
    }
    Sv { sigma, u, v, vp }
}

fn sigma_only(j: &[Vec<f64>]) -> f64 {
    smallest(j).sigma
}

impl Arm<'_> {
    fn jacobian(&mut self, q: &[f64]) -> Vec<Vec<f64>> {
        self.evaluations += 1;
        vjoint_reference::to_rows(&vjoint_reference::task_jacobian(self.plain, q))
    }
    fn sigma(&mut self, q: &[f64]) -> f64 {
        let j = self.jacobian(q);
        sigma_only(&j)
    }
    /// sigma, its gradient, and the singular vectors.
    fn sigma_gradient(&mut self, q: &[f64]) -> (Sv, Vec<f64>) {
        let (sv, step) = self.sigma_step(q);
        (sv, step.gradient)
    }
    /// sigma, the singular vectors, the gradient of sigma and the Gauss-Newton step on the
    /// rank residual (module docs, step 1), from one set of central differences.
    fn sigma_step(&mut self, q: &[f64]) -> (Sv, Step) {
        let j = self.jacobian(q);
        let sv = smallest(&j);
        let (m, n) = (j.len(), q.len());
        let ujv: f64 = (0..m)
            .map(|r| sv.u[r] * j[r].iter().zip(&sv.vp).map(|(a, b)| a * b).sum::<f64>())
            .sum();
        let sign = if ujv < 0.0 { -1.0 } else { 1.0 };
        // The rank residual: J^T u (wide or square J) or J v (tall J), of norm sigma; column i
        // of its derivative is (dJ/dq_i)^T u (or (dJ/dq_i) v), the singular vectors held.
        let wide = m <= n;
        let residual: Vec<f64> = if wide {
            (0..n)
                .map(|c| (0..m).map(|r| j[r][c] * sv.u[r]).sum())
                .collect()
        } else {
            j.iter()
                .map(|row| row.iter().zip(&sv.v).map(|(a, b)| a * b).sum())
                .collect()
        };
        let h = 1e-6;
        let mut g = vec![0.0; n];
        let mut columns: Vec<Vec<f64>> = Vec::with_capacity(n);
        for i in 0..n {
            let mut qp = q.to_vec();
            qp[i] += h;
            let mut qm = q.to_vec();
            qm[i] -= h;
            let jp = self.jacobian(&qp);
            let jm = self.jacobian(&qm);
            let dj = |r: usize, c: usize| (jp[r][c] - jm[r][c]) / (2.0 * h);
            let mut d = 0.0;
            for r in 0..m {
                for c in 0..n {
                    d += sv.u[r] * dj(r, c) * sv.vp[c];
                }
            }
            g[i] = sign * d;
            columns.push(if wide {
                (0..n)
                    .map(|c| (0..m).map(|r| dj(r, c) * sv.u[r]).sum())
                    .collect()
            } else {
                (0..m)
                    .map(|r| (0..n).map(|c| dj(r, c) * sv.v[c]).sum())
                    .collect()
            });
        }
        let gauss_newton = least_squares_step(&columns, &residual);
        (
            sv,
            Step {
                gradient: g,
                gauss_newton,
            },
        )
    }
}

/// The two descent directions of one iteration.
struct Step {
    /// The gradient of sigma (for the Newton step `-sigma g / |g|^2`).
    gradient: Vec<f64>,
    /// The minimum-norm Gauss-Newton step `dq` that zeroes the linearised rank residual
    /// `r + A dq` (`None` when `A` vanishes or is not finite).
    gauss_newton: Option<Vec<f64>>,
}

/// The minimum-norm least-squares solution of `A dq = -r`, `A` given by its columns: a
/// pseudo-inverse through the eigendecomposition of `A^T A`, eigenvalues below `1e-12` of the
/// largest dropped. On a zero set of codimension `k` (a redundant arm's families are of
/// codimension 2 or more) the residual has `k` independent components, and this step moves
/// along all of them at once where the gradient step sees only their norm (and crawls along a
/// narrow cone).
fn least_squares_step(columns: &[Vec<f64>], r: &[f64]) -> Option<Vec<f64>> {
    let n = columns.len();
    let ata: Vec<Vec<f64>> = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| columns[a].iter().zip(&columns[b]).map(|(x, y)| x * y).sum())
                .collect()
        })
        .collect();
    let atr: Vec<f64> = columns
        .iter()
        .map(|c| c.iter().zip(r).map(|(x, y)| x * y).sum())
        .collect();
    let (l, v) = symmetric_eigen(&ata);
    let top = l.last().copied().unwrap_or(0.0);
    if l.len() != n || top.is_nan() || top <= 0.0 || !top.is_finite() {
        return None;
    }
    let mut dq = vec![0.0; n];
    for k in 0..n {
        if l[k] <= 1e-12 * top {
            continue;
        }
        let proj: f64 = (0..n).map(|i| v[i][k] * atr[i]).sum::<f64>() / l[k];
        for (i, x) in dq.iter_mut().enumerate() {
            *x -= proj * v[i][k];
        }
    }
    dq.iter().all(|x| x.is_finite()).then_some(dq)
}

/// Relative threshold below which a singular value counts as zero (as in
/// [`crate::spectrum::RANK_TOLERANCE`]).
pub use crate::spectrum::RANK_TOLERANCE;

fn bounds(model: &Model) -> Vec<(f64, f64)> {
    model
        .joints
        .iter()
        .map(|j| match (j.limits.position, j.kind) {
            (Some(p), _) => (p[0], p[1]),
            (None, JointKind::Revolute) => (-std::f64::consts::PI, std::f64::consts::PI),
            (None, JointKind::Prismatic) => (-0.5, 0.5),
        })
        .collect()
}

/// A family's key: the joints of its condition and the kind of loss.
type Key = (Vec<usize>, Loss);

/// Find, cluster and name the singular families of the real arm of `model` (its virtual joints
/// are ignored), with bounded work (see the module docs).
pub fn analyse(model: &Model, options: &SearchOptions) -> Analysis {
    let plain = model.without_virtual_joints();
    let mut arm = Arm {
        plain: &plain,
        evaluations: 0,
    };
    let bounds = bounds(&plain);
    let mut rng = Rng(options.seed | 1);
    let scale = jacobian_scale(&mut arm, &mut rng, &bounds);
    let zero = RANK_TOLERANCE * scale;
    let converge = 1e-12 * scale;

    let mut stats = SearchStats {
        starts: options.starts,
        ..SearchStats::default()
    };
    let mut points: Vec<(Key, FamilyPoint)> = Vec::new();
    for start in 0..options.starts {
        let q = random_q(&mut rng, &bounds);
        let descent = descend(&mut arm, q, &bounds, converge, options.max_iterations);
        stats.iterations += descent.iterations;
        if let Some(give_up) = give_up(&mut arm, start, &descent, zero) {
            stats.gave_up.push(give_up);
            continue;
        }
        stats.converged += 1;
        add_point(&mut arm, &mut points, descent.q, zero);
    }

    let families = families(&mut arm, &plain, points, zero);
    stats.jacobian_evaluations = arm.evaluations;
    Analysis {
        scale,
        zero,
        families,
        stats,
    }
}

/// A uniformly random configuration inside the joint bounds.
fn random_q(rng: &mut Rng, bounds: &[(f64, f64)]) -> Vec<f64> {
    bounds
        .iter()
        .map(|&(lo, hi)| lo + (hi - lo) * rng.next())
        .collect()
}

/// The scale of the real task Jacobian: its largest singular value over 16 random
/// configurations (never below `f64::MIN_POSITIVE`), the unit of the rank thresholds.
fn jacobian_scale(arm: &mut Arm, rng: &mut Rng, bounds: &[(f64, f64)]) -> f64 {
    let mut scale: f64 = 0.0;
    for _ in 0..16 {
        let q = random_q(rng, bounds);
        let j = arm.jacobian(&q);
        let (l, _) = symmetric_eigen(&crate::spectrum::gram(&j));
        scale = scale.max(l.last().copied().unwrap_or(0.0).max(0.0).sqrt());
    }
    scale.max(f64::MIN_POSITIVE)
}

/// Where one start's descent on the smallest singular value ended.
struct Descent {
    /// The last accepted configuration.
    q: Vec<f64>,
    /// The smallest singular value at the last evaluated configuration.
    sigma: f64,
    /// Iterations done.
    iterations: usize,
    /// `None` when converged, else why it stopped (`"stalled"` or `"iterations"`).
    outcome: Option<&'static str>,
}

/// Drives the smallest singular value towards zero from `q` by damped Newton steps on
/// `sigma(q) = 0` with a backtracking line search, clamped to the joint bounds.
fn descend(
    arm: &mut Arm,
    mut q: Vec<f64>,
    bounds: &[(f64, f64)],
    converge: f64,
    max_iterations: usize,
) -> Descent {
    let mut history: Vec<f64> = Vec::new();
    let mut outcome: Option<&'static str> = Some("iterations");
    let mut sigma = f64::INFINITY;
    let mut iterations = 0;
    for _ in 0..max_iterations {
        iterations += 1;
        let (sv, step) = arm.sigma_step(&q);
        let g = step.gradient;
        sigma = sv.sigma;
        if !sigma.is_finite() {
            outcome = Some("stalled");
            break;
        }
        if sigma <= converge {
            outcome = None;
            break;
        }
        history.push(sigma);
        if history.len() > 5 && sigma > 0.99 * history[history.len() - 6] {
            outcome = Some("stalled");
            break;
        }
        let g2: f64 = g.iter().map(|x| x * x).sum();
        if g2 <= 0.0 || !g2.is_finite() {
            outcome = Some("stalled");
            break;
        }
        // A wide Jacobian (a redundant arm: zero sets of codimension 2 or more): the
        // Gauss-Newton step first (5 trials), the Newton step on sigma if it fails (3). A
        // square or tall one (codimension 1): the Newton step alone (8 trials).
        let newton: Vec<f64> = g.iter().map(|gi| -sigma * gi / g2).collect();
        let wide = arm.plain.task_rows.len() < q.len();
        let accepted = match step.gauss_newton.filter(|_| wide) {
            Some(dq) => line_search(arm, &q, &dq, sigma, bounds, 5)
                .or_else(|| line_search(arm, &q, &newton, sigma, bounds, 3)),
            None => line_search(arm, &q, &newton, sigma, bounds, 8),
        };
        match accepted {
            Some(trial) => q = trial,
            None => {
                outcome = Some("stalled");
                break;
            }
        }
    }
    Descent {
        q,
        sigma,
        iterations,
        outcome,
    }
}

/// The step `dq` (at most 0.5 long), halved up to `trials - 1` times until it lowers the
/// smallest singular value; `None` when no trial does.
fn line_search(
    arm: &mut Arm,
    q: &[f64],
    dq: &[f64],
    sigma: f64,
    bounds: &[(f64, f64)],
    trials: usize,
) -> Option<Vec<f64>> {
    let mut dq = dq.to_vec();
    let norm = dq.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.5 {
        dq.iter_mut().for_each(|x| *x *= 0.5 / norm);
    }
    let mut t = 1.0;
    for _ in 0..trials {
        let trial: Vec<f64> = q
            .iter()
            .zip(&dq)
            .zip(bounds)
            .map(|((x, d), &(lo, hi))| (x + t * d).clamp(lo, hi))
            .collect();
        let s = arm.sigma(&trial);
        if s < sigma {
            return Some(trial);
        }
        t *= 0.5;
    }
    None
}

/// The give-up record of a start that did not converge and did not end below the zero
/// threshold; `None` for a start that is kept as singular.
fn give_up(arm: &mut Arm, start: usize, descent: &Descent, zero: f64) -> Option<GiveUp> {
    let reason = descent.outcome?;
    // A start may still end below the zero threshold without meeting the tighter
    // convergence test; keep it, it is singular.
    let s = arm.sigma(&descent.q);
    if s >= zero {
        Some(GiveUp {
            start,
            iterations: descent.iterations,
            sigma: s.min(descent.sigma),
            reason,
        })
    } else {
        None
    }
}

/// Records the singular configuration `q` with its dependency set, kind of loss and singular
/// vectors, unless a point of the same key lies within 1e-3 rad (max norm) of it.
fn add_point(arm: &mut Arm, points: &mut Vec<(Key, FamilyPoint)>, q: Vec<f64>, zero: f64) {
    let (sv, _) = arm.sigma_gradient(&q);
    let joints = dependency(arm, &q, zero);
    let (loss, lost_axis) = lost_axis(arm, &q, zero, &joints);
    if points.iter().any(|(js, p)| {
        js.0 == joints
            && js.1 == loss
            && p.q
                .iter()
                .zip(&q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                < 1e-3
    }) {
        return;
    }
    points.push((
        (joints, loss),
        FamilyPoint {
            q,
            sigma: sv.sigma,
            lost_direction: sv.u,
            null_motion: sv.v,
            lost_axis,
        },
    ));
}

/// Clusters the points by dependency set and kind of loss into named families (points by
/// increasing sigma), wrist-most (orientation) first, then by the first joint, descending.
fn families(
    arm: &mut Arm,
    plain: &Model,
    points: Vec<(Key, FamilyPoint)>,
    zero: f64,
) -> Vec<Family> {
    // Cluster by dependency set and kind of loss.
    let mut groups: Vec<(Key, Vec<FamilyPoint>)> = Vec::new();
    for (key, p) in points {
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, ps)) => ps.push(p),
            None => groups.push((key, vec![p])),
        }
    }
    groups.retain(|((js, _), _)| !js.is_empty());
    merge_fragments(plain, &mut groups);
    let mut families: Vec<Family> = groups
        .into_iter()
        .map(|((joints, loss), mut pts)| {
            pts.sort_by(|a, b| a.sigma.total_cmp(&b.sigma));
            let (label, condition) = name(arm, plain, &joints, loss, &pts, zero);
            Family {
                label,
                condition,
                joints,
                loss,
                points: pts,
            }
        })
        .collect();
    // Wrist-most (orientation) first, then by the first joint, descending: wrist, elbow, head.
    families.sort_by(|a, b| {
        (a.loss == Loss::Position)
            .cmp(&(b.loss == Loss::Position))
            .then(b.joints.cmp(&a.joints))
    });
    families
}

/// A joint value shared, up to a multiple of pi, by every point (within 1e-3 rad: the points
/// kept include some that stalled just below the zero threshold): the joint of a
/// multi-joint family that the family pins (the Panda's stretched elbow pins `q4` and `q5`).
const PIN_TOLERANCE: f64 = 1e-3;

fn pinned_value(pts: &[FamilyPoint], i: usize) -> Option<f64> {
    let v = pts.first()?.q[i];
    pts.iter()
        .all(|p| {
            let d = (p.q[i] - v).rem_euclid(std::f64::consts::PI);
            d.min(std::f64::consts::PI - d) < PIN_TOLERANCE
        })
        .then_some(v)
}

/// The revolute joints of a multi-joint family that every one of its points (at least two)
/// pins, with their values.
fn pinned(model: &Model, joints: &[usize], pts: &[FamilyPoint]) -> Vec<(usize, f64)> {
    if joints.len() < 2 || pts.len() < 2 {
        return Vec::new();
    }
    joints
        .iter()
        .filter(|&&i| model.joints[i].kind == JointKind::Revolute)
        .filter_map(|&i| pinned_value(pts, i).map(|v| (i, v)))
        .collect()
}

/// Merges a group into a group of the same loss whose joints strictly contain its own and
/// whose pinned joints (at least one) its points all share: the same family, where the
/// dependency test missed a joint at a few points (near a limit or where two families meet).
fn merge_fragments(model: &Model, groups: &mut Vec<(Key, Vec<FamilyPoint>)>) {
    let mut k = 0;
    while k < groups.len() {
        let ((js, loss), pts) = &groups[k];
        let host = (0..groups.len()).find(|&h| {
            let ((hj, hl), hp) = &groups[h];
            if h == k || hl != loss || hj.len() <= js.len() || !js.iter().all(|i| hj.contains(i)) {
                return false;
            }
            let pins = pinned(model, hj, hp);
            !pins.is_empty()
                && pins.iter().all(|&(i, v)| {
                    pts.iter().all(|p| {
                        let d = (p.q[i] - v).rem_euclid(std::f64::consts::PI);
                        d.min(std::f64::consts::PI - d) < PIN_TOLERANCE
                    })
                })
        });
        match host {
            Some(h) => {
                let (_, moved) = groups.remove(k);
                let h = if h > k { h - 1 } else { h };
                groups[h].1.extend(moved);
                k = 0;
            }
            None => k += 1,
        }
    }
}

/// The joints the singular condition at `q` depends on: moving one of them alone by a finite
/// amount makes the arm non-singular.
fn dependency(arm: &mut Arm, q: &[f64], zero: f64) -> Vec<usize> {
    let mut out = Vec::new();
    for i in 0..q.len() {
        let steps = match arm.plain.joints[i].kind {
            JointKind::Revolute => [0.37, -0.61],
            JointKind::Prismatic => [0.11, -0.17],
        };
        let regular = steps.iter().all(|&d| {
            let mut t = q.to_vec();
            t[i] += d;
            arm.sigma(&t) > 10.0 * zero
        });
        if regular {
            out.push(i);
        }
    }
    out
}

/// Position or orientation loss at a singular `q`, and the lost base-frame axis.
///
/// Position when the linear rows lose rank (the control point cannot move along some
/// direction: the PUMA's elbow and head at its wrist centre). Otherwise orientation when the
/// condition involves only the last three joints (a wrist, `n >= 4`), and position again when it
/// involves the arm's joints (the UR5's elbow and shoulder seen at its flange, where the wrist
/// joints still move the point): then the axis is the linear part of the lost task direction.
fn lost_axis(arm: &mut Arm, q: &[f64], zero: f64, joints: &[usize]) -> (Loss, [f64; 3]) {
    let j = arm.jacobian(q);
    let rows = &arm.plain.task_rows;
    let lin: Vec<usize> = (0..rows.len()).filter(|&r| rows[r].index() < 3).collect();
    let ang: Vec<usize> = (0..rows.len()).filter(|&r| rows[r].index() >= 3).collect();
    let to3 = |idx: &[usize], u: &[f64]| {
        let mut a = [0.0; 3];
        for (k, &r) in idx.iter().enumerate() {
            a[rows[r].index() % 3] = u[k];
        }
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if n > 0.0 {
            a.iter_mut().for_each(|x| *x /= n);
        }
        a
    };
    let jl: Vec<Vec<f64>> = lin.iter().map(|&r| j[r].clone()).collect();
    if !jl.is_empty() {
        let sv = smallest(&jl);
        if sv.sigma < zero {
            return (Loss::Position, to3(&lin, &sv.u));
        }
    }
    let n = q.len();
    let wrist_only = n >= 4 && joints.iter().all(|&i| i + 3 >= n);
    if !wrist_only && !lin.is_empty() {
        let full = smallest(&j);
        let u: Vec<f64> = lin.iter().map(|&r| full.u[r]).collect();
        return (Loss::Position, to3(&lin, &u));
    }
    // Joint motions that keep the control point still, then the rotation they cannot give.
    let basis: Vec<Vec<f64>> = if jl.is_empty() {
        (0..n)
            .map(|i| (0..n).map(|k| if k == i { 1.0 } else { 0.0 }).collect())
            .collect()
    } else {
        let (l, vecs) = symmetric_eigen(&crate::spectrum::gram(&transpose(&jl)));
        (0..l.len())
            .filter(|&k| l[k].max(0.0).sqrt() < zero.max(1e-9 * l[l.len() - 1].max(0.0).sqrt()))
            .map(|k| vecs.iter().map(|row| row[k]).collect())
            .collect()
    };
    if basis.is_empty() || ang.is_empty() {
        return (Loss::Orientation, [0.0; 3]);
    }
    let ja: Vec<Vec<f64>> = ang
        .iter()
        .map(|&r| {
            basis
                .iter()
                .map(|b| j[r].iter().zip(b).map(|(x, y)| x * y).sum())
                .collect()
        })
        .collect();
    let sv = smallest_left(&ja);
    (Loss::Orientation, to3(&ang, &sv))
}

/// The left singular vector of the smallest singular value, counting the missing columns
/// (a 3 x k matrix with k < 3 loses 3 - k directions; the first is returned).
fn smallest_left(j: &[Vec<f64>]) -> Vec<f64> {
    let (_, vecs) = symmetric_eigen(&crate::spectrum::gram(j));
    vecs.iter().map(|row| row[0]).collect()
}

/// `s5`, or `sin(name)` when the joint is not called `q<i>`.
fn trig(model: &Model, i: usize, f: &str) -> String {
    let name = &model.joints[i].name;
    if *name == format!("q{}", i + 1) {
        format!("{}{}", &f[..1], i + 1)
    } else {
        format!("{f}({name})")
    }
}

/// The DH lengths of the model with their textbook names (`a2`, `d4`); none for URDF-style
/// placements, whose lengths have no textbook names (their conditions are then described by
/// the joints they involve).
fn dh_lengths(model: &Model) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let Some(convention) = model.dh() else {
        return out;
    };
    for (k, j) in model.joints.iter().enumerate() {
        let Some(row) = j.placement.dh() else {
            continue;
        };
        let ai = match convention {
            DhConvention::Modified => k,
            DhConvention::Standard => k + 1,
        };
        if row.a != 0.0 {
            out.push((format!("a{ai}"), row.a));
        }
        if row.d != 0.0 && j.kind == JointKind::Revolute {
            out.push((format!("d{}", k + 1), row.d));
        }
    }
    out
}

/// A length scale of the arm: the sum of its placements' lengths (DH `|a| + |d|`, or the norm
/// of a URDF origin).
fn reach(model: &Model) -> f64 {
    model
        .joints
        .iter()
        .map(|j| match &j.placement {
            JointPlacement::Dh(r) => r.a.abs() + r.d.abs(),
            JointPlacement::Urdf(u) => u.xyz.iter().map(|x| x * x).sum::<f64>().sqrt(),
        })
        .sum()
}

fn wrap(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (x + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

/// Label and condition of a family.
fn name(
    arm: &mut Arm,
    model: &Model,
    joints: &[usize],
    loss: Loss,
    pts: &[FamilyPoint],
    zero: f64,
) -> (String, String) {
    let label = match (loss, joints.len()) {
        (Loss::Orientation, _) => "wrist",
        (Loss::Position, 1) => "elbow",
        (Loss::Position, _) => "shoulder (head)",
    }
    .to_string();
    if let [i] = *joints {
        return (
            label,
            single_joint_condition(arm, model, i, &pts[0].q, zero),
        );
    }
    let pins = pinned(model, joints, pts);
    let rest: Vec<usize> = joints
        .iter()
        .copied()
        .filter(|i| !pins.iter().any(|(p, _)| p == i))
        .collect();
    let mut parts: Vec<String> = Vec::new();
    let mut label = label;
    for &(i, v) in &pins {
        let (part, kind) = pinned_condition(model, i, v, pts);
        parts.push(part);
        match kind {
            Pin::Stretch => label = "elbow".to_string(),
            Pin::Alignment if label != "elbow" => label = "alignment".to_string(),
            _ => {}
        }
    }
    let names: Vec<&str> = rest
        .iter()
        .map(|&i| model.joints[i].name.as_str())
        .collect();
    if !rest.is_empty() {
        let mut what = format!("a condition on {}", names.join(", "));
        if loss == Loss::Position {
            match plane_condition(model, joints, pts) {
                Some(plane) => what = format!("{plane} ({what})"),
                None => match force_line_condition(model, pts) {
                    Some(line) => {
                        what = format!("{line} ({what})");
                        if label == "shoulder (head)" {
                            label = "shoulder line".to_string();
                        }
                    }
                    None if label == "shoulder (head)" => label = "position".to_string(),
                    None => {}
                },
            }
        }
        parts.push(what);
    }
    (label, parts.join(" and "))
}

/// What a pinned joint means.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pin {
    /// The distance between two frame origins on either side of the joint is extremal there:
    /// the arm stretched or folded at that joint.
    Stretch,
    /// `s_i = 0` with the axes of the neighbouring joints parallel: two axes aligned.
    Alignment,
    /// Anything else (`c_i = 0`, ...).
    Other,
}

/// The sub-condition of pinned joint `i` at value `v`, and what it means.
fn pinned_condition(model: &Model, i: usize, v: f64, pts: &[FamilyPoint]) -> (String, Pin) {
    let name = &model.joints[i].name;
    let phi = v.rem_euclid(std::f64::consts::PI);
    let tol = PIN_TOLERANCE;
    if phi < tol || std::f64::consts::PI - phi < tol {
        let s = trig(model, i, "sin");
        // Aligned neighbours: the axes of joints i - 1 and i + 1 parallel at every point.
        if i >= 1 && i + 1 < model.n_real() {
            let parallel = pts.iter().all(|p| {
                let k = forward_kinematics(model, &p.q);
                let (a, b) = (k.axes[i - 1].axis, k.axes[i + 1].axis);
                let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                (dot.abs() - 1.0).abs() < 1e-9
            });
            if parallel {
                return (
                    format!(
                        "{s} = 0 (the axes of {} and {} aligned)",
                        model.joints[i - 1].name,
                        model.joints[i + 1].name
                    ),
                    Pin::Alignment,
                );
            }
        }
        return (format!("{s} = 0"), Pin::Other);
    }
    if (phi - std::f64::consts::FRAC_PI_2).abs() < tol {
        return (format!("{} = 0", trig(model, i, "cos")), Pin::Other);
    }
    // A stretch: |p_b - p_a| (frame origins a before the joint, b at or past it) stationary in
    // q_i at the first point, and not constant in q_i.
    let q = &pts[0].q;
    let at = |x: f64| {
        let mut t = q.clone();
        t[i] = x;
        forward_kinematics(model, &t)
    };
    let (h, reach) = (1e-4, reach(model).max(1e-3));
    let (km, k0, kp) = (at(v - h), at(v), at(v + h));
    let dist = |k: &vjoint_reference::kinematics::Kinematics, a: usize, b: usize| {
        let (x, y) = (k.link_frames[a].translation, k.link_frames[b].translation);
        ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
    };
    for a in 0..i {
        for b in i..model.n_real() {
            let (dm, d0, dp) = (dist(&km, a, b), dist(&k0, a, b), dist(&kp, a, b));
            let first = (dp - dm) / (2.0 * h);
            let second = (dp - 2.0 * d0 + dm) / (h * h);
            if first.abs() < 1e-6 * reach && second.abs() > 1e-2 * reach {
                let how = if second < 0.0 { "stretched" } else { "folded" };
                return (
                    format!(
                        "{name} = {v:.4} (the arm {how} at {name}: the distance from the origin of frame {} to the origin of frame {} extremal)",
                        a + 1,
                        b + 1
                    ),
                    Pin::Stretch,
                );
            }
        }
    }
    (format!("{name} = {v:.4}"), Pin::Other)
}

fn single_joint_condition(arm: &mut Arm, model: &Model, i: usize, q: &[f64], zero: f64) -> String {
    let joint = &model.joints[i];
    if joint.kind == JointKind::Prismatic {
        return format!("{} = {:.4} m", joint.name, q[i]);
    }
    // Scan a full turn and refine every local minimum that reaches zero.
    const SAMPLES: usize = 180;
    let h = std::f64::consts::TAU / SAMPLES as f64;
    let at = |arm: &mut Arm, x: f64| {
        let mut t = q.to_vec();
        t[i] = x;
        arm.sigma(&t)
    };
    let xs: Vec<f64> = (0..SAMPLES)
        .map(|k| -std::f64::consts::PI + k as f64 * h)
        .collect();
    let fs: Vec<f64> = xs.iter().map(|&x| at(arm, x)).collect();
    let mut roots: Vec<f64> = Vec::new();
    for k in 0..SAMPLES {
        let (l, r) = (fs[(k + SAMPLES - 1) % SAMPLES], fs[(k + 1) % SAMPLES]);
        if fs[k] <= l && fs[k] < r {
            // Golden-section search on [x - h, x + h].
            let (mut a, mut b) = (xs[k] - h, xs[k] + h);
            let g = 0.618_033_988_749_895;
            for _ in 0..60 {
                let c = b - g * (b - a);
                let d = a + g * (b - a);
                if at(arm, c) < at(arm, d) {
                    b = d;
                } else {
                    a = c;
                }
            }
            let x = 0.5 * (a + b);
            let mut t = q.to_vec();
            t[i] = x;
            // A root of this family, not of another factor the scan crosses.
            if at(arm, x) < zero && dependency(arm, &t, zero) == [i] {
                roots.push(wrap(x));
            }
        }
    }
    let fmt_roots = || {
        let r: Vec<String> = roots.iter().map(|x| format!("{x:.4}")).collect();
        format!("{} in {{{}}}", joint.name, r.join(", "))
    };
    // sin(q - phi) = 0: roots pi apart.
    let phi = match roots.first() {
        Some(&r) => r.rem_euclid(std::f64::consts::PI),
        None => return format!("{} = {:.4}", joint.name, q[i]),
    };
    let pi_apart = roots.len() == 2
        && (wrap(roots[0] - roots[1]).abs() - std::f64::consts::PI).abs() < 1e-4
        || roots.len() == 1;
    if !pi_apart {
        return fmt_roots();
    }
    let (s, c) = (trig(model, i, "sin"), trig(model, i, "cos"));
    let tol = 1e-5;
    if phi < tol || std::f64::consts::PI - phi < tol {
        return format!("{s} = 0");
    }
    if (phi - std::f64::consts::FRAC_PI_2).abs() < tol {
        return format!("{c} = 0");
    }
    // -sin(phi) c + cos(phi) s = 0: find DH lengths X, Y with X c + Y s = 0 of that ratio.
    let want = phi.cos().atan2(-phi.sin()); // the direction of (X, Y), up to sign
    let lengths = dh_lengths(model);
    for (xn, xv) in &lengths {
        for (yn, yv) in &lengths {
            if xn == yn {
                continue;
            }
            for sign in [1.0, -1.0] {
                let dir = (sign * yv).atan2(*xv);
                let diff = wrap(dir - want);
                if diff.abs() < 1e-6 || (diff.abs() - std::f64::consts::PI).abs() < 1e-6 {
                    let op = if sign > 0.0 { "+" } else { "-" };
                    return format!("{xn} {c} {op} {yn} {s} = 0");
                }
            }
        }
    }
    format!("{:.4} {c} {:+.4} {s} = 0", -phi.sin(), phi.cos())
}

/// The head/shoulder test: a point carried past the family's joints (the control point, or a
/// frame origin) lies, at every point of the family, in the plane of two intersecting axes of
/// the joints before the family's.
fn plane_condition(model: &Model, joints: &[usize], pts: &[FamilyPoint]) -> Option<String> {
    let last = *joints.iter().max()?;
    let kins: Vec<_> = pts
        .iter()
        .map(|p| forward_kinematics(model, &p.q))
        .collect();
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let reach = reach(model);
    let tol = 1e-6 * reach.max(1e-3);
    // Candidate points: the control point, then frame origins past the last family joint.
    let mut candidates: Vec<(String, Vec<[f64; 3]>)> = vec![(
        "the control point".to_string(),
        kins.iter().map(|k| k.control_point).collect(),
    )];
    for f in last..model.n_real() {
        candidates.push((
            format!("the origin of frame {}", f + 1),
            kins.iter().map(|k| k.link_frames[f].translation).collect(),
        ));
    }
    for a in 0..model.n_real() {
        for b in a + 1..model.n_real() {
            if model.joints[a].kind != JointKind::Revolute
                || model.joints[b].kind != JointKind::Revolute
                || b > last
            {
                continue;
            }
            for (label, xs) in &candidates {
                // A point on one of the two axes lies in their plane trivially.
                let on_axis =
                    |k: &vjoint_reference::kinematics::Kinematics, x: [f64; 3], i: usize| {
                        let (p, z) = (k.axes[i].point, k.axes[i].axis);
                        let c = cross(z, sub(x, p));
                        dot(c, c).sqrt() < tol
                    };
                if kins
                    .iter()
                    .zip(xs)
                    .all(|(k, &x)| on_axis(k, x, a) || on_axis(k, x, b))
                {
                    continue;
                }
                let ok = kins.iter().zip(xs).all(|(k, &x)| {
                    let (pa, za) = (k.axes[a].point, k.axes[a].axis);
                    let (pb, zb) = (k.axes[b].point, k.axes[b].axis);
                    let nrm = cross(za, zb);
                    let len = dot(nrm, nrm).sqrt();
                    if len < 1e-6 {
                        return false;
                    }
                    let nrm = [nrm[0] / len, nrm[1] / len, nrm[2] / len];
                    // The axes intersect, and x is in their plane.
                    dot(nrm, sub(pb, pa)).abs() < tol && dot(nrm, sub(x, pa)).abs() < tol
                });
                if ok {
                    let wrist = is_wrist_centre(model, &kins, xs);
                    let what = if wrist && label == "the control point" {
                        "the wrist centre (the control point)".to_string()
                    } else if wrist {
                        format!("the wrist centre ({})", label.trim_start_matches("the "))
                    } else {
                        label.clone()
                    };
                    return Some(format!(
                        "{what} in the plane of the axes of {} and {}",
                        model.joints[a].name, model.joints[b].name
                    ));
                }
            }
        }
    }
    None
}

/// The shoulder-line test, for arms whose first three axes meet in one point (a spherical
/// shoulder, like the Panda's): the lost position direction is a force through that point,
/// and it is lost where the line of that force meets every later axis (a force along a line
/// that meets an axis, or is parallel to it, does no work on that joint). Checked at every
/// point of the family.
fn force_line_condition(model: &Model, pts: &[FamilyPoint]) -> Option<String> {
    let n = model.n_real();
    if n < 4 || model.joints.iter().any(|j| j.kind != JointKind::Revolute) {
        return None;
    }
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let tol = 1e-5 * reach(model).max(1e-3);
    // Distance between the line (p, u) and the line (q, v), unit directions.
    let apart = |p: [f64; 3], u: [f64; 3], q: [f64; 3], v: [f64; 3]| {
        let c = cross(u, v);
        let cn = dot(c, c).sqrt();
        if cn < 1e-9 {
            let x = cross(sub(q, p), u);
            dot(x, x).sqrt()
        } else {
            dot(sub(q, p), c).abs() / cn
        }
    };
    let ok = pts.iter().all(|pt| {
        let k = forward_kinematics(model, &pt.q);
        let (p0, z0) = (k.axes[0].point, k.axes[0].axis);
        let (p1, z1) = (k.axes[1].point, k.axes[1].axis);
        let c = cross(z0, z1);
        let cn2 = dot(c, c);
        if cn2 < 1e-12 || apart(p0, z0, p1, z1) > tol {
            return false;
        }
        // The point where axes 1 and 2 meet: p0 + t z0 with t from the closest-point formula.
        let t = dot(cross(sub(p1, p0), z1), c) / cn2;
        let s = [p0[0] + t * z0[0], p0[1] + t * z0[1], p0[2] + t * z0[2]];
        let through = |i: usize| {
            let x = cross(sub(s, k.axes[i].point), k.axes[i].axis);
            dot(x, x).sqrt() < tol
        };
        through(2) && (3..n).all(|i| apart(s, pt.lost_axis, k.axes[i].point, k.axes[i].axis) < tol)
    });
    ok.then(|| {
        let later: Vec<&str> = model.joints[3..].iter().map(|j| j.name.as_str()).collect();
        format!(
            "the lost direction's line through the centre of the axes of {}, {} and {} meets the axes of {}",
            model.joints[0].name,
            model.joints[1].name,
            model.joints[2].name,
            later.join(", ")
        )
    })
}

/// The last three axes are revolute and all pass through `xs`.
fn is_wrist_centre(
    model: &Model,
    kins: &[vjoint_reference::kinematics::Kinematics],
    xs: &[[f64; 3]],
) -> bool {
    let n = model.n_real();
    if n < 3 {
        return false;
    }
    kins.iter().zip(xs).all(|(k, x)| {
        (n - 3..n).all(|i| {
            let ax = &k.axes[i];
            if ax.kind != JointKind::Revolute {
                return false;
            }
            let d = [x[0] - ax.point[0], x[1] - ax.point[1], x[2] - ax.point[2]];
            let c = [
                d[1] * ax.axis[2] - d[2] * ax.axis[1],
                d[2] * ax.axis[0] - d[0] * ax.axis[2],
                d[0] * ax.axis[1] - d[1] * ax.axis[0],
            ];
            (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() < 1e-9
        })
    })
}

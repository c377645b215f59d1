//! The tour (`vjoint tour SPEC`): for every singular family the analysis finds on the real arm
//! ([`vjoint_analysis::singular::analyse`]), a scenario whose exact solution crosses it, every
//! controller on the ideal plant, the noisy plant and under model error, one table.
//!
//! # How a crossing path is built
//!
//! For a family point `q_f` (the analysis's configurations, most singular first), a *crossing
//! configuration* `q_s` on the singular set: with an orientation task, `q_f` moved so that the
//! control point's orientation turns by a small tilt ([`TourOptions::tilt`], about base x, y or
//! z: `dq = J^+ [0; tilt b]`) and projected back onto the singular set by Gauss-Newton on the
//! signed measure below; `q_f` itself as the last candidate. The task path holds the
//! orientation at `q_s` (the family point's turned by the tilt) and moves the position
//!
//! - along a **line** through `p(q_s)`, `p(sigma) = p(q_s) + sigma h d` for `sigma in [-1, 1]`,
//!   `d` among the base axes and the second-weakest task direction, each made orthogonal to
//!   the lost direction's position part (a path through a singular configuration can only
//!   move along the range of `J`),
//! - **out and back** along the lost direction's position part `u`:
//!   `p(sigma) = p(q_s) - h u sigma^2` (both signs of `u`; the stretched elbow: a straight line
//!   cannot pass a fold of the workspace, it can only reach it and turn), one `reach` segment
//!   on the lines' timing: the target turns at the fold without a stop, and the exact solution
//!   that crosses it is as smooth as the timing (`q - q_s` linear in `sigma`; two quintic halves
//!   that stop at the turn would leave joint rates like `|t - t_c|^(1/2)` and unbounded
//!   accelerations, which no arm follows), or
//! - along a **line** across the lost direction's position part with a compensating turn of `2 tilt` about the
//!   lost rotation, where the lost direction moves the control point (an offset wrist: at
//!   constant orientation every path across `s5 = 0` would have to flip the wrist).
//!
//! The exact solution `q(sigma)` is followed by continuation on the real arm (reference
//! kernels), outward from `q_s` on both sides (300 steps each): the first step along a branch
//! tangent `w = J^+ x'(0) + alpha v` (`v` a null motion of `J`, `alpha` a root of the
//! second-order condition along the lost direction), then a secant predictor and a damped
//! Newton corrector to `1e-11`. A candidate is accepted when the **signed singular measure**
//! changes sign exactly once along it (`det J` for a square task; for one redundant joint the
//! cofactor vector of `J`, the generalised cross product of its rows, whose norm is
//! `sqrt(det J J^T)`, its sign tracked from sample to sample: it reverses where the rank
//! drops), the corrector converged at every step without a jump (at most 0.05 per step in any
//! joint), every position stays inside its limits with a margin of 2 % of the range, and the
//! exact joint rates under the quintic timing stay below half of each velocity limit. Revolute
//! joints are first moved by whole turns to the middle of their ranges. The first accepted
//! candidate is the family's scenario; a family without one is listed with the reasons its
//! candidates failed, counted.
//!
//! # The verdict
//!
//! `virtual-osc` and `virtual-rrc` pass on a plant when the run completed, the largest
//! position error (norm) is at most [`MAX_ERROR_MM`], no command saturated, and no joint left
//! its position range or exceeded its velocity limit; judged on the ideal and the noisy plant.
//! The baselines and the model-error plant are reported, not judged.

use crate::run::determinant;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vjoint_analysis::singular::{Analysis, Family, Loss, SearchOptions, analyse};
use vjoint_analysis::spectrum::{gram, symmetric_eigen};
use vjoint_model::Model;
use vjoint_runtime::linalg::{mat3_mul, mat3_mul_t, rotation_about, rotation_vector};

use crate::experiment::{PlantChoice, RunOptions, run_scenario};
use crate::gains::NAMES;
use crate::plant::ModelErrorSpec;
use crate::run::{Outcome, Run};
use crate::scenario::Scenario;
use crate::trajectory::quintic;

/// Largest position error (mm) a judged run may have.
pub const MAX_ERROR_MM: f64 = 0.5;
/// The controllers the verdict judges.
pub const JUDGED: [&str; 2] = ["virtual-osc", "virtual-rrc"];

/// Continuation steps along a candidate path.
const STEPS: usize = 600;
/// Largest joint change per continuation step (rad or m).
const MAX_JOINT_STEP: f64 = 0.05;
/// Position-limit margin, as a fraction of the range.
const LIMIT_MARGIN: f64 = 0.02;
/// Largest exact joint rate, as a fraction of the velocity limit.
const RATE_MARGIN: f64 = 0.5;
/// The path extents tried, as fractions of [`TourOptions::half_length`], longest first.
const PATH_FRACTIONS: [f64; 3] = [1.0, 0.5, 0.25];
/// Corrector tolerance (task-error norm).
const IK_TOLERANCE: f64 = 1e-11;

/// The plants of the tour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TourPlant {
    /// The perfect plant.
    Ideal,
    /// Sensor noise (seeded by [`TourOptions::seed`]), a 1 ms delay and friction, as the
    /// scenario file writes them (`crate::plant::PlantOptions::realistic` otherwise).
    Noisy,
    /// The ideal plant with 10 % inertial error and 5 mm COM shifts, seeded
    /// (`crate::plant::PlantOptions::model_error`).
    ModelError,
}

impl TourPlant {
    /// All three, in table order.
    pub const ALL: [TourPlant; 3] = [TourPlant::Ideal, TourPlant::Noisy, TourPlant::ModelError];

    /// `ideal`, `noisy`, `model-error`.
    pub fn name(self) -> &'static str {
        match self {
            TourPlant::Ideal => "ideal",
            TourPlant::Noisy => "noisy",
            TourPlant::ModelError => "model-error",
        }
    }

    /// Whether the verdict judges runs on this plant.
    pub fn judged(self) -> bool {
        self != TourPlant::ModelError
    }
}

/// What the tour does.
#[derive(Clone, Debug, PartialEq)]
pub struct TourOptions {
    /// Seeds the sensor noise and the model error (default 1: the first seed of
    /// `vjoint simulate --plant model-error`).
    pub seed: u64,
    /// Half the path's extent (m): a line of `2 h`, or `h` out and back.
    pub half_length: f64,
    /// Duration of the path (s); out and back: half each way.
    pub duration: f64,
    /// Time after the path (s).
    pub settle: f64,
    /// Tilt of the orientation at the crossing (rad).
    pub tilt: f64,
    /// Controllers, by name (default all six, default gains).
    pub controllers: Vec<String>,
    /// Plants (default all three).
    pub plants: Vec<TourPlant>,
    /// Family points tried per family.
    pub points: usize,
    /// The singularity search.
    pub search: SearchOptions,
}

impl Default for TourOptions {
    fn default() -> Self {
        TourOptions {
            seed: 1,
            half_length: 0.02,
            duration: 3.0,
            settle: 0.5,
            tilt: 2e-3,
            controllers: NAMES.iter().map(|s| s.to_string()).collect(),
            plants: TourPlant::ALL.to_vec(),
            points: 3,
            search: SearchOptions::default(),
        }
    }
}

/// The shape of a crossing path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathShape {
    /// A line through the crossing, `p(q_s) + sigma h d`, `sigma` from -1 to 1, the
    /// orientation `Rot(turn, sigma / 2) R(q_s)` (a turn about a fixed base axis: zero, or a few
    /// mrad where the lost direction moves the control point, so that the path's tangent stays
    /// in the range of `J`).
    Line {
        /// Unit direction.
        direction: [f64; 3],
        /// The orientation's turn over the whole path, as a rotation vector (rad).
        turn: [f64; 3],
    },
    /// Out to the crossing along `direction` and back without stopping there:
    /// `p(q_s) - h direction sigma^2`, `sigma = -1 + 2 s(t / duration)` (the scenario file's
    /// `reach` segment, [`crate::trajectory::Path::Reach`]).
    OutAndBack {
        /// Unit direction (from the crossing towards the start).
        direction: [f64; 3],
    },
}

/// A path whose exact solution crosses a family.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    /// The singular configuration the exact solution passes.
    pub q_singular: Vec<f64>,
    /// The start configuration (exact solution at the start, at rest).
    pub q_start: Vec<f64>,
    /// The path's shape.
    pub shape: PathShape,
    /// Half the extent (m).
    pub half_length: f64,
    /// Position of the control point at the crossing (m).
    pub crossing_position: [f64; 3],
    /// The constant orientation (base frame).
    pub rotation: [[f64; 3]; 3],
    /// The orientation's turn from the family point's, as a rotation vector (rad).
    pub tilt: [f64; 3],
    /// When the exact solution crosses (s from the start of the path).
    pub crossing_time: f64,
    /// The signed measure at the start and at the end of the path.
    pub measure: (f64, f64),
    /// Largest exact joint rate over its limit, and the joint.
    pub exact_rate: (f64, usize),
    /// Smallest distance of the exact solution to a position limit, as a fraction of the range.
    pub limit_margin: f64,
    /// Duration of the path (s).
    pub duration: f64,
}

impl Crossing {
    /// The target orientation at time `t` (s) of the path, independently of the scenario file.
    pub fn rotation_at(&self, t: f64) -> M3 {
        match self.shape {
            PathShape::Line { turn, .. } => {
                let sigma = -1.0 + 2.0 * quintic(t / self.duration).0;
                turned(turn, 0.5 * sigma, &self.rotation)
            }
            PathShape::OutAndBack { .. } => self.rotation,
        }
    }

    /// The target position at time `t` (s) of the path, independently of the scenario file.
    pub fn position_at(&self, t: f64) -> [f64; 3] {
        let p = self.crossing_position;
        let h = self.half_length;
        match self.shape {
            PathShape::Line { direction: d, .. } => {
                let sigma = -1.0 + 2.0 * quintic(t / self.duration).0;
                [0, 1, 2].map(|i| p[i] + sigma * h * d[i])
            }
            PathShape::OutAndBack { direction: d } => {
                let sigma = -1.0 + 2.0 * quintic(t / self.duration).0;
                [0, 1, 2].map(|i| p[i] - h * d[i] * sigma * sigma)
            }
        }
    }
}

/// What the tour found for one family.
#[derive(Clone, Debug, PartialEq)]
pub enum Plan {
    /// A crossing path.
    Crossed(Box<Crossing>),
    /// No path within the limits crosses it; why (the closest candidate's failure).
    Uncrossable(String),
}

/// One family's part of the tour.
#[derive(Clone, Debug)]
pub struct FamilyTour {
    /// The family.
    pub family: Family,
    /// Its path, or why there is none.
    pub plan: Plan,
    /// The scenario file written for it.
    pub file: Option<PathBuf>,
    /// One row per controller and plant.
    pub rows: Vec<TourRow>,
}

/// One table row.
#[derive(Clone, Debug, PartialEq)]
pub struct TourRow {
    /// Controller name.
    pub controller: String,
    /// The plant.
    pub plant: TourPlant,
    /// Largest position error (norm, mm).
    pub max_error_mm: f64,
    /// Largest `|qd_j| / limit_j` and the joint's name (`None` without velocity limits).
    pub peak_rate: Option<(f64, String)>,
    /// Fraction of steps with a saturated command.
    pub saturated: f64,
    /// The limits crossed: `q4 position`, `q6 velocity`.
    pub limits_crossed: Vec<String>,
    /// `None` when the run completed, else why it stopped.
    pub diverged: Option<String>,
    /// Whether the verdict judges this row.
    pub judged: bool,
    /// Why it fails (empty: passes).
    pub failures: Vec<String>,
}

/// The whole tour.
#[derive(Clone, Debug)]
pub struct Tour {
    /// The spec's name.
    pub robot: String,
    /// How the virtual layout was obtained (the spec's, or proposed by `suggest`).
    pub layout: String,
    /// The spec the scenario files name (written into the output directory).
    pub spec_file: PathBuf,
    /// The kernels the controllers ran on.
    pub kernels: String,
    /// Per family.
    pub families: Vec<FamilyTour>,
    /// Whether the task is square (the measure is `det J`).
    pub square: bool,
    /// The options.
    pub options: TourOptions,
}

impl Tour {
    /// Whether every judged row of every family passes and every family was crossed.
    pub fn passed(&self) -> bool {
        self.families.iter().all(|f| {
            matches!(f.plan, Plan::Crossed(_))
                && f.rows.iter().all(|r| !r.judged || r.failures.is_empty())
        })
    }

    /// The judged failures, one line each: `family 2 (elbow) virtual-osc ideal: ...`.
    pub fn failures(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (k, f) in self.families.iter().enumerate() {
            if let Plan::Uncrossable(why) = &f.plan {
                out.push(format!(
                    "{} family {} ({}): not crossed: {why}",
                    self.robot,
                    k + 1,
                    f.family.label
                ));
            }
            for r in f.rows.iter().filter(|r| r.judged && !r.failures.is_empty()) {
                out.push(format!(
                    "{} family {} ({}) {} {}: {}",
                    self.robot,
                    k + 1,
                    f.family.label,
                    r.controller,
                    r.plant.name(),
                    r.failures.join("; ")
                ));
            }
        }
        out
    }
}

// ---------------------------------------------------------------------------------------------
// Kinematics of the real arm (reference kernels, runtime-sized).

/// The real arm's kinematics on the faer reference, with its limits.
struct Arm<'a> {
    model: &'a Model,
    /// Twist index of each task row.
    rows: Vec<usize>,
}

type M3 = [[f64; 3]; 3];

impl<'a> Arm<'a> {
    fn new(model: &'a Model) -> Arm<'a> {
        Arm {
            model,
            rows: model.task_rows.iter().map(|r| r.index()).collect(),
        }
    }

    fn n(&self) -> usize {
        self.model.n_real()
    }

    fn pose(&self, q: &[f64]) -> ([f64; 3], M3) {
        let t =
            vjoint_reference::convert::to_rows(&vjoint_reference::kinematics::pose(self.model, q));
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            r[i].copy_from_slice(&t[i][..3]);
        }
        ([t[0][3], t[1][3], t[2][3]], r)
    }

    fn jacobian(&self, q: &[f64]) -> Vec<Vec<f64>> {
        vjoint_reference::convert::to_rows(&vjoint_reference::jacobian::task_jacobian(
            self.model, q,
        ))
    }

    /// `[p_d - p; log(R_d R^T)]` on the task rows.
    fn error(&self, q: &[f64], p: [f64; 3], r: &M3) -> Vec<f64> {
        let (pos, rot) = self.pose(q);
        let w = rotation_vector(&mat3_mul_t(r, &rot));
        let full = [
            p[0] - pos[0],
            p[1] - pos[1],
            p[2] - pos[2],
            w[0],
            w[1],
            w[2],
        ];
        self.rows.iter().map(|&i| full[i]).collect()
    }

    /// Damped Newton from `guess` to the pose `(p, r)`; `None` if it does not converge.
    fn solve(&self, guess: &[f64], p: [f64; 3], r: &M3) -> Option<Vec<f64>> {
        let mut q = guess.to_vec();
        for _ in 0..30 {
            let e = self.error(&q, p, r);
            if norm(&e) < IK_TOLERANCE {
                return Some(q);
            }
            let dq = damped_step(&self.jacobian(&q), &e, 1e-10);
            if !dq.iter().all(|x| x.is_finite()) {
                return None;
            }
            for (x, d) in q.iter_mut().zip(&dq) {
                *x += d;
            }
        }
        (norm(&self.error(&q, p, r)) < IK_TOLERANCE).then_some(q)
    }

    /// The signed singular measure: `det J` (square), the cofactor vector of `J` (one
    /// redundant joint, its sign read against a reference), else `sigma_min`.
    fn measure(&self, q: &[f64]) -> Vec<f64> {
        let j = self.jacobian(q);
        let (m, n) = (j.len(), self.n());
        if m == n {
            vec![determinant(&j)]
        } else if n == m + 1 {
            (0..n)
                .map(|c| {
                    let minor: Vec<Vec<f64>> = j
                        .iter()
                        .map(|row| (0..n).filter(|&k| k != c).map(|k| row[k]).collect())
                        .collect();
                    let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
                    sign * determinant(&minor)
                })
                .collect()
        } else {
            vec![smallest_singular(&j).0]
        }
    }

    /// Position limits `(lo, hi)` per real joint (`None`: unlimited).
    fn position_limits(&self) -> Vec<Option<[f64; 2]>> {
        self.model
            .joints
            .iter()
            .map(|j| j.limits.position)
            .collect()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `dq = A^T (A A^T + lambda2 I)^-1 e` (Gaussian elimination with partial pivoting).
fn damped_step(a: &[Vec<f64>], e: &[f64], lambda2: f64) -> Vec<f64> {
    let m = a.len();
    let mut g = gram(a);
    for (i, row) in g.iter_mut().enumerate() {
        row[i] += lambda2;
    }
    let y = solve_linear(g, e.to_vec()).unwrap_or_else(|| vec![f64::NAN; m]);
    let n = a.first().map_or(0, Vec::len);
    (0..n)
        .map(|c| (0..m).map(|r| a[r][c] * y[r]).sum())
        .collect()
}

fn solve_linear(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c] == 0.0 {
            return None;
        }
        a.swap(p, c);
        b.swap(p, c);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Smallest singular value and left singular vector; the second-weakest left singular vector.
fn smallest_singular(j: &[Vec<f64>]) -> (f64, Vec<f64>, Vec<f64>) {
    let (values, vectors) = symmetric_eigen(&gram(j));
    let col = |k: usize| -> Vec<f64> { vectors.iter().map(|row| row[k]).collect() };
    let second = if values.len() > 1 {
        col(1)
    } else {
        vec![0.0; j.len()]
    };
    (
        values.first().copied().unwrap_or(0.0).max(0.0).sqrt(),
        col(0),
        second,
    )
}

// ---------------------------------------------------------------------------------------------
// Finding a crossing path.

/// The position part (base frame) of a task-row vector.
fn position_part(arm: &Arm<'_>, v: &[f64]) -> [f64; 3] {
    let mut p = [0.0; 3];
    for (&i, &x) in arm.rows.iter().zip(v) {
        if i < 3 {
            p[i] = x;
        }
    }
    p
}

fn unit3(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = norm(&v);
    (n > 1e-6).then(|| v.map(|x| x / n))
}

/// `v` with its component along the unit `u` removed.
fn orthogonal_to(v: [f64; 3], u: [f64; 3]) -> [f64; 3] {
    let a = dot(&v, &u);
    [0, 1, 2].map(|i| v[i] - a * u[i])
}

/// The scalar measure, its sign read against `reference` (the cofactor vector's direction).
fn signed(measure: &[f64], reference: &[f64]) -> f64 {
    if measure.len() == 1 {
        measure[0]
    } else {
        dot(measure, reference)
    }
}

/// Project `q` onto the singular set: Gauss-Newton on the signed measure (its gradient by
/// central differences). `None` if it does not get there.
fn project_singular(arm: &Arm<'_>, q: &[f64], zero: f64) -> Option<Vec<f64>> {
    let mut q = q.to_vec();
    let n = arm.n();
    for _ in 0..30 {
        let c = arm.measure(&q);
        if norm(&c) < zero {
            return Some(q);
        }
        let h = 1e-6;
        // Rows: components of the measure; columns: joints.
        let mut g = vec![vec![0.0; n]; c.len()];
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let (cp, cm) = (arm.measure(&qp), arm.measure(&qm));
            for r in 0..c.len() {
                g[r][k] = (cp[r] - cm[r]) / (2.0 * h);
            }
        }
        let lambda2 = 1e-12 * gram(&g).iter().enumerate().map(|(i, r)| r[i]).sum::<f64>();
        let dq = damped_step(&g, &c.iter().map(|x| -x).collect::<Vec<_>>(), lambda2);
        if !dq.iter().all(|x| x.is_finite()) {
            return None;
        }
        for (x, d) in q.iter_mut().zip(&dq) {
            *x += d;
        }
    }
    (norm(&arm.measure(&q)) < zero).then_some(q)
}

/// The crossing configurations tried for a family point: tilted ones first, then the point.
fn crossing_configurations(
    arm: &Arm<'_>,
    q_f: &[f64],
    tilt: f64,
    zero: f64,
) -> Vec<(Vec<f64>, [f64; 3])> {
    let mut out = Vec::new();
    let orientation_rows: Vec<usize> = (0..arm.rows.len()).filter(|&k| arm.rows[k] >= 3).collect();
    if !orientation_rows.is_empty() && tilt > 0.0 {
        let (_, r_f) = arm.pose(q_f);
        let j = arm.jacobian(q_f);
        for axis in 0..3 {
            let mut e = vec![0.0; arm.rows.len()];
            for &k in &orientation_rows {
                if arm.rows[k] == 3 + axis {
                    e[k] = tilt;
                }
            }
            let dq = damped_step(&j, &e, 1e-6);
            let moved: Vec<f64> = q_f.iter().zip(&dq).map(|(a, b)| a + b).collect();
            if let Some(q_s) = project_singular(arm, &moved, zero) {
                let (_, r_s) = arm.pose(&q_s);
                let w = rotation_vector(&mat3_mul_t(&r_s, &r_f));
                let far = q_s.iter().zip(q_f).any(|(a, b)| (a - b).abs() > 0.2);
                if !far && norm(&w) > 0.3 * tilt && norm(&w) < 3.0 * tilt {
                    out.push((q_s, w));
                }
            }
        }
    }
    out.push((q_f.to_vec(), [0.0; 3]));
    out
}

/// The lost direction at `q_s` split into its position and rotation parts (base frame), and
/// the second-weakest task direction's position part.
fn lost_parts(arm: &Arm<'_>, q_s: &[f64]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let (_, lost, second) = smallest_singular(&arm.jacobian(q_s));
    let mut w = [0.0; 3];
    for (&i, &x) in arm.rows.iter().zip(&lost) {
        if i >= 3 {
            w[i - 3] = x;
        }
    }
    (position_part(arm, &lost), w, position_part(arm, &second))
}

/// The path shapes tried at a crossing configuration: lines in the range of `J` at constant
/// orientation, lines that cross the lost direction's position part with a compensating turn
/// of `2 tilt` (an orientation loss that moves the control point), and out-and-back paths
/// along the lost direction's position part (first for a lost position).
fn shapes(arm: &Arm<'_>, q_s: &[f64], loss: Loss, options: &TourOptions) -> Vec<PathShape> {
    let (u_p, u_w, second) = lost_parts(arm, q_s);
    let u = unit3(u_p);
    let position_rows: Vec<usize> = arm.rows.iter().copied().filter(|&i| i < 3).collect();
    let controlled = |v: [f64; 3]| {
        let mut w = [0.0; 3];
        for &i in &position_rows {
            w[i] = v[i];
        }
        w
    };
    let mut directions: Vec<[f64; 3]> = Vec::new();
    let mut push = |v: [f64; 3]| {
        let v = match u {
            Some(u) => orthogonal_to(v, u),
            None => v,
        };
        if let Some(d) = unit3(controlled(v))
            && directions.iter().all(|c| dot(c, &d).abs() < 0.99)
        {
            directions.push(d);
        }
    };
    push(second);
    for axis in 0..3 {
        let mut e = [0.0; 3];
        e[axis] = 1.0;
        push(e);
    }
    let mut out: Vec<PathShape> = Vec::new();
    let out_and_back = |u: [f64; 3]| {
        [
            PathShape::OutAndBack { direction: u },
            PathShape::OutAndBack {
                direction: u.map(|x| -x),
            },
        ]
    };
    if let (Loss::Position, Some(u)) = (loss, u) {
        out.extend(out_and_back(u));
    }
    out.extend(directions.iter().map(|&direction| PathShape::Line {
        direction,
        turn: [0.0; 3],
    }));
    // Across the lost direction's position part, turning about the lost rotation so that the
    // tangent stays in the range: h (d . u_p) + (theta / 2) |u_w| = 0, |theta| = 2 tilt.
    let (up, uw) = (norm(&u_p), norm(&u_w));
    if let Some(u) = u
        && uw > 1e-6
        && options.tilt > 0.0
    {
        let ratio = options.tilt * uw / (options.half_length * up);
        if ratio < 1.0 {
            let gamma = ratio / (1.0 - ratio * ratio).sqrt();
            for d in &directions {
                for sign in [1.0, -1.0] {
                    let Some(direction) = unit3([0, 1, 2].map(|i| d[i] + sign * gamma * u[i]))
                    else {
                        continue;
                    };
                    let theta = -2.0 * options.half_length * dot(&direction, &u_p) / uw;
                    out.push(PathShape::Line {
                        direction,
                        turn: u_w.map(|x| theta * x / uw),
                    });
                }
            }
        }
    }
    if let (Loss::Orientation, Some(u)) = (loss, u) {
        out.extend(out_and_back(u));
    }
    out
}

/// Position on `shape` at path parameter `sigma` in `[-1, 1]`.
fn shape_position(shape: PathShape, p: [f64; 3], h: f64, sigma: f64) -> [f64; 3] {
    match shape {
        PathShape::Line { direction: d, .. } => [0, 1, 2].map(|i| p[i] + sigma * h * d[i]),
        PathShape::OutAndBack { direction: d } => {
            [0, 1, 2].map(|i| p[i] - h * sigma * sigma * d[i])
        }
    }
}

/// `Rot(w, fraction) r`: `r` turned by the fraction `fraction` of the rotation vector `w`.
fn turned(w: [f64; 3], fraction: f64, r: &M3) -> M3 {
    let angle = norm(&w);
    if angle == 0.0 || fraction == 0.0 {
        return *r;
    }
    mat3_mul(&rotation_about(w.map(|x| x / angle), fraction * angle), r)
}

/// Orientation on `shape` at path parameter `sigma`.
fn shape_rotation(shape: PathShape, r: &M3, sigma: f64) -> M3 {
    match shape {
        PathShape::Line { turn, .. } => turned(turn, 0.5 * sigma, r),
        PathShape::OutAndBack { .. } => *r,
    }
}

/// Time (s) at which a path (either shape: `sigma = -1 + 2 s(t / T)`) reaches parameter
/// `sigma`.
fn path_time(sigma: f64, duration: f64) -> f64 {
    // Inverse of the quintic by bisection (it is monotone on [0, 1]).
    let inverse = |y: f64| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if quintic(mid).0 < y {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    duration * inverse(0.5 * (sigma + 1.0))
}

/// The joint velocities `dq/dsigma` at the crossing of the branches through it:
/// `w = J^+ x'(0) + alpha v`, `v` a null motion of `J`, `alpha` a root of the second-order
/// condition along the lost direction `u`: `1/2 H_u[w, w] = 1/2 u . x''(0)` (the path's own
/// curvature along `u`: zero for a line, `-2 h d . u_p` out and back), `H_u` the Hessian of
/// `u . F` by central second differences.
fn branch_tangents(
    arm: &Arm<'_>,
    q_s: &[f64],
    shape: PathShape,
    (p_s, r_s): ([f64; 3], M3),
    h: f64,
) -> Result<Vec<Vec<f64>>, String> {
    let j = arm.jacobian(q_s);
    let scale2: f64 = gram(&j).iter().enumerate().map(|(i, r)| r[i]).sum();
    let (_, lost, _) = smallest_singular(&j);
    let (w0, curvature) = match shape {
        PathShape::Line { direction, turn } => {
            let full = [
                h * direction[0],
                h * direction[1],
                h * direction[2],
                0.5 * turn[0],
                0.5 * turn[1],
                0.5 * turn[2],
            ];
            let t: Vec<f64> = arm.rows.iter().map(|&i| full[i]).collect();
            (damped_step(&j, &t, 1e-12 * scale2), 0.0)
        }
        PathShape::OutAndBack { direction } => (
            vec![0.0; arm.n()],
            -2.0 * h * dot(&direction, &position_part(arm, &lost)),
        ),
    };
    // H_u[w, w] = -(e(q + eps w) + e(q - eps w)) . u / eps^2, the error being x_s - F(q).
    let eps = 1e-4;
    let hessian = |w: &[f64]| -> f64 {
        let plus: Vec<f64> = q_s.iter().zip(w).map(|(a, b)| a + eps * b).collect();
        let minus: Vec<f64> = q_s.iter().zip(w).map(|(a, b)| a - eps * b).collect();
        let e = arm.error(&plus, p_s, &r_s);
        let f = arm.error(&minus, p_s, &r_s);
        -e.iter()
            .zip(&f)
            .zip(&lost)
            .map(|((a, b), u)| (a + b) * u)
            .sum::<f64>()
            / (eps * eps)
    };
    let polar = |a: &[f64], b: &[f64]| -> f64 {
        let sum: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + y).collect();
        let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
        0.25 * (hessian(&sum) - hessian(&diff))
    };
    let jt: Vec<Vec<f64>> = (0..arm.n())
        .map(|c| j.iter().map(|row| row[c]).collect())
        .collect();
    let (_, vectors) = symmetric_eigen(&gram(&jt));
    let nulls = (arm.n() + 1).saturating_sub(arm.rows.len()).min(arm.n());
    // The null motions as the principal axes of H_u on the null space (with one redundant
    // joint the null space is two-dimensional: a self-motion and the singular one, mixed).
    let basis: Vec<Vec<f64>> = (0..nulls)
        .map(|k| vectors.iter().map(|row| row[k]).collect())
        .collect();
    let form: Vec<Vec<f64>> = basis
        .iter()
        .map(|a| basis.iter().map(|b| polar(a, b)).collect())
        .collect();
    let (_, axes) = symmetric_eigen(&form);
    let mut tangents = Vec::new();
    for k in 0..nulls {
        let v: Vec<f64> = (0..arm.n())
            .map(|i| (0..nulls).map(|l| axes[l][k] * basis[l][i]).sum())
            .collect();
        let a = 0.5 * hessian(&v);
        let b = polar(&w0, &v);
        let c = 0.5 * hessian(&w0) - 0.5 * curvature;
        let roots: Vec<f64> = if a.abs() <= 1e-9 * (b.abs() + c.abs()) {
            if b.abs() > 0.0 {
                vec![-c / b]
            } else {
                Vec::new()
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                Vec::new()
            } else {
                let r = disc.sqrt();
                vec![(-b + r) / (2.0 * a), (-b - r) / (2.0 * a)]
            }
        };
        for alpha in roots {
            let w: Vec<f64> = w0.iter().zip(&v).map(|(x, y)| x + alpha * y).collect();
            if w.iter().all(|x| x.is_finite()) && norm(&w) > 0.0 {
                tangents.push(w);
            }
        }
    }
    if tangents.is_empty() {
        return Err(
            "no real branch through the crossing (the path leaves the workspace there)".into(),
        );
    }
    Ok(tangents)
}

/// Follow the exact solution along `shape` outward from `q_s` on both sides (a secant
/// predictor, a damped Newton corrector); `Err(why)` when it is not an acceptable crossing.
fn follow(
    arm: &Arm<'_>,
    q_s: &[f64],
    shape: PathShape,
    options: &TourOptions,
) -> Result<Crossing, String> {
    let (p_s, r_s) = arm.pose(q_s);
    let h = options.half_length;
    let mut first_error = None;
    for tangent in branch_tangents(arm, q_s, shape, (p_s, r_s), h)? {
        match follow_branch(arm, q_s, shape, options, &tangent) {
            Ok(c) => return Ok(c),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or_default())
}

/// [`follow`] on the branch leaving `q_s` with `dq/dsigma = tangent`.
fn follow_branch(
    arm: &Arm<'_>,
    q_s: &[f64],
    shape: PathShape,
    options: &TourOptions,
    tangent: &[f64],
) -> Result<Crossing, String> {
    let (p_s, r_s) = arm.pose(q_s);
    let h = options.half_length;
    let half = STEPS / 2;
    let step = 1.0 / half as f64;
    let mut sides: Vec<Vec<(f64, Vec<f64>)>> = Vec::new();
    for side in [-1.0, 1.0] {
        let mut q = q_s.to_vec();
        let mut previous: Option<Vec<f64>> = None;
        let mut samples = Vec::with_capacity(half);
        for k in 1..=half {
            let sigma = side * k as f64 * step;
            let predicted: Vec<f64> = match &previous {
                Some(p) => q.iter().zip(p).map(|(a, b)| 2.0 * a - b).collect(),
                None => q.iter().zip(tangent).map(|(a, t)| a + sigma * t).collect(),
            };
            let target = shape_position(shape, p_s, h, sigma);
            let next = arm
                .solve(&predicted, target, &shape_rotation(shape, &r_s, sigma))
                .ok_or_else(|| {
                    format!("the exact solution ends at sigma = {sigma:.3} (the path leaves the workspace)")
                })?;
            let jump = next
                .iter()
                .zip(&q)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            if jump > MAX_JOINT_STEP {
                return Err(format!(
                    "the exact solution jumps by {jump:.2} at sigma = {sigma:.3} (it flips a joint instead of crossing)"
                ));
            }
            previous = Some(std::mem::replace(&mut q, next.clone()));
            samples.push((sigma, next));
        }
        sides.push(samples);
    }
    let mut samples: Vec<(f64, Vec<f64>)> = sides[0].iter().rev().cloned().collect();
    samples.extend(sides[1].iter().cloned());
    assess(arm, q_s, shape, options, &samples, (p_s, r_s))
}

/// The checks of a followed candidate: one sign change, limits, rates.
fn assess(
    arm: &Arm<'_>,
    q_s: &[f64],
    shape: PathShape,
    options: &TourOptions,
    samples: &[(f64, Vec<f64>)],
    (p_s, r_s): ([f64; 3], M3),
) -> Result<Crossing, String> {
    let measures: Vec<Vec<f64>> = samples.iter().map(|(_, q)| arm.measure(q)).collect();
    // The signed measure along the path: `det J` as it is; the cofactor vector's norm with
    // the sign tracked from sample to sample (it turns continuously away from the crossing
    // and reverses through it).
    let mut series = vec![signed(&measures[0], &measures[0]).signum() * norm(&measures[0])];
    let mut flips = Vec::new();
    for k in 1..measures.len() {
        let s = signed(&measures[k], &measures[k - 1]);
        let value = if measures[k].len() == 1 {
            measures[k][0]
        } else {
            series[k - 1].signum() * s.signum() * norm(&measures[k])
        };
        if value * series[k - 1] < 0.0 {
            flips.push(k);
        }
        series.push(value);
    }
    if flips.len() != 1 {
        return Err(format!(
            "the signed singular measure changes sign {} times along the exact solution (wanted once)",
            flips.len()
        ));
    }
    let limits = arm.position_limits();
    let mut margin = f64::INFINITY;
    for (_, q) in samples {
        for (x, l) in q.iter().zip(&limits) {
            if let Some([lo, hi]) = l {
                let m = ((x - lo).min(hi - x)) / (hi - lo);
                margin = margin.min(m);
            }
        }
    }
    if margin < LIMIT_MARGIN {
        return Err(format!(
            "the exact solution comes within {:.1} % of a position limit (margin {:.0} %)",
            100.0 * margin.max(0.0),
            100.0 * LIMIT_MARGIN
        ));
    }
    let times: Vec<f64> = samples
        .iter()
        .map(|(s, _)| path_time(*s, options.duration))
        .collect();
    let mut rate = (0.0f64, 0usize);
    for k in 1..samples.len() {
        let dt = times[k] - times[k - 1];
        if dt <= 0.0 {
            continue;
        }
        for (i, joint) in arm.model.joints.iter().enumerate() {
            if let Some(v) = joint.limits.velocity {
                let r = (samples[k].1[i] - samples[k - 1].1[i]).abs() / dt / v;
                if r > rate.0 {
                    rate = (r, i);
                }
            }
        }
    }
    if rate.0 > RATE_MARGIN {
        return Err(format!(
            "the exact solution needs {:.0} % of {}'s velocity limit (at most {:.0} %)",
            100.0 * rate.0,
            arm.model.joints[rate.1].name,
            100.0 * RATE_MARGIN
        ));
    }
    let k = flips[0];
    Ok(Crossing {
        q_singular: q_s.to_vec(),
        q_start: samples[0].1.clone(),
        shape,
        half_length: options.half_length,
        crossing_position: p_s,
        rotation: r_s,
        tilt: [0.0; 3],
        crossing_time: 0.5 * (times[k] + times[k - 1]),
        measure: (series[0], series[series.len() - 1]),
        exact_rate: rate,
        limit_margin: margin,
        duration: options.duration,
    })
}

/// A crossing path for `family`, or why there is none.
pub fn plan_family(
    model: &Model,
    analysis: &Analysis,
    family: &Family,
    options: &TourOptions,
) -> Plan {
    let real = model.without_virtual_joints();
    let arm = Arm::new(&real);
    let zero = measure_zero(&arm, analysis);
    // Why the candidates failed: (the first message of each kind, how many).
    let mut failures: Vec<(String, usize)> = Vec::new();
    let mut tried = 0usize;
    // The full extent first, then half and a quarter of it: near a joint limit or the edge
    // of the workspace a shorter path may still cross (the Panda's stretched elbow lies 0.4
    // rad from q4's upper limit, and the branch that crosses it goes past the limit 20 mm
    // into the workspace).
    let shorter: Vec<TourOptions> = PATH_FRACTIONS
        .iter()
        .map(|f| TourOptions {
            half_length: f * options.half_length,
            ..options.clone()
        })
        .collect();
    for point in family.points.iter().take(options.points.max(1)) {
        let q_f = centred(&real, &point.q);
        for (q_s, tilt) in crossing_configurations(&arm, &q_f, options.tilt, zero) {
            for options in &shorter {
                for shape in shapes(&arm, &q_s, family.loss, options) {
                    tried += 1;
                    match follow(&arm, &q_s, shape, options) {
                        Ok(mut c) => {
                            c.tilt = tilt;
                            return Plan::Crossed(Box::new(c));
                        }
                        Err(why) => {
                            let kind = |w: &str| -> String {
                                w.chars().filter(|c| !c.is_ascii_digit()).collect()
                            };
                            match failures.iter_mut().find(|(w, _)| kind(w) == kind(&why)) {
                                Some((_, n)) => *n += 1,
                                None => failures.push((why, 1)),
                            }
                        }
                    }
                }
            }
        }
    }
    failures.sort_by_key(|f| std::cmp::Reverse(f.1));
    Plan::Uncrossable(format!(
        "none of {tried} candidate paths (lines of {} mm and out-and-back paths half as deep, through {} configuration(s) of the family, tilted and not) has an exact solution that crosses it within the limits: {}",
        PATH_FRACTIONS
            .map(|f| format!("{:.0}", 2e3 * f * options.half_length))
            .join(", "),
        family.points.len().min(options.points.max(1)),
        failures
            .iter()
            .map(|(w, n)| format!("{n} x {w}"))
            .collect::<Vec<_>>()
            .join("; ")
    ))
}

/// `q` with every revolute joint moved by whole turns to the middle of its position range
/// (the same pose, the most room to move).
fn centred(model: &Model, q: &[f64]) -> Vec<f64> {
    let turn = 2.0 * std::f64::consts::PI;
    q.iter()
        .zip(&model.joints)
        .map(|(&x, joint)| match (joint.kind, joint.limits.position) {
            (vjoint_model::JointKind::Revolute, Some([lo, hi])) => {
                let mid = 0.5 * (lo + hi);
                (-3..=3)
                    .map(|k| x + k as f64 * turn)
                    .filter(|y| *y >= lo && *y <= hi)
                    .min_by(|a, b| (a - mid).abs().total_cmp(&(b - mid).abs()))
                    .unwrap_or(x)
            }
            _ => x,
        })
        .collect()
}

/// The measure's "zero" for the projection onto the singular set: `1e-10` of the Jacobian's
/// scale raised to the measure's degree (a determinant, or the cofactor vector's norm
/// `sqrt(det J J^T)`, is a product of `m` singular values).
fn measure_zero(arm: &Arm<'_>, analysis: &Analysis) -> f64 {
    1e-10 * analysis.scale.powi(arm.rows.len() as i32)
}

// ---------------------------------------------------------------------------------------------
// The scenario file of a crossing.

/// A TOML float that reads back to the same `f64`.
fn f(x: f64) -> String {
    format!("{x:?}")
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|&x| f(x)).collect::<Vec<_>>().join(", ")
    )
}

fn fmt3(v: [f64; 3]) -> String {
    format!("[{:.3}, {:.3}, {:.3}]", v[0], v[1], v[2])
}

/// `wrist`, `shoulder (head)` -> `shoulder-head`: a label usable in a file name.
fn slug(label: &str) -> String {
    let s: String = label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    s.split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// One sentence on the path: its shape, length, tilt and where the exact solution crosses.
pub fn describe_crossing(c: &Crossing, square: bool) -> String {
    let shape = match c.shape {
        PathShape::Line { direction, turn } => {
            let angle = norm(&turn);
            format!(
                "a {:.0} mm line along {}{}",
                2e3 * c.half_length,
                fmt3(direction),
                if angle > 0.0 {
                    format!(
                        " turning {:.1} mrad about {} (the lost rotation, so the path stays in the range of J)",
                        1e3 * angle,
                        fmt3(turn.map(|x| x / angle))
                    )
                } else {
                    String::new()
                }
            )
        }
        PathShape::OutAndBack { direction } => format!(
            "{:.0} mm out to the crossing and back along {} (turning there without a stop)",
            1e3 * c.half_length,
            fmt3(direction.map(|x| -x))
        ),
    };
    let tilt = norm(&c.tilt);
    let tilt = if tilt > 0.0 {
        format!(
            ", the orientation held at the family point's turned {:.1} mrad about {}",
            1e3 * tilt,
            fmt3(c.tilt.map(|x| x / tilt))
        )
    } else {
        ", the orientation held at the family point's".to_string()
    };
    format!(
        "{shape} in {} s{tilt}; the exact solution crosses at t = {:.2} s ({} {:+.2e} -> {:+.2e}), peak exact rate {:.0} % of the limit, {}",
        c.duration,
        c.crossing_time,
        if square {
            "det J"
        } else {
            "signed sqrt(det J J^T)"
        },
        c.measure.0,
        c.measure.1,
        100.0 * c.exact_rate.0,
        if c.limit_margin.is_finite() {
            format!(
                "{:.0} % of the range from a position limit",
                100.0 * c.limit_margin
            )
        } else {
            "no position limits".to_string()
        },
    )
}

/// The scenario file of a crossing (the format of [`crate::scenario_file`]; `spec` relative to
/// the file). Every number is written so that it reads back to the same `f64`.
pub fn scenario_text(
    name: &str,
    title: &str,
    description: &str,
    spec: &str,
    c: &Crossing,
    options: &TourOptions,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `vjoint tour` (seed {}): a path whose exact solution crosses one singular family.\n# Rerun with `vjoint simulate FILE.toml`; the tour's model-error column is\n# `vjoint simulate FILE.toml --plant model-error` (its first seed, 1, is the tour's default).",
        options.seed
    );
    let _ = writeln!(
        s,
        "name = {name:?}\ntitle = {title:?}\ndescription = {description:?}"
    );
    let _ = writeln!(s, "spec = {spec:?}\nsettle = {}\n", f(options.settle));
    let _ = writeln!(
        s,
        "# The exact solution at the start of the path (at rest); the orientation is the control\n# point's there, held along the path."
    );
    let _ = writeln!(s, "[start]\nq = {}\n", list(&c.q_start));
    let p = c.crossing_position;
    let h = c.half_length;
    match c.shape {
        PathShape::Line { turn, .. } => {
            let to = shape_position(c.shape, p, h, 1.0);
            let angle = norm(&turn);
            let turn = if angle > 0.0 {
                format!(
                    "turn = {{ axis = {}, angle = {} }}\n",
                    list(&turn.map(|x| x / angle)),
                    f(angle)
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "[[path]]\nkind = \"line\"\nto = {}\nduration = {}\n{turn}",
                list(&to),
                f(options.duration)
            );
        }
        PathShape::OutAndBack { .. } => {
            let _ = writeln!(
                s,
                "[[path]]        # out to the crossing configuration's position and back, turning there without a stop\nkind = \"reach\"\nto = {}\nduration = {}\n",
                list(&p),
                f(options.duration)
            );
        }
    }
    let _ = writeln!(
        s,
        "[plant]\nruns = \"both\"\nnoise = {{ q_std = 1e-5, qd_std = 1e-3, seed = {} }}\ndelay_steps = 1\nfriction = 0.05",
        options.seed
    );
    s
}

// ---------------------------------------------------------------------------------------------
// Running the tour.

/// Summarise one run into a row of the table.
pub fn row(model: &Model, run: &Run, plant: TourPlant) -> TourRow {
    let mut max_error = 0.0f64;
    let mut peak: Option<(f64, usize)> = None;
    let mut crossed = Vec::new();
    let mut saturated = 0usize;
    for r in &run.records {
        let e = [0, 1, 2].map(|i| r.desired[i] - r.actual[i]);
        max_error = max_error.max(1e3 * norm(&e));
        saturated += r.saturated as usize;
        for (i, joint) in model.joints.iter().enumerate() {
            let (Some(&q), Some(&qd)) = (r.q.get(i), r.qd.get(i)) else {
                continue;
            };
            if let Some(v) = joint.limits.velocity {
                let ratio = qd.abs() / v;
                if peak.is_none_or(|(m, _)| ratio > m) {
                    peak = Some((ratio, i));
                }
                if ratio > 1.0 {
                    push_unique(&mut crossed, format!("{} velocity", joint.name));
                }
            }
            if let Some([lo, hi]) = joint.limits.position
                && (q < lo || q > hi)
            {
                push_unique(&mut crossed, format!("{} position", joint.name));
            }
        }
    }
    let diverged = match &run.outcome {
        Outcome::Completed => None,
        Outcome::Diverged { t, reason } => Some(format!("diverged at {t:.2} s: {reason}")),
    };
    let saturated = saturated as f64 / run.records.len().max(1) as f64;
    let mut failures = Vec::new();
    if let Some(d) = &diverged {
        failures.push(d.clone());
    }
    if max_error.is_nan() || max_error > MAX_ERROR_MM {
        failures.push(format!("{max_error:.3} mm > {MAX_ERROR_MM} mm"));
    }
    if saturated > 0.0 {
        failures.push(format!("saturated {}", percent(saturated)));
    }
    if !crossed.is_empty() {
        failures.push(format!("crossed {}", crossed.join(", ")));
    }
    TourRow {
        controller: run.controller.clone(),
        plant,
        max_error_mm: max_error,
        peak_rate: peak.map(|(r, i)| (r, model.joints[i].name.clone())),
        saturated,
        limits_crossed: crossed,
        diverged,
        judged: plant.judged() && JUDGED.contains(&run.controller.as_str()),
        failures,
    }
}

/// `12.3 %`, `<0.1 %` for a small non-zero fraction, `0 %`.
fn percent(fraction: f64) -> String {
    if fraction == 0.0 {
        "0 %".to_string()
    } else if fraction < 1e-3 {
        "<0.1 %".to_string()
    } else {
        format!("{:.1} %", 100.0 * fraction)
    }
}

fn push_unique(v: &mut Vec<String>, s: String) {
    if !v.contains(&s) {
        v.push(s);
    }
}

/// The spec the tour runs: the input's own virtual layout, or the one
/// [`vjoint_analysis::suggest::suggest`] proposes when it has none. Returns `(spec text,
/// model, layout sentence, analysis)`.
fn layout(
    model: &Model,
    src: &str,
    file: &str,
    options: &TourOptions,
) -> Result<(String, Model, String, Analysis), String> {
    let analysis = analyse(model, &options.search);
    if model.n_virtual() > 0 {
        return Ok((
            src.to_string(),
            model.clone(),
            format!("the spec's ({} virtual joints)", model.n_virtual()),
            analysis,
        ));
    }
    let proposal = vjoint_analysis::suggest::suggest(model, src, file, analysis)?;
    let covered = proposal.covered.iter().filter(|&&c| c).count();
    let sentence = format!(
        "the spec has no virtual joints: the layout `vjoint suggest` proposes ({} virtual joint(s): {}; covers {covered} of {} families)",
        proposal.joints.len(),
        proposal
            .joints
            .iter()
            .map(|j| format!("{} {}", j.name, j.kind.as_str()))
            .collect::<Vec<_>>()
            .join(", "),
        proposal.covered.len()
    );
    Ok((proposal.spec, proposal.model, sentence, proposal.analysis))
}

/// Run the tour of the spec at `spec` and write its files into `out`: the spec the scenario
/// files name (`<robot>.toml`, the input's text, or the augmented spec when the input has no
/// virtual joints) and one scenario file per crossed family.
///
/// # Errors
/// The spec does not load (its diagnostics, one per line), a file cannot be written, or the
/// spec's dimensions are not among the reference kernels'.
pub fn run_tour(spec: &Path, out: &Path, options: &TourOptions) -> Result<Tour, String> {
    let file = spec.display().to_string();
    let checked = vjoint_model::load(spec).map_err(|e| {
        e.errors
            .iter()
            .map(|d| d.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    })?;
    let src = std::fs::read_to_string(spec).map_err(|e| format!("{file}: cannot read: {e}"))?;
    let (spec_text, model, layout, analysis) = layout(&checked.model, &src, &file, options)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let spec_name = format!("{}.toml", model.name);
    let spec_file = out.join(&spec_name);
    std::fs::write(&spec_file, &spec_text)
        .map_err(|e| format!("{}: cannot write: {e}", spec_file.display()))?;
    let square = model.task_dim() == model.n_real();
    let mut kernels = String::new();
    let mut families = Vec::new();
    for (k, family) in analysis.families.iter().enumerate() {
        let plan = plan_family(&model, &analysis, family, options);
        let mut tour = FamilyTour {
            family: family.clone(),
            plan: plan.clone(),
            file: None,
            rows: Vec::new(),
        };
        if let Plan::Crossed(c) = &plan {
            let name = format!(
                "{}_f{}_{}",
                model.name,
                k + 1,
                slug(&family.label).replace('-', "_")
            );
            let title = format!(
                "{} through family {} ({}: {})",
                model.name,
                k + 1,
                family.label,
                family.condition
            );
            let text = scenario_text(
                &name,
                &title,
                &describe_crossing(c, square),
                &spec_name,
                c,
                options,
            );
            let path = out.join(format!("{name}.toml"));
            std::fs::write(&path, &text)
                .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
            let scenario = crate::scenarios::load(&path).map_err(|e| {
                e.errors
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join("\n")
            })?;
            kernels = scenario.kernels.describe();
            tour.rows = run_family(&scenario, options)?;
            tour.file = Some(path);
        }
        families.push(tour);
    }
    Ok(Tour {
        robot: model.name.clone(),
        layout,
        spec_file,
        kernels,
        families,
        square,
        options: options.clone(),
    })
}

/// Every controller of the tour on every plant of the tour, as table rows (plants outer),
/// through the one entry point [`run_scenario`]: the ideal plant, the scenario file's noisy
/// plant, and the ideal plant under the model error of [`TourPlant::ModelError`] seeded by
/// [`TourOptions::seed`].
fn run_family(scenario: &Scenario, options: &TourOptions) -> Result<Vec<TourRow>, String> {
    let mut rows = Vec::new();
    for &plant in &options.plants {
        let mut with_error;
        let (scenario, choice) = match plant {
            TourPlant::Ideal => (scenario, PlantChoice::Ideal),
            TourPlant::Noisy => (scenario, PlantChoice::Realistic),
            TourPlant::ModelError => {
                with_error = scenario.clone();
                with_error.plant.model_error = Some(ModelErrorSpec {
                    mass: 0.1,
                    inertia: 0.1,
                    com: 0.005,
                    rotor: 0.1,
                    seeds: vec![options.seed],
                });
                (&with_error, PlantChoice::ModelError)
            }
        };
        let run_options = RunOptions {
            controllers: options.controllers.clone(),
            plants: Some(choice),
            plant_model: None,
        };
        let runs = run_scenario(scenario, &run_options).map_err(|e| e.to_string())?;
        rows.extend(runs.iter().map(|run| row(&scenario.model, run, plant)));
    }
    Ok(rows)
}

/// The tour's table: a line per family (its path, or why it has none), then one row per
/// family, controller and plant.
pub fn table(tour: &Tour) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: tour of {} singular famil{} (seed {}); layout: {}; controllers on the {} kernels",
        tour.robot,
        tour.families.len(),
        if tour.families.len() == 1 { "y" } else { "ies" },
        tour.options.seed,
        tour.layout,
        if tour.kernels.is_empty() {
            "(none run)"
        } else {
            &tour.kernels
        }
    );
    for (k, f) in tour.families.iter().enumerate() {
        let what = match &f.plan {
            Plan::Crossed(c) => describe_crossing(c, tour.square),
            Plan::Uncrossable(why) => format!("NOT CROSSED: {why}"),
        };
        let _ = writeln!(
            s,
            "  family {} ({}: {}): {what}{}",
            k + 1,
            f.family.label,
            f.family.condition,
            f.file
                .as_ref()
                .map_or(String::new(), |p| format!("; {}", p.display()))
        );
    }
    let _ = writeln!(
        s,
        "\n| family | controller | plant | max error (mm) | peak rate / limit | saturated | limits crossed | verdict |\n| --- | --- | --- | ---: | ---: | ---: | --- | --- |"
    );
    for (k, f) in tour.families.iter().enumerate() {
        if let Plan::Uncrossable(_) = f.plan {
            let _ = writeln!(
                s,
                "| {} {} | - | - | - | - | - | - | not crossed (no path within the limits) |",
                k + 1,
                f.family.label
            );
        }
        for r in &f.rows {
            let _ = writeln!(s, "{}", table_row(k, &f.family, r));
        }
    }
    let _ = writeln!(
        s,
        "\nJudged: {} on the ideal and the noisy plant (max position error <= {MAX_ERROR_MM} mm, completed, no saturation, no limit crossed); in brackets: reported, not judged. Overall: {}",
        JUDGED.join(" and "),
        if tour.passed() { "PASS" } else { "FAIL" }
    );
    s
}

fn table_row(k: usize, family: &Family, r: &TourRow) -> String {
    let rate = r
        .peak_rate
        .as_ref()
        .map_or("-".to_string(), |(v, j)| format!("{v:.2} ({j})"));
    let verdict = match (r.judged, r.failures.is_empty()) {
        (true, true) => "pass".to_string(),
        (true, false) => format!("FAIL: {}", r.failures.join("; ")),
        (false, true) => "(ok)".to_string(),
        (false, false) => format!("({})", r.failures.join("; ")),
    };
    let error = if r.diverged.is_some() {
        format!("{:.3} (diverged)", r.max_error_mm)
    } else {
        format!("{:.3}", r.max_error_mm)
    };
    format!(
        "| {} {} | {} | {} | {error} | {rate} | {} | {} | {verdict} |",
        k + 1,
        family.label,
        r.controller,
        r.plant.name(),
        percent(r.saturated),
        if r.limits_crossed.is_empty() {
            "-".to_string()
        } else {
            r.limits_crossed.join(", ")
        }
    )
}

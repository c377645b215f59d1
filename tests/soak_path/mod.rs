//! The soak's random path (`tests/hardening_soak.rs`), shared with the focused replays of its
//! findings (`tests/soak_head_crossing.rs`): segment ends drawn around the PUMA's singular
//! values, minimum-jerk joint segments, and their task-space targets.

// Joint loops index several arrays at once; not every test uses every item.
#![allow(clippy::needless_range_loop, dead_code)]

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{Robot, TaskTarget, control, linalg};
use vjoint_test_support::Rng;
use vjoint_test_support::puma::head_q2;

/// The elbow singularity inside the joint limits (`tan q3 = d4 / a3`, the root near +pi/2).
pub fn elbow_q3() -> f64 {
    vjoint_test_support::puma::elbow_q3() + std::f64::consts::PI
}

/// Where random segment ends are drawn (inside the joint limits, with margin).
const BOX_LO: [f64; 6] = [-1.5, -2.6, 0.0, -1.2, -1.2, -2.0];
const BOX_HI: [f64; 6] = [1.5, 0.2, 3.2, 2.2, 1.2, 2.0];

/// The next segment end from `qa`: random, with one coordinate (by `kind`) forced across a
/// singular value, or a point near the triple singularity.
pub fn next_end(qa: &[f64; 6], kind: usize, rng: &mut Rng) -> [f64; 6] {
    let mut qb = [0.0; 6];
    for i in 0..6 {
        qb[i] = (qa[i] + rng.range(-0.5, 0.5)).clamp(BOX_LO[i], BOX_HI[i]);
    }
    let side = |x: f64| if x > 0.0 { -1.0 } else { 1.0 };
    match kind % 5 {
        0 => qb[4] = side(qa[4]) * rng.range(0.0, 0.6),
        1 => qb[2] = elbow_q3() + side(qa[2] - elbow_q3()) * rng.range(0.0, 0.6),
        2 => {
            let h = head_q2(qb[2]);
            qb[1] = h + side(qa[1] - head_q2(qa[2])) * rng.range(0.0, 0.3);
        }
        3 => {
            // Near the arm straight up (wrist, elbow and head singular at once).
            let q3 = elbow_q3();
            let star = [0.3, head_q2(q3), q3, qa[3], 0.0, qa[5]];
            for i in 0..6 {
                qb[i] = star[i] + rng.range(-0.03, 0.03);
            }
        }
        _ => {}
    }
    if !matches!(kind % 5, 0 | 3) {
        // Only the wrist segments cross q5 = 0.
        qb[4] = if qa[4] >= 0.0 { 1.0 } else { -1.0 } * rng.range(0.3, 1.2);
    }
    if qa[4].abs() < 0.3 || qb[4].abs() < 0.3 {
        // Near q5 = 0, q4 against q6 is self-motion the task cannot see: a path that makes much
        // of it there is one the controller can only catch up with after the pass, at rates past
        // the wrist's 5 rad/s limit (seen: q4 at 5.05 rad/s for |dq4| = |dq6| = 1.27 across
        // the pass). Keep the wrist's roll moves small across the pass, as in the paper's runs.
        for i in [3, 5] {
            qb[i] = (qa[i] + rng.range(-0.3, 0.3)).clamp(BOX_LO[i], BOX_HI[i]);
        }
    }
    qb
}

/// A minimum-jerk joint segment and its task-space target.
pub struct Segment {
    /// Start.
    pub qa: [f64; 6],
    /// End.
    pub qb: [f64; 6],
    /// Start time (s).
    pub t0: f64,
    /// Duration (s).
    pub duration: f64,
}

impl Segment {
    pub fn new(qa: [f64; 6], qb: [f64; 6], t0: f64) -> Self {
        // Peak joint rate 1.875 |dq| / T: at most 1.5 rad/s.
        let dq = (0..6).map(|i| (qb[i] - qa[i]).abs()).fold(0.0, f64::max);
        Segment {
            qa,
            qb,
            t0,
            duration: (1.875 * dq / 1.5).max(0.8),
        }
    }

    /// End time (s).
    pub fn end(&self) -> f64 {
        self.t0 + self.duration
    }

    /// `q`, `qd`, `qdd` at `t`.
    pub fn joint(&self, t: f64) -> ([f64; 6], [f64; 6], [f64; 6]) {
        let tt = self.duration;
        let s = ((t - self.t0) / tt).clamp(0.0, 1.0);
        let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        let v = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / tt;
        let a = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (tt * tt);
        let (mut q, mut qd, mut qdd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        for i in 0..6 {
            let d = self.qb[i] - self.qa[i];
            q[i] = self.qa[i] + d * p;
            qd[i] = d * v;
            qdd[i] = d * a;
        }
        (q, qd, qdd)
    }

    /// Pose, twist `J_r qd` and twist rate `J_r qdd + Jdot qd` of the joint path.
    pub fn target(&self, t: f64) -> TaskTarget {
        let robot = Puma560;
        let ri = robot.info().real_index;
        let (q, qd, qdd) = self.joint(t);
        let j = control::real_columns(&ri, &robot.jacobian(&q));
        let mut tgt = TaskTarget::hold(&robot.pose(&q));
        tgt.velocity = linalg::mat_vec(&j, &qd);
        let jdq = robot.jdot_qdot(&q, &control::augment(&ri, &qd, &[0.0; 10]));
        let jqdd = linalg::mat_vec(&j, &qdd);
        for k in 0..6 {
            tgt.acceleration[k] = jqdd[k] + jdq[k];
        }
        tgt
    }
}

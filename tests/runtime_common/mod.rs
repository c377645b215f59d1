//! Helpers shared by the `runtime_*` tests: shipped models, the PUMA's singular
//! configurations, targets.
#![allow(dead_code)]

use vjoint_generated::puma560::Puma560;
use vjoint_model::Model;
use vjoint_runtime::{Robot, TaskTarget, control, linalg};

pub const D4: f64 = 0.4331;
pub const A2: f64 = 0.4318;
pub const A3: f64 = -0.0203;

pub fn load(name: &str) -> Model {
    let path = format!(
        "{}/generated/robots/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    vjoint_model::load(&path).expect("shipped spec loads").model
}

/// Elbow singularity `d4 c3 - a3 s3 = 0` (the arm straight), the root near -pi/2.
pub fn elbow_q3() -> f64 {
    (D4 / A3).atan()
}

/// Head singularity: the wrist centre's reach in the arm plane `a2 c2 + a3 c23 + d4 s23`
/// (signs of these frames; the paper prints a different arrangement)
/// vanishes (wrist centre over the shoulder, offset by d2 + d3 from axis 1). Bisection in q2.
pub fn head_q2(q3: f64) -> f64 {
    let f = |q2: f64| A2 * q2.cos() + A3 * (q2 + q3).cos() + D4 * (q2 + q3).sin();
    // Bracket a sign change on [-pi, 0].
    let (mut lo, mut hi) = (-std::f64::consts::PI, 0.0);
    let n = 64;
    for k in 0..n {
        let a = -std::f64::consts::PI + std::f64::consts::PI * k as f64 / n as f64;
        let b = a + std::f64::consts::PI / n as f64;
        if f(a) * f(b) <= 0.0 {
            lo = a;
            hi = b;
            break;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A generic PUMA configuration, far from every singularity.
pub const Q_GENERIC: [f64; 6] = [0.3, -0.6, 0.5, 0.4, 0.9, 0.2];

/// A named singular configuration and the joint displacement that leaves it.
pub struct Singular {
    pub name: &'static str,
    pub q: [f64; 6],
    pub direction: [f64; 6],
}

pub fn singular_configurations() -> Vec<Singular> {
    let q3e = elbow_q3();
    let q3 = Q_GENERIC[2];
    vec![
        Singular {
            name: "wrist",
            q: [0.3, -0.6, 0.5, 0.4, 0.0, 0.2],
            direction: [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        },
        Singular {
            name: "elbow",
            q: [0.3, -0.6, q3e, 0.4, 0.9, 0.2],
            direction: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        },
        Singular {
            name: "head",
            q: [0.3, head_q2(q3), q3, 0.4, 0.9, 0.2],
            direction: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        },
        Singular {
            name: "all three",
            q: [0.3, head_q2(q3e), q3e, 0.4, 0.0, 0.2],
            direction: [0.0, 1.0, 1.0, 0.0, 1.0, 0.0],
        },
    ]
}

/// Smallest singular value of the real PUMA Jacobian.
pub fn sigma_min(q: &[f64; 6]) -> f64 {
    let j = control::real_columns(&Puma560.info().real_index, &Puma560.jacobian(q));
    linalg::smallest_singular_value(&j)
}

/// A target displaced from `pose` by `dp` (m) and a rotation vector `dr` (rad), moving with
/// twist `v`.
pub fn displaced(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3], v: [f64; 6]) -> TaskTarget {
    let mut t = TaskTarget::hold(pose);
    for (p, d) in t.position.iter_mut().zip(dp) {
        *p += d;
    }
    t.rotation = linalg::mat3_mul(&linalg::rotation_from_vector(dr), &t.rotation);
    t.velocity = v;
    t
}

/// `q + s d`.
pub fn along(q: &[f64; 6], d: &[f64; 6], s: f64) -> [f64; 6] {
    let mut o = *q;
    for i in 0..6 {
        o[i] += s * d[i];
    }
    o
}

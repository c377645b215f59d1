//! The PUMA 560 of Armstrong, Khatib & Burdick (1986) in the modified DH frames of Oetomo, Ang
//! & Lim (their Figure 2; `docs/design.md`, section 3): the lengths its singular conditions
//! use, the singular configurations, and a generic configuration far from all of them.
//!
//! The numbers are restated here, not read from the shipped spec, so a test that checks the
//! spec's singularities does not take them from the spec it checks.

use std::f64::consts::PI;

/// `a_2`: the upper arm length (m), `a` of joint q3.
pub const A2: f64 = 0.4318;
/// `a_3`: the forearm offset (m), `a` of joint q4.
pub const A3: f64 = -0.0203;
/// `d_4`: the forearm length (m), `d` of joint q4.
pub const D4: f64 = 0.4331;

/// Elbow singularity `d4 cos q3 - a3 sin q3 = 0` (the arm straight): the root near -pi/2,
/// `atan(d4 / a3)`. The other root is this plus pi.
pub fn elbow_q3() -> f64 {
    (D4 / A3).atan()
}

/// Head singularity at elbow angle `q3`: the `q2` in [-pi, 0] where the wrist centre's reach
/// in the arm plane, `a2 cos q2 + a3 cos(q2 + q3) + d4 sin(q2 + q3)` (the signs of these
/// frames; the paper prints another arrangement), vanishes, putting the wrist centre over the
/// shoulder (offset by `d2 + d3` from axis 1). Bisection to machine precision.
pub fn head_q2(q3: f64) -> f64 {
    let f = |q2: f64| A2 * q2.cos() + A3 * (q2 + q3).cos() + D4 * (q2 + q3).sin();
    // Bracket a sign change on [-pi, 0].
    let (mut lo, mut hi) = (-PI, 0.0);
    let n = 64;
    for k in 0..n {
        let a = -PI + PI * k as f64 / n as f64;
        let b = a + PI / n as f64;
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
#[derive(Clone, Debug)]
pub struct Singular {
    /// `wrist`, `elbow`, `head` or `all three`.
    pub name: &'static str,
    /// The singular configuration.
    pub q: [f64; 6],
    /// A joint direction out of the singularity.
    pub direction: [f64; 6],
}

/// The wrist (`q5 = 0`), elbow, head and all-three singular configurations, each with the
/// joint direction that leaves it.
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

/// `q + s d` for PUMA configurations.
pub fn along(q: &[f64; 6], d: &[f64; 6], s: f64) -> [f64; 6] {
    std::array::from_fn(|i| q[i] + s * d[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_singular_conditions_hold() {
        let q3 = elbow_q3();
        assert!((D4 * q3.cos() - A3 * q3.sin()).abs() < 1e-15);
        let q3b = q3 + PI;
        assert!((D4 * q3b.cos() - A3 * q3b.sin()).abs() < 1e-15);
        for q3 in [0.5, elbow_q3()] {
            let q2 = head_q2(q3);
            let reach = A2 * q2.cos() + A3 * (q2 + q3).cos() + D4 * (q2 + q3).sin();
            assert!(reach.abs() < 1e-15, "{reach}");
        }
    }
}

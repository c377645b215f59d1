//! Smooth task-space trajectories: quintic timing along simple paths, with exact feed-forward
//! velocity and acceleration.

use vjoint_runtime::TaskTarget;

/// Quintic time scaling `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5` on `tau in [0, 1]` (zero
/// velocity and acceleration at both ends), clamped outside; returns `(s, ds/dtau, d2s/dtau2)`.
pub fn quintic(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if tau >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

/// A path of the control point's position with constant orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Path {
    /// From `from` to `to` along a straight line, quintic timing over `duration`.
    Line {
        /// Start position (m).
        from: [f64; 3],
        /// End position (m).
        to: [f64; 3],
        /// Travel time (s).
        duration: f64,
    },
    /// A straight line out and back: `from` to `to` in `duration / 2`, and back.
    OutAndBack {
        /// Start and end position (m).
        from: [f64; 3],
        /// Turning point (m).
        to: [f64; 3],
        /// Total time (s).
        duration: f64,
    },
    /// A parabola in the vertical plane through `apex`, along `along` (unit, horizontal):
    /// `p(u) = apex + u along - curvature u^2 e_z` for `u` from `-half_width` to `+half_width`
    /// with quintic timing. At the apex the path is horizontal: no velocity along `e_z`.
    Parabola {
        /// The highest point (m).
        apex: [f64; 3],
        /// Horizontal unit direction of travel.
        along: [f64; 3],
        /// Half the horizontal extent (m).
        half_width: f64,
        /// `1/m`: drop below the apex per squared metre of horizontal offset.
        curvature: f64,
        /// Travel time (s).
        duration: f64,
    },
}

fn add(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

impl Path {
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        match *self {
            Path::Line { duration, .. }
            | Path::OutAndBack { duration, .. }
            | Path::Parabola { duration, .. } => duration,
        }
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn sample(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        match *self {
            Path::Line { from, to, duration } => {
                let (s, ds, dds) = quintic(t / duration);
                let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
                (
                    add(from, d, s),
                    d.map(|x| x * ds / duration),
                    d.map(|x| x * dds / (duration * duration)),
                )
            }
            Path::OutAndBack { from, to, duration } => {
                let half = 0.5 * duration;
                if t < half {
                    Path::Line {
                        from,
                        to,
                        duration: half,
                    }
                    .sample(t)
                } else {
                    Path::Line {
                        from: to,
                        to: from,
                        duration: half,
                    }
                    .sample(t - half)
                }
            }
            Path::Parabola {
                apex,
                along,
                half_width,
                curvature,
                duration,
            } => {
                let (s, ds, dds) = quintic(t / duration);
                let w = 2.0 * half_width;
                let u = -half_width + w * s;
                let du = w * ds / duration;
                let ddu = w * dds / (duration * duration);
                let p = add(add(apex, along, u), [0.0, 0.0, 1.0], -curvature * u * u);
                let v = add(
                    along.map(|x| x * du),
                    [0.0, 0.0, 1.0],
                    -2.0 * curvature * u * du,
                );
                let a = add(
                    along.map(|x| x * ddu),
                    [0.0, 0.0, 1.0],
                    -2.0 * curvature * (du * du + u * ddu),
                );
                (p, v, a)
            }
        }
    }

    /// The task target at `t` with constant orientation `rotation`.
    pub fn target(&self, t: f64, rotation: [[f64; 3]; 3]) -> TaskTarget {
        let (p, v, a) = self.sample(t);
        TaskTarget {
            position: p,
            rotation,
            velocity: [v[0], v[1], v[2], 0.0, 0.0, 0.0],
            acceleration: [a[0], a[1], a[2], 0.0, 0.0, 0.0],
            wrench: [0.0; 6],
        }
    }

    /// Path length (m), by fine sampling.
    pub fn length(&self) -> f64 {
        let n = 2000;
        let mut len = 0.0;
        let mut prev = self.sample(0.0).0;
        for k in 1..=n {
            let p = self.sample(self.duration() * k as f64 / n as f64).0;
            len += ((p[0] - prev[0]).powi(2) + (p[1] - prev[1]).powi(2) + (p[2] - prev[2]).powi(2))
                .sqrt();
            prev = p;
        }
        len
    }

    /// Peak speed (m/s), by fine sampling.
    pub fn peak_speed(&self) -> f64 {
        (0..=2000)
            .map(|k| {
                let v = self.sample(self.duration() * k as f64 / 2000.0).1;
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Velocity and acceleration are the derivatives of the position (central differences).
    #[test]
    fn feed_forward_is_the_derivative_of_the_path() {
        let paths = [
            Path::Line {
                from: [0.1, 0.2, 0.3],
                to: [0.1, 0.2, 0.6],
                duration: 3.0,
            },
            Path::OutAndBack {
                from: [0.5, 0.0, 0.0],
                to: [0.9, 0.0, 0.0],
                duration: 4.0,
            },
            Path::Parabola {
                apex: [0.0, 0.15, 0.9],
                along: [1.0, 0.0, 0.0],
                half_width: 0.2,
                curvature: 2.0,
                duration: 5.0,
            },
        ];
        let h = 1e-5;
        for path in paths {
            // Off the segment junctions, where the quintic's jerk (not its acceleration) jumps.
            for k in 0..50 {
                let t = path.duration() * (k as f64 + 0.37) / 50.0;
                let (_, v, a) = path.sample(t);
                let (p1, v1, _) = path.sample(t + h);
                let (p0, v0, _) = path.sample(t - h);
                for i in 0..3 {
                    assert!(
                        ((p1[i] - p0[i]) / (2.0 * h) - v[i]).abs() < 1e-6,
                        "{path:?} v"
                    );
                    assert!(
                        ((v1[i] - v0[i]) / (2.0 * h) - a[i]).abs() < 1e-5,
                        "{path:?} a"
                    );
                }
            }
            let (_, v_end, _) = path.sample(path.duration());
            assert!(v_end.iter().all(|x| x.abs() < 1e-12), "ends at rest");
        }
    }

    #[test]
    fn parabola_is_horizontal_at_the_apex() {
        let p = Path::Parabola {
            apex: [0.0, 0.15, 0.9],
            along: [1.0, 0.0, 0.0],
            half_width: 0.2,
            curvature: 2.0,
            duration: 5.0,
        };
        let (pos, v, _) = p.sample(2.5);
        assert!(pos[0].abs() < 1e-12 && (pos[2] - 0.9).abs() < 1e-12);
        assert!(v[2].abs() < 1e-12 && v[0] > 0.0);
    }
}

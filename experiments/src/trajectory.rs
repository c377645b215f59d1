//! Smooth task-space trajectories: quintic timing along simple paths, with exact feed-forward
//! velocity and acceleration; a [`TaskPath`] chains such segments, each with an optional turn
//! of the orientation about a fixed axis on the same timing.

use vjoint_runtime::TaskTarget;
use vjoint_runtime::linalg::{mat3_mul, rotation_about};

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
    /// Stay at `at` for `duration`.
    Hold {
        /// The position held (m).
        at: [f64; 3],
        /// How long (s).
        duration: f64,
    },
    /// A circular arc from `from` about the line through `center` along `axis` (unit),
    /// turning by `angle` (rad, right-handed about `axis`) with quintic timing.
    Arc {
        /// Start position (m).
        from: [f64; 3],
        /// A point on the arc's axis (m).
        center: [f64; 3],
        /// Unit direction of the arc's axis.
        axis: [f64; 3],
        /// Swept angle (rad).
        angle: f64,
        /// Travel time (s).
        duration: f64,
    },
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
    /// Out to `to` and back to `from` on a straight line, turning at `to` without a stop:
    /// `p(t) = to + (from - to) sigma^2`, `sigma = -1 + 2 s(t / duration)` with the quintic `s`.
    /// The target reaches `to` with zero velocity and a finite deceleration, so that where `to`
    /// lies on a fold of the workspace (the stretched elbow: the distance to the boundary is
    /// `|from - to| sigma^2`) the exact solution that crosses over to the other branch is as
    /// smooth as the timing (`q - q_s` linear in `sigma` near the fold), with bounded joint rates
    /// and accelerations; the one that turns back has a corner there. Two quintic halves that
    /// stop at `to` ([`Path::OutAndBack`]) leave a contact of third order in time instead: joint
    /// rates like `|t - t_c|^(1/2)` on either branch, accelerations unbounded, and the target
    /// lingering by the singular set.
    Reach {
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

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mat_vec(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

impl Path {
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        match *self {
            Path::Line { duration, .. }
            | Path::Hold { duration, .. }
            | Path::Arc { duration, .. }
            | Path::OutAndBack { duration, .. }
            | Path::Reach { duration, .. }
            | Path::Parabola { duration, .. } => duration,
        }
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn sample(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        match *self {
            Path::Hold { at, .. } => (at, [0.0; 3], [0.0; 3]),
            Path::Arc {
                from,
                center,
                axis,
                angle,
                duration,
            } => {
                let (s, ds, dds) = quintic(t / duration);
                let r0 = add(from, center, -1.0);
                let r = mat_vec(&rotation_about(axis, s * angle), r0);
                let w = axis.map(|x| x * angle * ds / duration);
                let alpha = axis.map(|x| x * angle * dds / (duration * duration));
                let v = cross(w, r);
                let a = add(cross(alpha, r), cross(w, v), 1.0);
                (add(center, r, 1.0), v, a)
            }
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
            Path::Reach { from, to, duration } => {
                let (s, ds, dds) = quintic(t / duration);
                let (sigma, dsigma, ddsigma) = (
                    -1.0 + 2.0 * s,
                    2.0 * ds / duration,
                    2.0 * dds / (duration * duration),
                );
                let d = [from[0] - to[0], from[1] - to[1], from[2] - to[2]];
                (
                    add(to, d, sigma * sigma),
                    d.map(|x| x * 2.0 * sigma * dsigma),
                    d.map(|x| x * 2.0 * (dsigma * dsigma + sigma * ddsigma)),
                )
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

    /// The position at the end of the path (the declared end point: `to` of a line, the start
    /// of an out-and-back).
    pub fn end(&self) -> [f64; 3] {
        match *self {
            Path::Line { to, .. } => to,
            Path::Hold { at, .. } => at,
            Path::OutAndBack { from, .. } | Path::Reach { from, .. } => from,
            Path::Arc { .. } | Path::Parabola { .. } => self.sample(self.duration()).0,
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

/// A turn of the orientation over a segment: `R(s) = Rot(axis, s angle) R_start`, with the
/// segment's quintic timing `s`; the axis is fixed in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turn {
    /// Unit axis in the base frame.
    pub axis: [f64; 3],
    /// Angle turned over the segment (rad); 0 keeps the orientation.
    pub angle: f64,
}

impl Turn {
    /// No turn: the orientation stays.
    pub const NONE: Turn = Turn {
        axis: [0.0, 0.0, 1.0],
        angle: 0.0,
    };
}

/// One segment of a [`TaskPath`]: a position path and what the orientation does meanwhile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The position path (its duration is the segment's).
    pub path: Path,
    /// The orientation at the segment's start.
    pub rotation: [[f64; 3]; 3],
    /// The turn of the orientation over the segment.
    pub turn: Turn,
}

impl Segment {
    /// The orientation at the end of the segment.
    pub fn end_rotation(&self) -> [[f64; 3]; 3] {
        if self.turn.angle == 0.0 {
            self.rotation
        } else {
            mat3_mul(
                &rotation_about(self.turn.axis, self.turn.angle),
                &self.rotation,
            )
        }
    }

    /// The target at local time `t` (clamped to the segment's end after it).
    pub fn target(&self, t: f64) -> TaskTarget {
        let mut target = self.path.target(t, self.rotation);
        if self.turn.angle != 0.0 {
            let d = self.path.duration();
            let (s, ds, dds) = quintic(t / d);
            let Turn { axis, angle } = self.turn;
            target.rotation = mat3_mul(&rotation_about(axis, s * angle), &self.rotation);
            for i in 0..3 {
                target.velocity[3 + i] = axis[i] * angle * ds / d;
                target.acceleration[3 + i] = axis[i] * angle * dds / (d * d);
            }
        }
        target
    }
}

/// A task-space path: segments one after the other (each starts where the previous one
/// ended), then the last target held.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskPath {
    /// The segments, in order (at least one).
    pub segments: Vec<Segment>,
}

impl TaskPath {
    /// One segment with a constant orientation.
    pub fn constant(path: Path, rotation: [[f64; 3]; 3]) -> TaskPath {
        TaskPath {
            segments: vec![Segment {
                path,
                rotation,
                turn: Turn::NONE,
            }],
        }
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.path.duration()).sum()
    }

    /// The segment active at `t` and the time into it (the last one after the end); `None`
    /// only for a path without segments.
    fn locate(&self, t: f64) -> Option<(&Segment, f64)> {
        let mut start = 0.0;
        let n = self.segments.len();
        for (k, seg) in self.segments.iter().enumerate() {
            let end = start + seg.path.duration();
            if t < end || k + 1 == n {
                return Some((seg, t - start));
            }
            start = end;
        }
        None
    }

    /// The target at time `t` (a path without segments holds the base origin).
    pub fn target(&self, t: f64) -> TaskTarget {
        match self.locate(t) {
            Some((seg, local)) => seg.target(local),
            None => TaskTarget {
                position: [0.0; 3],
                rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                velocity: [0.0; 6],
                acceleration: [0.0; 6],
                wrench: [0.0; 6],
            },
        }
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn sample(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        match self.locate(t) {
            Some((seg, local)) => seg.path.sample(local),
            None => ([0.0; 3], [0.0; 3], [0.0; 3]),
        }
    }

    /// Path length (m), by fine sampling of every segment.
    pub fn length(&self) -> f64 {
        self.segments.iter().map(|s| s.path.length()).sum()
    }

    /// Peak speed (m/s), by fine sampling of every segment.
    pub fn peak_speed(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.path.peak_speed())
            .fold(0.0, f64::max)
    }

    /// Largest total rotation between the start orientation and any segment's end (rad).
    pub fn largest_turn(&self) -> f64 {
        let r0 = self.segments.first().map(|s| s.rotation);
        let Some(r0) = r0 else { return 0.0 };
        self.segments
            .iter()
            .map(|s| {
                let e = vjoint_runtime::linalg::orientation_error(&s.end_rotation(), &r0);
                (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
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
            Path::Reach {
                from: [0.5, 0.1, 0.0],
                to: [0.9, -0.2, 0.3],
                duration: 3.0,
            },
            Path::Parabola {
                apex: [0.0, 0.15, 0.9],
                along: [1.0, 0.0, 0.0],
                half_width: 0.2,
                curvature: 2.0,
                duration: 5.0,
            },
            Path::Arc {
                from: [0.5, 0.1, 0.3],
                center: [0.4, 0.0, 0.2],
                axis: [0.0, 0.6, 0.8],
                angle: 1.3,
                duration: 2.0,
            },
            Path::Hold {
                at: [0.1, 0.2, 0.3],
                duration: 1.0,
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

    /// A reach turns at its point half way without a stop: there at rest, decelerating by
    /// `2 |from - to| sigma'^2` (`sigma' = 2 s'(1/2) / T`, the quintic's `s'(1/2) = 15/8`), on the
    /// segment between its two points throughout, back at `from` at the end.
    #[test]
    fn reach_turns_at_its_point() {
        let (from, to, duration) = ([0.5, 0.1, 0.0], [0.9, -0.2, 0.3], 3.0);
        let reach = Path::Reach { from, to, duration };
        let (p, v, a) = reach.sample(0.5 * duration);
        let d = [from[0] - to[0], from[1] - to[1], from[2] - to[2]];
        let rate = 2.0 * 1.875 / duration;
        for i in 0..3 {
            assert!((p[i] - to[i]).abs() < 1e-15 && v[i].abs() < 1e-15);
            assert!((a[i] - 2.0 * d[i] * rate * rate).abs() < 1e-12, "{a:?}");
        }
        for k in 0..=30 {
            let (p, _, _) = reach.sample(duration * k as f64 / 30.0);
            let f = (0..3).map(|i| (p[i] - to[i]) * d[i]).sum::<f64>()
                / (0..3).map(|i| d[i] * d[i]).sum::<f64>();
            assert!((-1e-15..=1.0 + 1e-15).contains(&f));
            for i in 0..3 {
                assert!((p[i] - to[i] - f * d[i]).abs() < 1e-15, "off the line");
            }
        }
        assert_eq!(reach.end(), from);
        let (p, _, _) = reach.sample(duration);
        assert!((0..3).all(|i| (p[i] - from[i]).abs() < 1e-15));
    }

    /// An arc keeps its distance from the axis and ends turned by its angle.
    #[test]
    fn arc_stays_on_its_circle() {
        let (from, center, axis) = ([0.5, 0.1, 0.3], [0.4, 0.0, 0.2], [0.0, 0.6, 0.8]);
        let arc = Path::Arc {
            from,
            center,
            axis,
            angle: std::f64::consts::PI,
            duration: 2.0,
        };
        let dist = |p: [f64; 3]| {
            let r = add(p, center, -1.0);
            let along: f64 = (0..3).map(|i| r[i] * axis[i]).sum();
            let perp = add(r, axis, -along);
            (along, (0..3).map(|i| perp[i] * perp[i]).sum::<f64>().sqrt())
        };
        let (a0, r0) = dist(from);
        for k in 0..=20 {
            let (a, r) = dist(arc.sample(0.1 * k as f64).0);
            assert!((a - a0).abs() < 1e-14 && (r - r0).abs() < 1e-14);
        }
        // Half a turn: the end is the start mirrored through the axis.
        let end = arc.end();
        let (a, _) = dist(from);
        let foot = add(center, axis, a);
        for i in 0..3 {
            assert!((end[i] - (2.0 * foot[i] - from[i])).abs() < 1e-12);
        }
    }

    /// A turning segment's angular velocity and acceleration are the derivatives of its
    /// orientation (central differences of the rotation vector of `R(t+h) R(t-h)^T`).
    #[test]
    fn turn_feed_forward_is_the_derivative_of_the_orientation() {
        let r0 = rotation_about([0.3, -0.2, 0.9], 0.7);
        let seg = Segment {
            path: Path::Hold {
                at: [0.0; 3],
                duration: 2.5,
            },
            rotation: r0,
            turn: Turn {
                axis: [0.6, 0.0, 0.8],
                angle: -0.9,
            },
        };
        let h = 1e-5;
        for k in 0..40 {
            let t = 2.5 * (k as f64 + 0.37) / 40.0;
            let x = seg.target(t);
            let (p, m) = (seg.target(t + h), seg.target(t - h));
            let w = vjoint_runtime::linalg::orientation_error(&p.rotation, &m.rotation);
            for i in 0..3 {
                assert!((w[i] / (2.0 * h) - x.velocity[3 + i]).abs() < 1e-8);
                let a = (p.velocity[3 + i] - m.velocity[3 + i]) / (2.0 * h);
                assert!((a - x.acceleration[3 + i]).abs() < 1e-6);
            }
        }
        let end = seg.target(2.5).rotation;
        let e = vjoint_runtime::linalg::orientation_error(&end, &r0);
        let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        assert!((n - 0.9).abs() < 1e-12);
        assert_eq!(seg.end_rotation(), end);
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

//! The named scenarios: the paper's two PUMA 560 experiments (its Figures 5-7), the planar arm
//! of its Figure 1, and a non-singular yardstick of the same length and speed as `wrist`.
//!
//! Every target moves the control point (the wrist centre for the PUMA, the tip for the planar
//! arm) along a smooth path with quintic timing, zero velocity at both ends, constant
//! orientation, and exact feed-forward velocity and acceleration.

use vjoint_generated::{planar2, puma560};
use vjoint_runtime::TaskTarget;

use super::trajectory::Path;

/// Which arm a scenario runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arm {
    /// The PUMA 560 (6 real joints; `puma560` kernels with the paper's virtual joints).
    Puma560,
    /// The two-link planar arm (2 real joints, task rows x y).
    Planar2,
}

/// A scenario: where the arm starts and the task it has to follow.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name (`wrist`, `combined`, `planar2`, `yardstick`).
    pub name: &'static str,
    /// One line for tables and plot titles.
    pub title: &'static str,
    /// What it shows, start pose, length and speed.
    pub description: String,
    /// The arm.
    pub arm: Arm,
    /// Start configuration (real joints), on the path's first point.
    pub q0: Vec<f64>,
    /// The control point's path.
    pub path: Path,
    /// The constant orientation target (ignored by position-only tasks).
    pub rotation: [[f64; 3]; 3],
    /// Time simulated after the path ends (s), to see the arm settle.
    pub settle: f64,
}

impl Scenario {
    /// The target at time `t`.
    pub fn target(&self, t: f64) -> TaskTarget {
        self.path.target(t, self.rotation)
    }

    /// Total simulated time (s).
    pub fn duration(&self) -> f64 {
        self.path.duration() + self.settle
    }
}

/// All scenario names, in presentation order.
pub const NAMES: [&str; 4] = ["wrist", "combined", "planar2", "yardstick"];

fn position(pose: &[[f64; 4]; 4]) -> [f64; 3] {
    [pose[0][3], pose[1][3], pose[2][3]]
}

fn rotation(pose: &[[f64; 4]; 4]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        r[i].copy_from_slice(&pose[i][..3]);
    }
    r
}

/// PUMA wrist-singularity start: the elbow bent (q3 = 0.5, about 1.1 rad from straight), the
/// wrist centre 0.48 m out from axis 1, the wrist bent 0.07 rad with its axes in the arm's
/// plane. Rising at constant orientation straightens the elbow to about q3 = 1.0 and swings
/// q5 through 0 near the middle of the path.
pub const WRIST_Q0: [f64; 6] = [0.0, -0.3, 0.5, 0.0, 0.07, 0.0];
/// The yardstick's start: the same arm pose, the wrist bent 0.9 rad (far from `q5 = 0`).
pub const YARDSTICK_Q0: [f64; 6] = [0.0, -0.3, 0.5, 0.0, 0.9, 0.0];
/// Vertical travel of the wrist paths (m).
pub const WRIST_RISE: f64 = 0.12;
/// How far the tool axis is tilted out of the arm's plane (rad).
pub const WRIST_TILT: f64 = 0.005;
/// Duration of the wrist paths (s).
pub const WRIST_DURATION: f64 = 3.0;

/// The PUMA's arm-straight-up configuration: `q2 = -pi/2`, the elbow straight
/// (`d4 c3 - a3 s3 = 0`), the wrist straight (`q5 = 0`); the wrist centre is then in the
/// plane of axis 1 as well (head singularity). Wrist, elbow and head singular at once.
pub fn straight_up() -> [f64; 6] {
    let (a3, d4) = (-0.0203f64, 0.4331f64);
    [
        0.0,
        -std::f64::consts::FRAC_PI_2,
        d4.atan2(a3),
        0.0,
        0.0,
        0.0,
    ]
}

/// Damped Newton inverse kinematics on the plain PUMA's kernels: the real configuration
/// nearest `guess` whose control point has position `p` and rotation `r`.
pub fn puma_ik(p: [f64; 3], r: &[[f64; 3]; 3], guess: [f64; 6]) -> [f64; 6] {
    use vjoint_generated::puma560_plain as plain;
    let mut q = guess;
    let target = TaskTarget {
        position: p,
        rotation: *r,
        velocity: [0.0; 6],
        acceleration: [0.0; 6],
        wrench: [0.0; 6],
    };
    for _ in 0..200 {
        let pose = plain::pose(&q);
        let mut e = [0.0; 6];
        for i in 0..3 {
            e[i] = p[i] - pose[i][3];
        }
        let eo = vjoint_runtime::linalg::orientation_error(&target.rotation, &rotation(&pose));
        e[3..].copy_from_slice(&eo);
        if e.iter().map(|x| x * x).sum::<f64>().sqrt() < 1e-13 {
            break;
        }
        let j = plain::jacobian(&q);
        // dq = J^T (J J^T + lambda^2 I)^-1 e
        let mut a = vjoint_runtime::linalg::mat_mat_t(&j);
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1e-8;
        }
        let Ok(f) = vjoint_runtime::linalg::Ldlt::factor(&a, 0.0) else {
            break;
        };
        let y = f.solve(&e);
        let dq = vjoint_runtime::linalg::mat_t_vec(&j, &y);
        for i in 0..6 {
            q[i] += dq[i];
        }
    }
    q
}

/// Build a scenario by name.
pub fn scenario(name: &str) -> Option<Scenario> {
    use vjoint_runtime::Robot;
    match name {
        "wrist" | "yardstick" => {
            let guess = if name == "wrist" {
                WRIST_Q0
            } else {
                YARDSTICK_Q0
            };
            // The tool axis tilted WRIST_TILT out of the arm's plane: q5 can then only pass 0
            // if the wrist gives up that tilt for an instant (the lost rotation about x4), or
            // the arm flips q4 by half a turn to keep it exactly.
            let pose0 = puma560::Puma560.pose(&guess);
            let r = vjoint_runtime::linalg::mat3_mul(
                &vjoint_runtime::linalg::rotation_about([1.0, 0.0, 0.0], WRIST_TILT),
                &rotation(&pose0),
            );
            let from = position(&pose0);
            let q0 = puma_ik(from, &r, guess);
            let to = [from[0], from[1], from[2] + WRIST_RISE];
            let path = Path::Line {
                from,
                to,
                duration: WRIST_DURATION,
            };
            let (title, what) = if name == "wrist" {
                (
                    "PUMA 560 through the wrist singularity (paper, Fig. 6)",
                    "the wrist centre rises vertically (constant x, y) with constant orientation; the forearm axis sweeps past the tool axis, so q5 runs through 0 while the elbow and shoulder stay regular",
                )
            } else {
                (
                    "PUMA 560 non-singular yardstick",
                    "the same vertical path (length and timing) from a pose whose wrist stays bent (q5 near 0.9 rad)",
                )
            };
            Some(Scenario {
                name: if name == "wrist" {
                    "wrist"
                } else {
                    "yardstick"
                },
                title,
                description: format!(
                    "{what}. Start q = [{}] rad, wrist centre at [{:.4}, {:.4}, {:.4}] m, tool axis {WRIST_TILT} rad out of the arm's plane; rise {WRIST_RISE} m in {WRIST_DURATION} s (quintic, peak speed {:.3} m/s).",
                    q0.iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    from[0],
                    from[1],
                    from[2],
                    path.peak_speed()
                ),
                arm: Arm::Puma560,
                q0: q0.to_vec(),
                path,
                rotation: r,
                settle: 0.5,
            })
        }
        "combined" => {
            let up = straight_up();
            let pose = puma560::Puma560.pose(&up);
            let apex = position(&pose);
            let r = rotation(&pose);
            let path = Path::Parabola {
                apex,
                along: [1.0, 0.0, 0.0],
                half_width: 0.2,
                curvature: 1.5,
                duration: 6.0,
            };
            let start = path.sample(0.0).0;
            // Start leaning back (x < 0): IK from a guess on that side.
            let q0 = puma_ik(start, &r, [0.0, -1.9, 1.3, 0.0, 0.2, 0.0]);
            Some(Scenario {
                name: "combined",
                title: "PUMA 560 into and out of the arm-straight-up configuration (paper, Figs. 5, 7)",
                description: format!(
                    "the wrist centre follows a parabola in the x-z plane (y = {:.4} m) through the straight-up configuration q = [0, -pi/2, {:.4}, 0, 0, 0], where wrist, elbow and head singularities coincide; horizontal at the apex [{:.4}, {:.4}, {:.4}] m, 0.4 m wide, 6 cm below the apex at its ends; 6 s (quintic, peak speed {:.3} m/s), constant orientation (the straight-up one). Start q = [{}] rad.",
                    apex[1],
                    up[2],
                    apex[0],
                    apex[1],
                    apex[2],
                    path.peak_speed(),
                    q0.iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                arm: Arm::Puma560,
                q0: q0.to_vec(),
                path,
                rotation: r,
                settle: 0.5,
            })
        }
        "planar2" => {
            let q0 = [0.3, 1.2];
            let pose = planar2::Planar2.pose(&q0);
            let from = position(&pose);
            let reach = 0.9; // l1 + l2
            let rr = (from[0] * from[0] + from[1] * from[1]).sqrt();
            let to = [from[0] * reach / rr, from[1] * reach / rr, 0.0];
            let path = Path::OutAndBack {
                from,
                to,
                duration: 4.0,
            };
            Some(Scenario {
                name: "planar2",
                title: "Two-link planar arm to full stretch and back (paper, Fig. 1)",
                description: format!(
                    "the tip moves radially from r = {rr:.4} m to the boundary r = {reach} m (the arm straight, q2 = 0: a boundary singularity) and back, 4 s (quintic each way, peak speed {:.3} m/s). Start q = {q0:?} rad.",
                    path.peak_speed()
                ),
                arm: Arm::Planar2,
                q0: q0.to_vec(),
                path,
                rotation: rotation(&pose),
                settle: 0.5,
            })
        }
        _ => None,
    }
}

//! Random six-joint arms written as spec text, the kind a user brings: light wrists without
//! rotor inertia, sometimes a prismatic joint, an offset flange, and limits on every joint
//! (position, velocity, effort). For the tour (`vjoint tour`, `tests/tour.rs`).
//!
//! Layout (standard DH): a base joint about the vertical, a shoulder, an elbow (or a
//! prismatic reach along the upper arm), then a wrist that is spherical or offset as the UR
//! arms' (`d5 != 0`), and the control point on the last link at a random offset along its
//! axis. No virtual joints: `vjoint suggest` proposes them.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;

use crate::Rng;
use crate::spec::{f, v3};

/// One random arm: its spec text (no virtual joints).
pub fn random_limited_arm(rng: &mut Rng, name: &str) -> String {
    let prismatic = rng.coin(0.3);
    let offset_wrist = rng.coin(0.5);
    let upper = rng.range(0.25, 0.45);
    let fore = rng.range(0.2, 0.4);
    // (kind, a, alpha, d, theta) per joint.
    let rows: [(bool, f64, f64, f64, f64); 6] = [
        (true, 0.0, FRAC_PI_2, rng.range(0.1, 0.3), 0.0),
        (true, upper, 0.0, rng.range(-0.05, 0.05), 0.0),
        if prismatic {
            (false, 0.0, FRAC_PI_2, rng.range(0.1, 0.2), FRAC_PI_2)
        } else {
            (true, rng.range(0.0, 0.05), FRAC_PI_2, 0.0, 0.0)
        },
        (true, 0.0, -FRAC_PI_2, fore, 0.0),
        (
            true,
            0.0,
            FRAC_PI_2,
            if offset_wrist {
                rng.range(0.05, 0.12)
            } else {
                0.0
            },
            0.0,
        ),
        (true, 0.0, 0.0, rng.range(0.0, 0.05), 0.0),
    ];
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# A random arm (test-support arm::random_limited_arm): {}, {} wrist.",
        if prismatic {
            "a prismatic third joint"
        } else {
            "six revolute joints"
        },
        if offset_wrist {
            "an offset"
        } else {
            "a spherical"
        }
    );
    let _ = writeln!(s, "name = {name:?}\ndh = \"standard\"");
    for (i, &(revolute, a, alpha, d, theta)) in rows.iter().enumerate() {
        let wrist = i >= 3;
        let mass = if wrist {
            rng.range(0.2, 0.6)
        } else {
            rng.range(2.0, 8.0)
        };
        let inertia = if wrist {
            [
                rng.range(1e-4, 1e-3),
                rng.range(1e-4, 1e-3),
                rng.range(1e-4, 1e-3),
            ]
        } else {
            [
                rng.range(0.01, 0.2),
                rng.range(0.01, 0.2),
                rng.range(0.01, 0.1),
            ]
        };
        let (position, velocity, effort) = match (revolute, wrist) {
            (false, _) => ("[-0.05, 0.3]".to_string(), 0.5, 300.0),
            (true, false) => {
                let l = rng.range(2.6, 3.1);
                (format!("[{}, {}]", f(-l), f(l)), rng.range(2.0, 3.0), 150.0)
            }
            (true, true) => {
                let l = rng.range(2.8, 3.1);
                (
                    format!("[{}, {}]", f(-l), f(l)),
                    rng.range(3.0, 4.0),
                    rng.range(10.0, 30.0),
                )
            }
        };
        let _ = writeln!(
            s,
            "\n[[joints]]\nname = \"q{}\"\nkind = {:?}\na = {}\nalpha = {}\nd = {}\ntheta = {}",
            i + 1,
            if revolute { "revolute" } else { "prismatic" },
            f(a),
            f(alpha),
            f(d),
            f(theta)
        );
        let _ = writeln!(
            s,
            "rotor_inertia = 0.0\nlimits = {{ position = {position}, velocity = {}, effort = {} }}",
            f(velocity),
            f(effort)
        );
        let com = if wrist {
            [0.0, 0.0, rng.range(-0.02, 0.02)]
        } else {
            [-0.5 * a, 0.0, rng.range(-0.05, 0.05)]
        };
        let _ = writeln!(
            s,
            "[joints.link]\nmass = {}\ncom = {}\ninertia = {{ xx = {}, yy = {}, zz = {} }}",
            f(mass),
            v3(com),
            f(inertia[0]),
            f(inertia[1]),
            f(inertia[2])
        );
    }
    let _ = writeln!(
        s,
        "\n[control_point]\nframe = \"q6\"\noffset = {}",
        v3([0.0, 0.0, rng.range(0.03, 0.15)])
    );
    s
}

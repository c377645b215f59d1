//! At exactly singular PUMA configurations (wrist, elbow, head, all three) every
//! virtual-joint controller returns finite, bounded torques and rates, while the plain
//! baselines grow without bound as the singularity is approached (and fault at it).
//!
//! Each step starts from a fresh workspace (virtual state zero) at `q* + delta d`, with a
//! target displaced 1 cm along every base axis and 0.02 rad about every axis and moving at
//! 5 cm/s and 0.05 rad/s in every direction, so the command has a component along whatever
//! direction is lost. Run with `--nocapture` for the table.

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Damping, Dls, DlsConfig, PlainOsc,
    PlainOscConfig, Robot, SdrConfig, SingularDirectionRemoval, TaskTarget, VirtualOsc,
    VirtualOscConfig, VirtualRrc, VirtualRrcConfig, control, linalg,
};
use vjoint_test_support::{
    pose::displace,
    puma::{Singular, along, singular_configurations},
};

/// A target at `pose` displaced by `dp` (m) and turned by the rotation vector `dr` (rad), moving
/// with twist `v`.
fn displaced(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3], v: [f64; 6]) -> TaskTarget {
    let (position, rotation) = displace(pose, dp, dr);
    TaskTarget {
        position,
        rotation,
        velocity: v,
        ..TaskTarget::hold(pose)
    }
}

/// Smallest singular value of the real PUMA Jacobian.
fn sigma_min(q: &[f64; 6]) -> f64 {
    let j = control::real_columns(&Puma560.info().real_index, &Puma560.jacobian(q));
    linalg::smallest_singular_value(&j)
}

const DELTAS: [f64; 5] = [1e-1, 1e-2, 1e-3, 1e-4, 0.0];

fn step<C: Controller<6, 10, 6>>(c: &C, q: &[f64; 6]) -> ControlOutput<6> {
    let robot = Puma560;
    let mut ws = c.workspace();
    let mut state = ArmState::at_rest(*q);
    state.qd = [0.05; 6];
    let target = displaced(
        &robot.pose(q),
        [0.01, 0.01, 0.01],
        [0.02, 0.02, 0.02],
        [0.05, 0.05, 0.05, 0.05, 0.05, 0.05],
    );
    c.step(&robot, &mut ws, &state, &target)
}

/// Peak |raw command| per delta (torques: minus gravity, the part that blows up), or None
/// on a fault.
fn sweep<C: Controller<6, 10, 6>>(c: &C, s: &Singular) -> Vec<Option<f64>> {
    DELTAS
        .iter()
        .map(|&d| {
            let q = along(&s.q, &s.direction, d);
            let out = step(c, &q);
            let mut raw = out.raw;
            if out.kind == CommandKind::Torque {
                let g = control::real_rows(&Puma560.info().real_index, &Puma560.gravity(&q));
                for (r, g) in raw.iter_mut().zip(g) {
                    *r -= g;
                }
            }
            match out.fault {
                None => Some(linalg::max_abs(&raw)),
                Some(_) => {
                    assert!(linalg::all_finite(&out.command), "safe output is finite");
                    None
                }
            }
        })
        .collect()
}

fn fmt(v: &[Option<f64>]) -> String {
    v.iter()
        .map(|x| match x {
            Some(x) => format!("{x:10.3e}"),
            None => "     fault".to_string(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn assert_bounded(name: &str, what: &str, v: &[Option<f64>], bound: f64) {
    for (x, d) in v.iter().zip(DELTAS) {
        let x = x.unwrap_or_else(|| panic!("{what} faulted at {name}, delta {d}"));
        assert!(
            x.is_finite() && x < bound,
            "{what} at {name}, delta {d}: {x} >= {bound}"
        );
    }
    // No growth toward the singularity: the value at delta = 0 is within 3x of delta = 0.1.
    let (far, at) = (v[0].unwrap(), v[4].unwrap());
    assert!(
        at < 3.0 * far.max(1e-3),
        "{what} at {name}: {at} vs {far} away from it"
    );
}

fn assert_blows_up(name: &str, what: &str, v: &[Option<f64>]) {
    // Growth like 1/sigma once the singular part dominates (far from the singularity the
    // regular part of the command can mask it): two decades closer, from delta = 1e-2 to
    // 1e-4, at least 10x larger, the last decade at least 3x; the exact singularity faults
    // or is larger still. A fault counts as infinite (the factorisation found J M^-1 J^T
    // numerically singular), but the first value must be finite.
    let inf = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
    let (a, b, c) = (v[1].unwrap(), inf(v[2]), inf(v[3]));
    assert!(
        c > 10.0 * a && c > 3.0 * b,
        "{what} at {name}: {a} {b} {c} do not blow up"
    );
    if let Some(x) = v[4] {
        assert!(x > 3.0 * c, "{what} at {name}: exact singularity gives {x}");
    }
}

#[test]
fn singular_configurations_are_singular() {
    for s in singular_configurations() {
        let sig = sigma_min(&s.q);
        println!("{:10} sigma_min(J_r) = {sig:.2e}", s.name);
        assert!(sig < 1e-7, "{}: sigma_min {sig}", s.name);
        assert!(sigma_min(&along(&s.q, &s.direction, 0.1)) > 1e-3);
    }
}

#[test]
fn virtual_joint_torques_bounded_plain_osc_blows_up() {
    let robot = Puma560;
    let vj = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let plain = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    println!("peak |raw torque - g| (N m) at delta = {DELTAS:?}");
    for s in singular_configurations() {
        let v = sweep(&vj, &s);
        let p = sweep(&plain, &s);
        println!("{:10} virtual OSC {}", s.name, fmt(&v));
        println!("{:10} plain OSC   {}", s.name, fmt(&p));
        assert_bounded(s.name, "virtual OSC", &v, 1000.0);
        assert_blows_up(s.name, "plain OSC", &p);
    }
}

#[test]
fn virtual_joint_rates_bounded_plain_rates_blow_up() {
    let robot = Puma560;
    let vj = VirtualRrc {
        config: VirtualRrcConfig::new(&robot, 20.0, 1e-3),
    };
    let plain = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.0)),
    };
    let dls = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.05)),
    };
    let adaptive = Dls {
        config: DlsConfig::new(
            &robot,
            20.0,
            Damping::Adaptive {
                lambda_max: 0.1,
                epsilon: 0.05,
            },
        ),
    };
    let sdr = SingularDirectionRemoval {
        config: SdrConfig::new(&robot, 20.0, 0.02),
    };
    println!("peak |raw joint rate| (rad/s) at delta = {DELTAS:?}");
    for s in singular_configurations() {
        let v = sweep(&vj, &s);
        let p = sweep(&plain, &s);
        println!("{:10} virtual RRC   {}", s.name, fmt(&v));
        println!("{:10} plain RRC     {}", s.name, fmt(&p));
        println!("{:10} DLS 0.05      {}", s.name, fmt(&sweep(&dls, &s)));
        println!("{:10} DLS adaptive  {}", s.name, fmt(&sweep(&adaptive, &s)));
        println!("{:10} SDR 0.02      {}", s.name, fmt(&sweep(&sdr, &s)));
        assert_bounded(s.name, "virtual RRC", &v, 20.0);
        assert_blows_up(s.name, "plain RRC", &p);
    }
}

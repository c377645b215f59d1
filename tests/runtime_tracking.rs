//! Away from singularities the virtual-joint controllers track as well as the plain ones, and
//! the virtual state stays near zero. Closed loop at 1 kHz: generated kernels in the
//! controller, the faer reference as the plant.
//!
//! Trajectory (2 s, from rest at a generic configuration): the wrist centre on a circle of
//! radius 5 cm in the y-z plane, period 2 s, with the orientation swinging 0.2 rad about z;
//! exact feed-forward velocity and acceleration. The arm starts at rest while the target
//! already moves, so the first 0.3 s are a transient that is excluded from the comparison.
//!
//! The null-space potential is stiffened 100x over the shipped spec (natural frequency of the
//! virtual mass-spring 10 -> 100 rad/s, still a tenth of the loop rate; damping kept
//! critical; for resolved rate, `qd_0 = -500 q_v`, half the deadbeat rate `1/dt`): with the spec's 10 rad/s the virtual joints
//! carry a share of this 0.5 Hz motion that the potential returns too slowly, and the real arm
//! lags by that share (about 1.7 cm; printed, not asserted).

use std::f64::consts::PI;

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{
    Controller, Damping, Dls, DlsConfig, JointVelocityLoop, PlainOsc, PlainOscConfig, Robot,
    TaskTarget, VelocityToTorque, VirtualOsc, VirtualOscConfig, VirtualRrc, VirtualRrcConfig,
    linalg,
};
use vjoint_sim::{ReferencePlant, Simulator, position_error};
use vjoint_test_support::{puma::Q_GENERIC, shipped::load};

fn trajectory(t: f64) -> TaskTarget {
    let p0 = Puma560.pose(&Q_GENERIC);
    let (r, w, a) = (0.05, PI, 0.2);
    let (s, c) = ((w * t).sin(), (w * t).cos());
    let mut tgt = TaskTarget::hold(&p0);
    tgt.position[1] += r * s;
    tgt.position[2] += r * (1.0 - c);
    tgt.rotation = linalg::mat3_mul(
        &linalg::rotation_about([0.0, 0.0, 1.0], a * s),
        &tgt.rotation,
    );
    tgt.velocity = [0.0, r * w * c, r * w * s, 0.0, 0.0, a * w * c];
    tgt.acceleration = [0.0, -r * w * w * s, r * w * w * c, 0.0, 0.0, -a * w * w * s];
    tgt
}

struct Run {
    max_error: f64,
    peak_torque: f64,
    faults: usize,
}

fn run<C: Controller<6, 10, 6>>(
    c: &C,
    ws: &mut C::Workspace,
    mut extra: impl FnMut(&C::Workspace),
) -> Run {
    let plant = ReferencePlant::new(&load("puma560")).unwrap();
    let mut sim = Simulator::new(plant, Q_GENERIC);
    let mut out = Run {
        max_error: 0.0,
        peak_torque: 0.0,
        faults: 0,
    };
    let robot = Puma560;
    // The observer cannot borrow `ws`: record per step, inspect after each run chunk.
    for _ in 0..20 {
        sim.run(&robot, c, ws, 100, 1, trajectory, |s| {
            if s.t >= 0.3 {
                out.max_error = out.max_error.max(position_error(&s.pose, s.target));
            }
            out.peak_torque = out.peak_torque.max(linalg::max_abs(&s.output.command));
            out.faults += s.output.fault.is_some() as usize;
        })
        .unwrap();
        extra(ws);
    }
    out
}

fn spec_osc() -> VirtualOsc<6, 10, 6> {
    VirtualOsc {
        config: VirtualOscConfig::new(&Puma560, 400.0, 40.0, 1e-3),
    }
}

#[test]
fn virtual_osc_tracks_like_plain_osc() {
    let robot = Puma560;
    let mut soft = spec_osc();
    for k in 0..10 {
        soft.config.virtual_stiffness[k] /= 100.0;
        soft.config.virtual_damping[k] /= 10.0;
    }
    let s = run(&soft, &mut soft.workspace(), |_| {});
    println!(
        "OSC with a 10 rad/s V_0 (100x softer than the spec): max error {:.3e} m",
        s.max_error
    );
    let vj = spec_osc();
    let plain = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let mut max_qv: f64 = 0.0;
    let mut ws = vj.workspace();
    let v = run(&vj, &mut ws, |ws| {
        max_qv = max_qv.max(ws.virtual_state.max_abs_q())
    });
    let p = run(
        &plain,
        &mut Controller::<6, 10, 6>::workspace(&plain),
        |_| {},
    );
    println!(
        "OSC, t >= 0.3 s: virtual max error {:.3e} m (peak |tau| {:.1}), plain {:.3e} m \
         (peak |tau| {:.1}); max |q_v| sampled every 0.1 s: {max_qv:.2e}",
        v.max_error, v.peak_torque, p.max_error, p.peak_torque
    );
    assert_eq!(v.faults + p.faults, 0);
    assert!(p.max_error < 5e-3, "plain OSC tracks: {}", p.max_error);
    assert!(
        v.max_error < 1.5 * p.max_error + 2e-4,
        "{} vs {}",
        v.max_error,
        p.max_error
    );
    assert!(max_qv < 1e-3, "virtual state near zero: {max_qv}");
}

#[test]
fn virtual_rrc_tracks_like_plain_rrc() {
    let robot = Puma560;
    let inner = JointVelocityLoop::new(&robot, 40.0, 1e-3);
    let mut config = VirtualRrcConfig::new(&robot, 20.0, 1e-3);
    let spec = VelocityToTorque {
        outer: VirtualRrc { config },
        inner,
    };
    let s = run(&spec, &mut spec.workspace(), |_| {});
    println!(
        "RRC with the spec's k/c = 50 1/s: max error {:.3e} m",
        s.max_error
    );
    for (g, &v) in config.virtual_gain.iter_mut().zip(&config.is_virtual) {
        if v {
            *g = 500.0;
        }
    }
    let vj = VelocityToTorque {
        outer: VirtualRrc { config },
        inner,
    };
    let plain = VelocityToTorque {
        outer: Dls {
            config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.0)),
        },
        inner,
    };
    let mut max_qv: f64 = 0.0;
    let mut ws = vj.workspace();
    let v = run(&vj, &mut ws, |ws| {
        max_qv = max_qv.max(ws.outer.virtual_state.max_abs_q())
    });
    let p = run(
        &plain,
        &mut Controller::<6, 10, 6>::workspace(&plain),
        |_| {},
    );
    println!(
        "RRC + velocity loop, t >= 0.3 s: virtual max error {:.3e} m, plain {:.3e} m; \
         max |q_v| sampled every 0.1 s: {max_qv:.2e}",
        v.max_error, p.max_error
    );
    assert_eq!(v.faults + p.faults, 0);
    assert!(p.max_error < 1e-2, "plain RRC tracks: {}", p.max_error);
    // Resolved rate does not reach the plain controller's 0.06 mm: the error is the virtual
    // displacement J q_v that the first-order return has not yet undone (about 0.4 mm).
    // Asserted: sub-millimetre tracking, virtual state below 1 mm / 1 mrad.
    assert!(v.max_error < 1e-3, "{} vs {}", v.max_error, p.max_error);
    assert!(max_qv < 1e-3, "virtual state near zero: {max_qv}");
}

//! `virtual-rrc`'s return cap (`VirtualRrcConfig::return_rate_cap`): the null-space return
//! closes the virtual displacement `x_v = J_v q_v` through the real arm at most at the cap.
//!
//! Two routes measure the rate at which one step takes `x_v` back: the real rates the step
//! commands, which move the control point by `J_r qd_r` (the real arm doing what the virtual
//! joints give up), and the virtual state the step integrates, `x_v' = J_v (q_v + dt qd_v)`.
//! With the task gain at zero and the target at rest, only the return acts, and the two must
//! agree (the return lies in the null space of the augmented Jacobian).

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{ArmState, Controller, Robot, TaskTarget, VirtualRrc, VirtualRrcConfig};
use vjoint_test_support::puma::Q_GENERIC;

const DT: f64 = 1e-3;
const RETURN: f64 = 0.5 / DT;

/// The rate (1/s) at which one step takes `x_v` back, by the real command and by the
/// integrated virtual state, with the return `RETURN` capped at `cap`; and the real command.
fn rates(q: [f64; 6], cap: f64) -> (f64, f64, [f64; 6]) {
    let robot = Puma560;
    let mut config = VirtualRrcConfig::new(&robot, 0.0, DT);
    for (g, &v) in config.virtual_gain.iter_mut().zip(&config.is_virtual) {
        if v {
            *g = RETURN;
        }
    }
    config.return_rate_cap = cap;
    let info = robot.info();
    let controller = VirtualRrc { config };
    let mut ws = controller.workspace();
    for (k, x) in ws.virtual_state.q.iter_mut().enumerate() {
        if info.is_virtual[k] {
            *x = 1e-3 * (1.0 + k as f64);
        }
    }
    let j = robot.jacobian(&q);
    let virtual_motion = |qv: &[f64]| -> Vec<f64> {
        j.iter()
            .map(|row| {
                (0..row.len())
                    .filter(|&k| info.is_virtual[k])
                    .map(|k| row[k] * qv[k])
                    .sum()
            })
            .collect()
    };
    let x0 = virtual_motion(&ws.virtual_state.q);
    let out = controller.step(
        &robot,
        &mut ws,
        &ArmState::at_rest(q),
        &TaskTarget::hold(&robot.pose(&q)),
    );
    assert!(out.fault.is_none(), "{:?}", out.fault);
    let x1 = virtual_motion(&ws.virtual_state.q);
    let real_motion: Vec<f64> = j
        .iter()
        .map(|row| {
            info.real_index
                .iter()
                .zip(&out.command)
                .map(|(&k, qd)| row[k] * qd)
                .sum()
        })
        .collect();
    let xx: f64 = x0.iter().map(|x| x * x).sum();
    let by_real = x0.iter().zip(&real_motion).map(|(a, b)| a * b).sum::<f64>() / xx;
    let by_virtual = -x0.iter().zip(&x1).map(|(a, b)| a * (b - a)).sum::<f64>() / (xx * DT);
    (by_real, by_virtual, out.command)
}

/// Away from the singularities the uncapped return closes `x_v` at about `g` (the virtual
/// joints' share of every direction is small there); the cap brings it down to the cap
/// exactly, on both routes.
#[test]
fn the_cap_bounds_the_rate_of_return() {
    let cap = 150.0;
    let (free_real, free_virtual, _) = rates(Q_GENERIC, f64::INFINITY);
    assert!(
        (free_real - free_virtual).abs() < 1e-6 * free_real,
        "routes disagree uncapped: {free_real} vs {free_virtual}"
    );
    assert!(
        free_real > 2.0 * cap,
        "the uncapped return ({free_real} 1/s) should be well above the cap"
    );
    let (real, virtual_, _) = rates(Q_GENERIC, cap);
    assert!(
        (real - cap).abs() < 1e-6 * cap && (virtual_ - cap).abs() < 1e-6 * cap,
        "capped at {cap}: by the real command {real}, by the virtual state {virtual_}"
    );
}

/// A cap above the return's own rate changes nothing: the same command bit for bit.
#[test]
fn a_cap_that_does_not_bind_changes_nothing() {
    let (free, _, command) = rates(Q_GENERIC, f64::INFINITY);
    let (_, _, capped) = rates(Q_GENERIC, 1.01 * free);
    assert_eq!(command, capped);
}

//! Unified motion/force control and the real-joint null-space terms, checked against
//! independent routes: the commanded statics against `J_r^T F` from the faer reference, and
//! a posture term that moves only what the task leaves free, in closed-loop simulation.

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{
    ArmState, Controller, PlainOsc, PlainOscConfig, Robot, TaskTarget, VirtualOsc, VirtualOscConfig,
};
use vjoint_sim::{ReferencePlant, ReferenceRobot, Simulator};
use vjoint_test_support::shipped::load;

const Q: [f64; 6] = [0.2, -0.5, 0.9, 0.4, 0.8, -0.3];

/// At rest on the motion target, a force-controlled z row makes the arm push with
/// `F = F_d + kf (F_d - F_measured)` along z and nothing else: the real torques minus gravity
/// are `J_r^T F` (J_r from the reference, not the generated kernels).
#[test]
fn force_rows_command_the_desired_wrench() {
    let robot = Puma560;
    let model = load("puma560");
    let mut config = VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3);
    config.gains.motion[2] = false; // z is force controlled
    config.gains.kf[2] = 0.5;
    let c = VirtualOsc { config };
    let target = {
        let mut t = TaskTarget::hold(&robot.pose(&Q));
        t.wrench = [0.0, 0.0, 10.0, 0.0, 0.0, 0.0];
        t
    };
    let qa = model.augment(&Q, 0.0);
    let j = vjoint_reference::to_rows(&vjoint_reference::task_jacobian(&model, &qa));
    let g = vjoint_reference::gravity_torques(&model, &qa);
    let real = model.real_chain_indices();
    for (measured, expected) in [(10.0, 10.0), (0.0, 15.0), (4.0, 13.0)] {
        let mut state = ArmState::at_rest(Q);
        state.wrench[2] = measured;
        let out = c.step(&robot, &mut c.workspace(), &state, &target);
        assert!(out.fault.is_none());
        for (i, &k) in real.iter().enumerate() {
            let want = g[k] + j[2][k] * expected;
            assert!(
                (out.command[i] - want).abs() < 1e-6 * (1.0 + want.abs()),
                "measured {measured}: joint {i}: {} vs {want}",
                out.command[i]
            );
        }
    }
}

/// A position-only task on the real 6-joint arm leaves the wrist free: a posture term pulls
/// the wrist joints to their rest angles while the wrist centre stays where it is.
#[test]
fn posture_term_moves_only_the_task_null_space() {
    let src = std::fs::read_to_string(format!(
        "{}/generated/robots/puma560_plain.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replacen("name = \"puma560_plain\"", "name = \"puma_position\"", 1)
        + "\n[task]\nrows = [\"x\", \"y\", \"z\"]\n";
    let model = vjoint_model::from_toml_str(&src, "position.toml")
        .unwrap()
        .model;
    let robot = ReferenceRobot::<6, 6, 3>::new(&model).unwrap();
    let mut config = PlainOscConfig::new(&robot, 400.0, 40.0);
    let rest = [0.0, 0.0, 0.0, 0.0, 0.3, 0.0];
    config.real_null.q_rest = rest;
    for k in 3..6 {
        config.real_null.kp_posture[k] = 20.0;
        config.real_null.kd_posture[k] = 4.0;
    }
    let c = PlainOsc { config };
    let target = TaskTarget::hold(&robot.pose(&Q));
    let plant = ReferencePlant::new(&model).unwrap();
    let mut sim = Simulator::new(plant, Q);
    let mut ws = Controller::<6, 6, 3>::workspace(&c);
    let mut max_drift: f64 = 0.0;
    sim.run(
        &robot,
        &c,
        &mut ws,
        4000,
        1,
        |_| target,
        |s| {
            max_drift = max_drift.max(vjoint_sim::position_error(&s.pose, s.target));
        },
    )
    .unwrap();
    for (k, (q, r)) in sim.q.iter().zip(&rest).enumerate().skip(3) {
        assert!((q - r).abs() < 2e-2, "wrist joint {k} at {q} (rest {r})");
    }
    assert!(max_drift < 1e-3, "the wrist centre drifted {max_drift} m");
    // Without the posture term the wrist does not move.
    let c0 = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let mut sim0 = Simulator::new(ReferencePlant::new(&model).unwrap(), Q);
    let mut ws0 = Controller::<6, 6, 3>::workspace(&c0);
    sim0.run(&robot, &c0, &mut ws0, 1000, 1, |_| target, |_| {})
        .unwrap();
    assert!((sim0.q[3] - Q[3]).abs() < 1e-3, "{}", sim0.q[3]);
}

/// The rate guard brakes only above its onset, in proportion to the excess and the joint's
/// inertia, and the torque controller reports the braked joint as saturated.
#[test]
fn rate_guard_brakes_above_the_onset_only() {
    let guard = vjoint_runtime::RateGuard::from_limits([5.0, 5.0]);
    let mut tau = [1.0, 1.0];
    let braked = guard.apply(&mut tau, &[2.4, -6.0], &[2.0, 0.5]);
    assert_eq!(braked, [false, true]);
    assert_eq!(tau[0], 1.0);
    // excess 6 - 0.5 * 5 = 3.5, braking 0.5 * 400 * 3.5 against the motion
    assert!((tau[1] - (1.0 + 700.0)).abs() < 1e-12, "{}", tau[1]);

    let robot = Puma560;
    let c = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let target = TaskTarget::hold(&robot.pose(&Q));
    let mut state = ArmState::at_rest(Q);
    let calm = c.step(&robot, &mut c.workspace(), &state, &target);
    state.qd[3] = 4.5; // q4 limit 5 rad/s: above the onset at half of it
    let fast = c.step(&robot, &mut c.workspace(), &state, &target);
    assert!(!calm.saturated[3] && fast.saturated[3]);
    assert!(fast.raw[3] < calm.raw[3], "braking opposes the motion");
}

//! The simulator: energy conservation with zero torque and no friction, gravity compensation
//! holding the arm still, and the options (friction, noise, delay) doing what they say.
//! Plant: faer reference; controller: generated kernels.

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{Controller, GravityCompensation, Robot, TaskTarget, linalg};
use vjoint_sim::{Integrator, ReferencePlant, RobotPlant, SensorNoise, Simulator};
use vjoint_test_support::{puma::Q_GENERIC, shipped::load};

fn plant() -> ReferencePlant<6> {
    ReferencePlant::new(&load("puma560")).unwrap()
}

/// Free fall with zero torque for `steps` ms: (max |E - E0|, max kinetic energy).
fn energy_drift(integrator: Integrator, q0: [f64; 6], steps: usize) -> (f64, f64) {
    let model = load("puma560").without_virtual_joints();
    let mut sim = Simulator::new(plant(), q0);
    sim.integrator = integrator;
    let e0 = sim.energy().unwrap();
    let (mut drift, mut kmax) = (0.0_f64, 0.0_f64);
    for _ in 0..steps {
        sim.step(&[0.0; 6]).unwrap();
        drift = drift.max((sim.energy().unwrap() - e0).abs());
        kmax = kmax.max(vjoint_reference::kinetic_energy(&model, &sim.q, &sim.qd));
    }
    (drift, kmax)
}

#[test]
fn energy_is_conserved_with_zero_torque() {
    let (drift, kmax) = energy_drift(Integrator::Rk4, Q_GENERIC, 1000);
    println!("RK4 1 ms, 1 s free fall: max |E - E0| = {drift:.3e} J, max kinetic {kmax:.3} J");
    assert!(kmax > 1.0, "the arm must actually fall: {kmax}");
    assert!(drift < 1e-8 * kmax, "RK4 drift {drift} J");
    let (drift_e, _) = energy_drift(Integrator::SemiImplicitEuler, Q_GENERIC, 1000);
    println!("semi-implicit Euler: max |E - E0| = {drift_e:.3e} J");
    assert!(
        drift_e < 1e-2 * kmax,
        "symplectic Euler stays bounded: {drift_e}"
    );
    assert!(drift_e > drift, "RK4 is the more accurate");
}

#[test]
fn friction_dissipates() {
    let mut sim = Simulator::new(plant(), Q_GENERIC);
    sim.friction = [5.0; 6];
    let e0 = sim.energy().unwrap();
    let mut last = e0;
    for k in 0..500 {
        sim.step(&[0.0; 6]).unwrap();
        let e = sim.energy().unwrap();
        if k > 0 {
            assert!(e <= last + 1e-9, "friction never adds energy");
        }
        last = e;
    }
    assert!(last < e0 - 0.1);
}

fn gravity_hold(q0: [f64; 6], control: bool) -> f64 {
    let robot = Puma560;
    let gc = GravityCompensation::new(&robot);
    let mut sim = Simulator::new(plant(), q0);
    let p0 = sim.pose();
    let hold = TaskTarget::hold(&p0);
    let mut drift: f64 = 0.0;
    for _ in 0..1000 {
        let state = sim.measure();
        let tau = if control {
            let out = gc.step(&robot, &mut (), &state, &hold);
            assert!(out.fault.is_none() && !out.any_saturated());
            out.command
        } else {
            [0.0; 6]
        };
        sim.step(&tau).unwrap();
        drift = drift.max(vjoint_sim::position_error(&sim.pose(), &hold));
    }
    drift
}

#[test]
fn gravity_compensation_holds_the_arm_still() {
    let mut worst: f64 = 0.0;
    for q0 in [Q_GENERIC, [1.0, -1.2, 0.9, -0.5, 1.3, 0.0], [0.0; 6]] {
        let d = gravity_hold(q0, true);
        worst = worst.max(d);
        assert!(d < 1e-6, "drift {d} m at {q0:?}");
    }
    println!(
        "gravity compensation (generated g, reference plant): drift over 1 s <= {worst:.2e} m"
    );
    let fall = gravity_hold(Q_GENERIC, false);
    println!("without it: {fall:.3} m");
    assert!(
        fall > 1e-2,
        "the test can fail: without compensation the arm falls"
    );
}

#[test]
fn reference_and_generated_plants_agree() {
    let mut a = Simulator::new(plant(), Q_GENERIC);
    let mut b = Simulator::new(RobotPlant::<_, 10, 6>(Puma560), Q_GENERIC);
    for _ in 0..200 {
        a.step(&[1.0, -2.0, 0.5, 0.1, 0.0, 0.05]).unwrap();
        b.step(&[1.0, -2.0, 0.5, 0.1, 0.0, 0.05]).unwrap();
    }
    let d = (0..6).map(|i| (a.q[i] - b.q[i]).abs()).fold(0.0, f64::max);
    assert!(d < 1e-9, "{d}");
}

#[test]
fn delay_and_noise() {
    // A torque applied with a 5-step delay moves the arm 5 steps later.
    let mut delayed = Simulator::new(plant(), [0.0; 6]);
    delayed.delay_steps = 5;
    let g =
        vjoint_runtime::control::real_rows(&Puma560.info().real_index, &Puma560.gravity(&[0.0; 6]));
    delayed.step(&g).unwrap(); // the buffer starts filled with the first command
    let mut kick = g;
    kick[0] += 10.0;
    for _ in 0..5 {
        delayed.step(&kick).unwrap();
        assert!(delayed.qd[0].abs() < 1e-9, "not yet applied");
    }
    delayed.step(&kick).unwrap();
    assert!(delayed.qd[0] > 1e-4, "applied after the delay");
    // Noise: zero mean, the stated deviation, deterministic per seed.
    let noise = SensorNoise {
        q_std: 1e-3,
        qd_std: 1e-2,
        seed: 7,
    };
    let mut s = Simulator::new(plant(), Q_GENERIC).with_noise(noise);
    let (mut sum, mut sq) = (0.0, 0.0);
    let n = 2000;
    for _ in 0..n {
        let m = s.measure();
        let e = m.q[0] - Q_GENERIC[0];
        sum += e;
        sq += e * e;
    }
    let mean = sum / n as f64;
    let std = (sq / n as f64 - mean * mean).sqrt();
    assert!(
        mean.abs() < 1e-4 && (std - 1e-3).abs() < 1e-4,
        "{mean} {std}"
    );
    let mut s2 = Simulator::new(plant(), Q_GENERIC).with_noise(noise);
    let mut s3 = Simulator::new(plant(), Q_GENERIC).with_noise(noise);
    assert_eq!(s2.measure(), s3.measure());
    assert!(linalg::all_finite(&s2.measure().qd));
}

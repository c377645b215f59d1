//! The generated control steps (`virtual_osc_step`, `plain_osc_step`) against today's runtime
//! route: the same controllers, once on a shipped robot (which provides the generated step, so
//! `VirtualOsc` and `PlainOsc` call it) and once on the same robot behind a wrapper that hides
//! the step (the trait's default `None`: the runtime's `dynamics_terms`, dense `L D L^T`
//! solves, `Jbar` and `osc_torque`). Two independent routes to the same law: the generated one
//! factors M symbolically on its zeros and never forms `Jbar`.
//!
//! Compared: the command before saturation, the fault, the workspace's Gamma, task error and
//! Lambda, and the integrated virtual state, over 1000 random configurations per robot (random
//! velocities, virtual states, targets, gains, force rows and posture terms), at the singular
//! sets, and with non-finite inputs.

use vjoint_generated::planar2::Planar2;
use vjoint_generated::puma560::Puma560;
use vjoint_generated::puma560_plain::Puma560Plain;
use vjoint_generated::ur5e::{self, Ur5e};
use vjoint_runtime::linalg;
use vjoint_runtime::{
    ArmState, Controller, KernelError, OscStepInput, PlainOsc, PlainOscConfig, Robot, TaskTarget,
    VirtualOsc, VirtualOscConfig, VirtualState,
};
use vjoint_test_support::Rng;
use vjoint_test_support::measure::rel_err;
use vjoint_test_support::pose::displace;
use vjoint_test_support::puma::singular_configurations;
use vjoint_test_support::robots::{KernelsOnly, StepCounter};

/// The relative agreement the issue asks for, where `J M^-1 J^T` is well conditioned.
const TOL: f64 = 1e-12;

/// `cond_inf(J M^-1 J^T)` of the law's joint space (`real`: the real joints only), from the
/// kernels, by the runtime's own linear algebra.
fn task_condition<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    q: &[f64; N],
    real: bool,
) -> f64 {
    let info = robot.info();
    let j = robot.jacobian(q);
    let m = robot.mass_matrix(q);
    let keep = |k: usize| !real || !info.is_virtual[k];
    // The real block: virtual columns of J zeroed, virtual rows and columns of M the identity.
    let (jm, mm) = if real {
        let mut jm = [[0.0; D]; M];
        let mut mm = [[0.0; D]; D];
        for r in 0..M {
            for k in 0..D {
                if keep(k) {
                    jm[r][k] = j[r][k];
                }
            }
        }
        for i in 0..D {
            for k in 0..D {
                mm[i][k] = if keep(i) && keep(k) {
                    m[i][k]
                } else if i == k {
                    1.0
                } else {
                    0.0
                };
            }
        }
        (jm, mm)
    } else {
        (j, m)
    };
    let Ok(f) = linalg::Ldlt::factor(&mm, 0.0) else {
        return f64::INFINITY;
    };
    let minv_jt = f.solve_transposed(&jm);
    let a = linalg::mat_mul(&jm, &minv_jt);
    let Ok(fa) = linalg::Ldlt::factor(&a, 0.0) else {
        return f64::INFINITY;
    };
    let inv = fa.inverse();
    let norm = |x: &[[f64; M]; M]| {
        x.iter()
            .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    norm(&a) * norm(&inv)
}

/// One random case: state, target (displaced from the pose, moving), virtual state.
fn random_case<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(
    robot: &R,
    rng: &mut Rng,
) -> (ArmState<N>, TaskTarget, VirtualState<D>) {
    let info = robot.info();
    let q: [f64; N] = std::array::from_fn(|i| {
        let (lo, hi) = (info.position_lower[i], info.position_upper[i]);
        if lo.is_finite() && hi.is_finite() {
            rng.range(lo, hi)
        } else {
            rng.range(-3.0, 3.0)
        }
    });
    let qd: [f64; N] = std::array::from_fn(|_| rng.range(-1.5, 1.5));
    let wrench: [f64; 6] = std::array::from_fn(|_| rng.range(-20.0, 20.0));
    let pose = robot.pose(&q);
    let (position, rotation) = displace(&pose, rng.vec3(0.05), rng.vec3(0.2));
    let target = TaskTarget {
        position,
        rotation,
        velocity: std::array::from_fn(|_| rng.range(-0.5, 0.5)),
        acceleration: std::array::from_fn(|_| rng.range(-2.0, 2.0)),
        wrench: std::array::from_fn(|_| rng.range(-10.0, 10.0)),
    };
    let mut vs = VirtualState::default();
    for k in 0..D {
        if info.is_virtual[k] {
            vs.q[k] = rng.range(-0.02, 0.02);
            vs.qd[k] = rng.range(-0.3, 0.3);
        }
    }
    (ArmState { q, qd, wrench }, target, vs)
}

/// Random gains: per-row kp, kv, some force rows with kf, posture terms.
fn randomise_gains<const N: usize, const M: usize>(
    rng: &mut Rng,
    gains: &mut vjoint_runtime::TaskGains<M>,
    real_null: &mut vjoint_runtime::RealNullSpace<N>,
) {
    for i in 0..M {
        gains.kp[i] = rng.range(10.0, 1000.0);
        gains.kv[i] = rng.range(2.0, 60.0);
        gains.motion[i] = !rng.coin(0.2);
        gains.kf[i] = rng.range(0.0, 1.0);
    }
    for i in 0..N {
        real_null.kp_posture[i] = rng.range(0.0, 5.0);
        real_null.kd_posture[i] = rng.range(0.0, 2.0);
        real_null.q_rest[i] = rng.range(-1.0, 1.0);
    }
    real_null.k_limit = if rng.coin(0.5) { 50.0 } else { 0.0 };
}

/// Worst relative disagreement of two results of the same step, and whether they faulted alike.
struct Agreement {
    worst: f64,
    worst_widened: f64,
    widened: usize,
    faults: usize,
    cases: usize,
}

impl Agreement {
    fn new() -> Self {
        Agreement {
            worst: 0.0,
            worst_widened: 0.0,
            widened: 0,
            faults: 0,
            cases: 0,
        }
    }

    /// Record `err`, allowed `TOL`, or `10 cond eps` where that is larger (capped at 1e-6):
    /// near a singularity of the plain arm Lambda is determined only to `cond eps` by any
    /// implementation (as in `generated_vs_reference.rs`).
    fn record(&mut self, what: &str, err: f64, cond: f64) {
        if err <= TOL {
            self.worst = self.worst.max(err);
            return;
        }
        let widened = (10.0 * cond * f64::EPSILON).min(1e-6);
        self.widened += 1;
        self.worst_widened = self.worst_widened.max(err);
        assert!(
            err <= widened,
            "{what}: {err:.2e} > max({TOL:.0e}, 10 cond eps = {widened:.2e}) (cond {cond:.2e})"
        );
    }
}

fn flat<const M: usize>(m: &[[f64; M]; M]) -> Vec<f64> {
    m.concat()
}

/// `VirtualOsc` on `robot` (generated step) and on its runtime route, one step each from the
/// same workspace. `weighted`: random virtual weights (1 to 200) and random `rotation_only`
/// flags on the revolute virtual joints (the joints with angular task rows), else the
/// configuration of `VirtualOscConfig::new`. Every case must have gone through the robot's
/// generated step.
fn compare_virtual<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M> + Copy>(
    robot: R,
    seed: u64,
    extra: &[[f64; N]],
    weighted: bool,
) -> Agreement {
    let slow = KernelsOnly(&robot);
    let counted = StepCounter::new(&robot);
    let revolute = vjoint_runtime::rotational_virtual_joints(&robot);
    let mut rng = Rng::new(seed);
    let mut agree = Agreement::new();
    let mut cases: Vec<_> = (0..1000).map(|_| random_case(&robot, &mut rng)).collect();
    for q in extra {
        let (mut s, t, vs) = random_case(&robot, &mut rng);
        s.q = *q;
        cases.push((s, t, vs));
    }
    for (n, (state, target, vs)) in cases.iter().enumerate() {
        let mut ctrl = VirtualOsc {
            config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
        };
        randomise_gains(&mut rng, &mut ctrl.config.gains, &mut ctrl.config.real_null);
        ctrl.config.virtual_feedback = rng.coin(0.8);
        if weighted {
            for (k, &rev) in revolute.iter().enumerate() {
                if ctrl.config.is_virtual[k] {
                    ctrl.config.virtual_weight[k] = rng.range(1.0, 200.0);
                    ctrl.config.rotation_only[k] = rev && rng.coin(0.5);
                }
            }
        }
        let (mut w1, mut w2) = (ctrl.workspace(), ctrl.workspace());
        w1.virtual_state = *vs;
        w2.virtual_state = *vs;
        let before = counted.answered.get();
        let a = ctrl.step(&counted, &mut w1, state, target);
        let b = ctrl.step(&slow, &mut w2, state, target);
        assert!(
            counted.answered.get() > before,
            "case {n}: the generated step was not used"
        );
        assert_eq!(a.fault, b.fault, "case {n}: faults differ");
        agree.cases += 1;
        if a.fault.is_some() {
            agree.faults += 1;
            assert_eq!(a.raw, b.raw, "case {n}: safe outputs differ");
            continue;
        }
        let cond = task_condition(&robot, &state.q, false);
        let what = format!("virtual case {n}");
        agree.record(&what, rel_err(&a.raw, &b.raw, 1.0), cond);
        agree.record(&what, rel_err(&w1.gamma, &w2.gamma, 1.0), cond);
        agree.record(&what, rel_err(&w1.error, &w2.error, 1e-3), cond);
        agree.record(
            &what,
            rel_err(&flat(&w1.lambda), &flat(&w2.lambda), 1e-3),
            cond,
        );
        agree.record(
            &what,
            rel_err(&w1.virtual_state.q, &w2.virtual_state.q, 1e-6),
            cond,
        );
        agree.record(
            &what,
            rel_err(&w1.virtual_state.qd, &w2.virtual_state.qd, 1e-3),
            cond,
        );
        assert_eq!(a.saturated, b.saturated, "case {n}: saturation differs");
    }
    agree
}

/// `PlainOsc` on `robot` (generated step) and on its runtime route.
fn compare_plain<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M> + Copy>(
    robot: R,
    seed: u64,
    extra: &[[f64; N]],
) -> Agreement {
    let slow = KernelsOnly(&robot);
    let mut rng = Rng::new(seed);
    let mut agree = Agreement::new();
    let mut cases: Vec<_> = (0..1000).map(|_| random_case(&robot, &mut rng)).collect();
    for q in extra {
        let (mut s, t, vs) = random_case(&robot, &mut rng);
        s.q = *q;
        cases.push((s, t, vs));
    }
    for (n, (state, target, _)) in cases.iter().enumerate() {
        let mut ctrl = PlainOsc {
            config: PlainOscConfig::new(&robot, 400.0, 40.0),
        };
        randomise_gains(&mut rng, &mut ctrl.config.gains, &mut ctrl.config.real_null);
        let ws = <PlainOsc<N, M> as Controller<N, D, M>>::workspace(&ctrl);
        let (mut w1, mut w2) = (ws, ws);
        let a = ctrl.step(&robot, &mut w1, state, target);
        let b = ctrl.step(&slow, &mut w2, state, target);
        assert_eq!(a.fault, b.fault, "case {n}: faults differ");
        agree.cases += 1;
        if a.fault.is_some() {
            agree.faults += 1;
            assert_eq!(a.raw, b.raw, "case {n}: safe outputs differ");
            continue;
        }
        let cond = task_condition(&robot, &state.q, true);
        let what = format!("plain case {n}");
        agree.record(&what, rel_err(&a.raw, &b.raw, 1.0), cond);
        agree.record(&what, rel_err(&w1.error, &w2.error, 1e-3), cond);
        agree.record(
            &what,
            rel_err(&flat(&w1.lambda), &flat(&w2.lambda), 1e-3),
            cond,
        );
        assert_eq!(a.saturated, b.saturated, "case {n}: saturation differs");
    }
    agree
}

fn report(name: &str, a: &Agreement) {
    eprintln!(
        "{name}: {} cases, {} faulted alike, worst {:.1e} within {TOL:.0e}; {} comparisons \
         beyond it (within 10 cond eps), worst {:.1e}",
        a.cases, a.faults, a.worst, a.widened, a.worst_widened
    );
}

fn puma_singular() -> Vec<[f64; 6]> {
    singular_configurations().iter().map(|s| s.q).collect()
}

#[test]
fn the_generated_steps_are_provided_and_the_wrapper_hides_them() {
    let q = [0.3, -0.6, 0.5, 0.4, 0.9, 0.2];
    let input = OscStepInput {
        q,
        qd: [0.0; 10],
        q_virtual: [0.0; 10],
        gamma0: [0.0; 10],
        position: [0.0; 3],
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        velocity: [0.0; 6],
        acceleration: [0.0; 6],
        force: [0.0; 6],
        kp: [1.0; 6],
        kv: [1.0; 6],
        motion: [true; 6],
        virtual_weight: [1.0; 10],
        rotation_only: [false; 10],
        pivot_tolerance: 1e-10,
    };
    assert!(matches!(Puma560.virtual_osc_step(&input), Some(Ok(_))));
    assert!(KernelsOnly(&Puma560).virtual_osc_step(&input).is_none());
    let plain = OscStepInput {
        q,
        qd: [0.0; 6],
        q_virtual: [0.0; 6],
        gamma0: [0.0; 6],
        ..input_plain(&input)
    };
    assert!(matches!(Puma560Plain.plain_osc_step(&plain), Some(Ok(_))));
    assert!(matches!(Puma560.plain_osc_step(&plain), Some(Ok(_))));
    assert!(
        Puma560Plain
            .virtual_osc_step(&OscStepInput { ..plain })
            .is_none()
    );
    // Non-finite input: the generated function's own check.
    let mut bad = input;
    bad.q[3] = f64::NAN;
    assert_eq!(
        Puma560.virtual_osc_step(&bad),
        Some(Err(KernelError::NonFiniteInput))
    );
    let mut bad = plain;
    bad.rotation[1][2] = f64::INFINITY;
    assert_eq!(
        Puma560Plain.plain_osc_step(&bad),
        Some(Err(KernelError::NonFiniteInput))
    );
}

fn input_plain(i: &OscStepInput<6, 10, 6>) -> OscStepInput<6, 6, 6> {
    OscStepInput {
        q: i.q,
        qd: [0.0; 6],
        q_virtual: [0.0; 6],
        gamma0: [0.0; 6],
        position: i.position,
        rotation: i.rotation,
        velocity: i.velocity,
        acceleration: i.acceleration,
        force: i.force,
        kp: i.kp,
        kv: i.kv,
        motion: i.motion,
        virtual_weight: [1.0; 6],
        rotation_only: [false; 6],
        pivot_tolerance: i.pivot_tolerance,
    }
}

#[test]
fn puma560_virtual_step_equals_the_runtime_step() {
    let a = compare_virtual(Puma560, 15, &puma_singular(), false);
    report("puma560 virtual_osc_step", &a);
    assert_eq!(
        a.widened, 0,
        "the augmented arm's Lambda is well conditioned"
    );
}

#[test]
fn puma560_weighted_virtual_step_equals_the_runtime_step() {
    let a = compare_virtual(Puma560, 21, &puma_singular(), true);
    report("puma560 virtual_osc_step, weighted", &a);
    assert_eq!(a.widened, 0);
}

#[test]
fn ur5e_virtual_step_with_weights_and_rotation_only_equals_the_runtime_step() {
    // The UR5e's offset virtual rotation (`v1`) is rotation-only by default; the weights and
    // the other flags random.
    assert!(
        VirtualOscConfig::new(&Ur5e, 1.0, 1.0, 1e-3)
            .rotation_only
            .iter()
            .any(|&r| r)
    );
    let d = compare_virtual(Ur5e, 23, &[], false);
    report("ur5e virtual_osc_step, defaults", &d);
    let a = compare_virtual(Ur5e, 22, &[], true);
    report("ur5e virtual_osc_step, weighted", &a);
    assert!(
        d.widened <= 10,
        "{} comparisons needed 10 cond eps",
        d.widened
    );
    // Heavy virtual joints (up to 200 times the spec's) leave the augmented Lambda nearly the
    // real arm's, ill conditioned near its singularities: 167 of 6000 comparisons at seed 22
    // needed 10 cond eps (of the unweighted law, the smaller), the worst 4e-11.
    assert!(
        a.widened <= 300,
        "{} comparisons needed 10 cond eps",
        a.widened
    );
    assert!(a.worst_widened <= 1e-10, "worst {:.1e}", a.worst_widened);
}

/// The step covers `rotation_only` on the revolute virtual joints only: the flag on a real
/// joint or a prismatic virtual one is answered `None` (the runtime's algebra).
#[test]
fn a_rotation_only_flag_the_step_does_not_cover_is_answered_none() {
    let info = Ur5e.info();
    let revolute = vjoint_runtime::rotational_virtual_joints(&Ur5e);
    let q = [0.3, -0.6, 0.5, 0.4, 0.9, 0.2];
    let pose = Ur5e.pose(&q);
    let config = VirtualOscConfig::new(&Ur5e, 100.0, 20.0, 1e-3);
    let mut input = OscStepInput {
        q,
        qd: [0.0; ur5e::DOF],
        q_virtual: [0.0; ur5e::DOF],
        gamma0: [0.0; ur5e::DOF],
        position: [pose[0][3], pose[1][3], pose[2][3]],
        rotation: std::array::from_fn(|i| std::array::from_fn(|j| pose[i][j])),
        velocity: [0.0; 6],
        acceleration: [0.0; 6],
        force: [0.0; 6],
        kp: [1.0; 6],
        kv: [1.0; 6],
        motion: [true; 6],
        virtual_weight: [1.0; ur5e::DOF],
        rotation_only: [false; ur5e::DOF],
        pivot_tolerance: 1e-10,
    };
    for (k, &rev) in revolute.iter().enumerate() {
        input.rotation_only = [false; ur5e::DOF];
        input.rotation_only[k] = true;
        let covered = info.is_virtual[k] && rev;
        assert_eq!(
            Ur5e.virtual_osc_step(&input).is_some(),
            covered,
            "joint {k}"
        );
    }
    input.rotation_only = config.rotation_only;
    assert!(matches!(Ur5e.virtual_osc_step(&input), Some(Ok(_))));
}

/// The experiments' default `virtual-osc` (weight 50 on the virtual joints that absorb
/// position, the offset virtual rotations rotation-only) runs the generated step on the shipped
/// arms that have such joints.
#[test]
fn the_default_virtual_osc_config_goes_through_the_generated_step() {
    fn check<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>>(robot: &R) {
        let name = robot.info().name;
        let config =
            vjoint_experiments::controllers::virtual_osc_config(robot, &Default::default());
        assert!(
            config.virtual_weight.iter().any(|&w| w != 1.0),
            "{name}: the default weights some virtual joints"
        );
        let ctrl = VirtualOsc { config };
        let counted = StepCounter::new(robot);
        let mut ws = ctrl.workspace();
        let q: [f64; N] = std::array::from_fn(|i| 0.3 + 0.1 * i as f64);
        let state = ArmState::at_rest(q);
        let target = TaskTarget::hold(&robot.pose(&q));
        for _ in 0..10 {
            let out = ctrl.step(&counted, &mut ws, &state, &target);
            assert_eq!(out.fault, None, "{name}");
        }
        assert!(
            counted.answered.get() >= 10,
            "{name}: the generated step was not used"
        );
    }
    assert!(
        vjoint_experiments::controllers::virtual_osc_config(&Ur5e, &Default::default())
            .rotation_only
            .iter()
            .any(|&r| r),
        "the UR5e's default has a rotation-only joint"
    );
    check(&Ur5e);
    check(&Puma560);
    check(&vjoint_generated::panda::Panda);
}

#[test]
fn puma560_plain_step_on_the_augmented_robot_equals_the_runtime_step() {
    let a = compare_plain(Puma560, 16, &puma_singular());
    report("puma560 plain_osc_step", &a);
    // The four singular configurations fault (rank deficient) on both routes.
    assert!(a.faults >= 4);
    assert!(
        a.widened <= 100,
        "{} comparisons needed 10 cond eps",
        a.widened
    );
}

#[test]
fn puma560_plain_step_equals_the_runtime_step() {
    let a = compare_plain(Puma560Plain, 17, &puma_singular());
    report("puma560_plain plain_osc_step", &a);
    assert!(a.faults >= 4);
    // Only near the plain arm's singularities (28 of 3000 comparisons at seed 17).
    assert!(
        a.widened <= 100,
        "{} comparisons needed 10 cond eps",
        a.widened
    );
}

#[test]
fn planar2_steps_equal_the_runtime_steps() {
    // The stretched and folded elbow.
    let singular = [[0.4, 0.0], [-1.0, std::f64::consts::PI]];
    let v = compare_virtual(Planar2, 18, &singular, false);
    report("planar2 virtual_osc_step", &v);
    assert_eq!(v.widened, 0);
    let p = compare_plain(Planar2, 19, &singular);
    report("planar2 plain_osc_step", &p);
    assert!(p.faults >= 1);
}

#[test]
fn non_finite_inputs_fault_alike() {
    let robot = Puma560;
    let slow = KernelsOnly(&robot);
    let mut rng = Rng::new(20);
    let (state, target, vs) = random_case(&robot, &mut rng);
    let vosc = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let posc = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let mut bad_states = Vec::new();
    for k in 0..6 {
        let mut s = state;
        s.q[k] = f64::NAN;
        bad_states.push((s, target));
        let mut s = state;
        s.qd[k] = f64::INFINITY;
        bad_states.push((s, target));
        let mut t = target;
        t.velocity[k] = f64::NAN;
        bad_states.push((state, t));
        let mut t = target;
        t.acceleration[k] = f64::NEG_INFINITY;
        bad_states.push((state, t));
    }
    let mut t = target;
    t.rotation[2][1] = f64::NAN;
    bad_states.push((state, t));
    let mut s = state;
    s.wrench[4] = f64::NAN;
    bad_states.push((s, target));
    for (s, t) in &bad_states {
        let (mut w1, mut w2) = (vosc.workspace(), vosc.workspace());
        w1.virtual_state = vs;
        w2.virtual_state = vs;
        let a = vosc.step(&robot, &mut w1, s, t);
        let b = vosc.step(&slow, &mut w2, s, t);
        assert!(a.fault.is_some());
        assert_eq!((a.fault, a.raw, a.command), (b.fault, b.raw, b.command));
        assert_eq!(w1, w2);
        let ws = <PlainOsc<6, 6> as Controller<6, 10, 6>>::workspace(&posc);
        let (mut w1, mut w2) = (ws, ws);
        let a = posc.step(&robot, &mut w1, s, t);
        let b = posc.step(&slow, &mut w2, s, t);
        assert!(a.fault.is_some());
        assert_eq!((a.fault, a.raw, a.command), (b.fault, b.raw, b.command));
    }
    // A non-finite virtual state is reset on both routes, and the steps agree after it.
    let (mut w1, mut w2) = (vosc.workspace(), vosc.workspace());
    w1.virtual_state.q[0] = f64::NAN;
    w2.virtual_state.q[0] = f64::NAN;
    let a = vosc.step(&robot, &mut w1, &state, &target);
    let b = vosc.step(&slow, &mut w2, &state, &target);
    assert_eq!(a.fault, None);
    assert!(rel_err(&a.raw, &b.raw, 1.0) <= TOL);
}

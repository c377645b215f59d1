//! The control step under hostile inputs (issue 7), every controller on the generated PUMA 560
//! kernels: random states and targets with NaN, infinite and 1e300 entries, huge velocities and
//! configurations far outside the joint limits, one step at a time and in sequences on one
//! workspace. Properties, for every step:
//! - the command (and `raw`) is finite, and within the effort (torque) or velocity (rate)
//!   limits of the spec, faulted or not;
//! - a non-finite input the controller reads is reported as `Fault::NonFiniteInput`;
//! - a faulted step sends the configured safe output: zero, or (torque controllers with
//!   `SafeOutput::GravityCompensation`) the real gravity torques at `q` when `q` is finite;
//! - the virtual state of the virtual-joint controllers stays finite.
//!
//! `VelocityToTorque` faults with gravity compensation on any non-finite input (its outer rate
//! controller reads the target and the wrench too); an outer kernel fault (zero rate) goes
//! through the inner joint loop as a holding torque, finite and within limits.
//!
//! Cases (release, about a second): 3 strategies x 1500 cases x 11 controllers single steps, and
//! 375 sequences of 40 steps x 11 controllers.

// Joint loops index several arrays at once; the boxed runner type is spelled out once.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

use proptest::prelude::*;
use vjoint_generated::puma560::Puma560;
use vjoint_generated::puma560_plain::Puma560Plain;
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Damping, Dls, DlsConfig, Fault,
    GravityCompensation, JointVelocityLoop, PlainOsc, PlainOscConfig, Robot, SafeOutput, SdrConfig,
    SingularDirectionRemoval, TaskTarget, VelocityToTorque, VirtualOsc, VirtualOscConfig,
    VirtualRrc, VirtualRrcConfig, Weighting, control, linalg,
};

const CASES: u32 = 1500;
const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

/// Which inputs a controller reads (a non-finite entry elsewhere need not fault).
#[derive(Clone, Copy, PartialEq)]
enum Reads {
    /// State and target.
    Everything,
    /// `q` only (gravity compensation).
    PositionsOnly,
}

/// What a faulted step must send.
#[derive(Clone, Copy, PartialEq)]
enum Expect {
    /// Exactly this safe output.
    Safe(SafeOutput),
    /// `VelocityToTorque`: gravity on a bad state, an inner-loop hold on a bad target.
    Wrapper,
}

fn nonfinite_state(s: &ArmState<6>) -> bool {
    !(linalg::all_finite(&s.q) && linalg::all_finite(&s.qd) && linalg::all_finite(&s.wrench))
}

fn nonfinite_target(t: &TaskTarget) -> bool {
    !(linalg::all_finite(&t.position)
        && linalg::all_finite_mat(&t.rotation)
        && linalg::all_finite(&t.velocity)
        && linalg::all_finite(&t.acceleration)
        && linalg::all_finite(&t.wrench))
}

fn gravity_real(q: &[f64; 6]) -> [f64; 6] {
    control::real_rows(&Puma560.info().real_index, &Puma560.gravity(q))
}

/// The properties of one step's output; `Err` describes a violation.
fn verify(
    out: &ControlOutput<6>,
    state: &ArmState<6>,
    target: &TaskTarget,
    reads: Reads,
    expect: Expect,
    last_rate: Option<&ControlOutput<6>>,
) -> Result<(), String> {
    let info = Puma560.info();
    let limit = match out.kind {
        CommandKind::Torque => info.effort_limit,
        CommandKind::Velocity => info.velocity_limit,
    };
    if !linalg::all_finite(&out.command) || !linalg::all_finite(&out.raw) {
        return Err(format!(
            "non-finite command {:?} raw {:?}",
            out.command, out.raw
        ));
    }
    for i in 0..6 {
        if out.command[i].abs() > limit[i] {
            return Err(format!(
                "joint {} command {} beyond its limit {} (fault {:?})",
                i + 1,
                out.command[i],
                limit[i],
                out.fault
            ));
        }
    }
    let bad_input = match reads {
        Reads::Everything => nonfinite_state(state) || nonfinite_target(target),
        Reads::PositionsOnly => !linalg::all_finite(&state.q),
    };
    if bad_input && out.fault != Some(Fault::NonFiniteInput) {
        return Err(format!("non-finite input, fault {:?}", out.fault));
    }
    if out.fault.is_none() {
        return Ok(());
    }
    let gravity_safe = || {
        let g = gravity_real(&state.q);
        if linalg::all_finite(&state.q) && linalg::all_finite(&g) {
            g
        } else {
            [0.0; 6]
        }
    };
    let expected = match expect {
        Expect::Safe(SafeOutput::Zero) => Some([0.0; 6]),
        Expect::Safe(SafeOutput::GravityCompensation) => Some(match out.kind {
            CommandKind::Torque => gravity_safe(),
            CommandKind::Velocity => [0.0; 6],
        }),
        // A non-finite input anywhere makes the wrapper fault with gravity compensation; an
        // outer KERNEL fault (zero rate) goes through the inner loop as a hold.
        Expect::Wrapper => {
            if bad_input {
                Some(gravity_safe())
            } else {
                let rate = last_rate.ok_or("wrapper without its rate")?;
                if rate.fault.is_some() && rate.command != [0.0; 6] {
                    return Err(format!("outer rate faulted with {:?}", rate.command));
                }
                None
            }
        }
    };
    if let Some(e) = expected
        && out.command != e
    {
        return Err(format!(
            "faulted ({:?}) with {:?}, expected the safe output {e:?}",
            out.fault, out.command
        ));
    }
    Ok(())
}

/// One controller under test, boxed behind closures so that one loop runs them all.
struct Case {
    name: &'static str,
    /// Fresh workspace, then `step` on it; returns the output, the last rate (wrappers) and
    /// whether the virtual state is finite.
    run: Box<
        dyn Fn(
            &[(ArmState<6>, TaskTarget)],
        ) -> Vec<(ControlOutput<6>, Option<ControlOutput<6>>, bool)>,
    >,
    reads: Reads,
    expect: Expect,
}

fn case<C>(
    name: &'static str,
    c: C,
    reads: Reads,
    expect: Expect,
    inspect: fn(&C::Workspace) -> (Option<ControlOutput<6>>, bool),
) -> Case
where
    C: Controller<6, 10, 6> + 'static,
{
    Case {
        name,
        run: Box::new(move |steps| {
            let mut ws = c.workspace();
            steps
                .iter()
                .map(|(s, t)| {
                    let out = c.step(&Puma560, &mut ws, s, t);
                    let (rate, finite) = inspect(&ws);
                    (out, rate, finite)
                })
                .collect()
        }),
        reads,
        expect,
    }
}

fn no_inspect<W>(_: &W) -> (Option<ControlOutput<6>>, bool) {
    (None, true)
}

fn controllers(safe_zero: bool) -> Vec<Case> {
    let robot = Puma560;
    let torque_safe = if safe_zero {
        SafeOutput::Zero
    } else {
        SafeOutput::GravityCompensation
    };
    let mut vosc = VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3);
    vosc.safe = torque_safe;
    let vrrc = VirtualRrcConfig::new(&robot, 20.0, 1e-3);
    let mut vrrc_diag = vrrc;
    vrrc_diag.weighting =
        Weighting::Diagonal([50.0, 50.0, 50.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    let mut posc = PlainOscConfig::new(&robot, 400.0, 40.0);
    posc.safe = torque_safe;
    let dls = DlsConfig::new(&robot, 20.0, Damping::Fixed(0.04));
    let pinv = DlsConfig::new(&robot, 20.0, Damping::Fixed(0.0));
    let adls = DlsConfig::new(
        &robot,
        20.0,
        Damping::Adaptive {
            lambda_max: 0.08,
            epsilon: 0.08,
        },
    );
    let sdr = SdrConfig::new(&robot, 20.0, 0.04);
    let inner = JointVelocityLoop::new(&robot, 40.0, 1e-3);
    let virt_osc = |ws: &vjoint_runtime::VirtualOscWorkspace<10, 6>| {
        let v = &ws.virtual_state;
        (None, linalg::all_finite(&v.q) && linalg::all_finite(&v.qd))
    };
    let virt_rrc = |ws: &vjoint_runtime::VirtualRrcWorkspace<10, 6>| {
        let v = &ws.virtual_state;
        (None, linalg::all_finite(&v.q) && linalg::all_finite(&v.qd))
    };
    let all = Reads::Everything;
    vec![
        case(
            "virtual-osc",
            VirtualOsc { config: vosc },
            all,
            Expect::Safe(torque_safe),
            virt_osc,
        ),
        case(
            "virtual-rrc",
            VirtualRrc { config: vrrc },
            all,
            Expect::Safe(SafeOutput::Zero),
            virt_rrc,
        ),
        case(
            "virtual-rrc (diagonal W)",
            VirtualRrc { config: vrrc_diag },
            all,
            Expect::Safe(SafeOutput::Zero),
            virt_rrc,
        ),
        case(
            "plain-osc",
            PlainOsc { config: posc },
            all,
            Expect::Safe(torque_safe),
            no_inspect,
        ),
        case(
            "dls",
            Dls { config: dls },
            all,
            Expect::Safe(SafeOutput::Zero),
            no_inspect,
        ),
        case(
            "pseudo-inverse",
            Dls { config: pinv },
            all,
            Expect::Safe(SafeOutput::Zero),
            no_inspect,
        ),
        case(
            "dls-adaptive",
            Dls { config: adls },
            all,
            Expect::Safe(SafeOutput::Zero),
            no_inspect,
        ),
        case(
            "sdr",
            SingularDirectionRemoval { config: sdr },
            all,
            Expect::Safe(SafeOutput::Zero),
            no_inspect,
        ),
        case(
            "gravity-compensation",
            GravityCompensation::new(&robot),
            Reads::PositionsOnly,
            Expect::Safe(SafeOutput::Zero),
            no_inspect,
        ),
        case(
            "virtual-rrc + velocity loop",
            VelocityToTorque {
                outer: VirtualRrc { config: vrrc },
                inner,
            },
            all,
            Expect::Wrapper,
            |ws| {
                let v = &ws.outer.virtual_state;
                (
                    Some(ws.last_rate),
                    linalg::all_finite(&v.q) && linalg::all_finite(&v.qd),
                )
            },
        ),
        case(
            "dls + velocity loop",
            VelocityToTorque {
                outer: Dls { config: dls },
                inner,
            },
            all,
            Expect::Wrapper,
            |ws| (Some(ws.last_rate), true),
        ),
    ]
}

// ---- strategies ----------------------------------------------------------------------------

/// Hostile scalars: non-finite, huge, tiny, and arbitrary bit patterns.
fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::sample::select(vec![
            NAN,
            INF,
            -INF,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            1e6,
            -1e6,
            1e3,
            -1e3,
            5e-324,
            -0.0,
        ]),
        any::<f64>(),
    ]
}

/// Mostly plausible scalars with an occasional hostile one.
fn sometimes_hostile(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![8 => lo..hi, 1 => hostile()]
}

/// The PUMA's singular configurations (wrist, elbow, straight up) and generic ones.
fn configuration() -> impl Strategy<Value = [f64; 6]> {
    let q3e = vjoint_test_support::puma::elbow_q3();
    prop_oneof![
        proptest::array::uniform6(-3.0f64..3.0),
        (proptest::array::uniform6(-3.0f64..3.0), -1e-6f64..1e-6).prop_map(|(mut q, e)| {
            q[4] = e;
            q
        }),
        (proptest::array::uniform6(-3.0f64..3.0), -1e-6f64..1e-6).prop_map(move |(mut q, e)| {
            q[2] = q3e + e;
            q
        }),
        proptest::array::uniform6(-1e-3f64..1e-3).prop_map(move |mut q| {
            q[1] += -std::f64::consts::FRAC_PI_2;
            q[2] += q3e + std::f64::consts::FRAC_PI_2;
            q[4] += 0.0;
            q
        }),
    ]
}

/// Finite but hostile: q far outside the limits, huge velocities and wrenches.
fn extreme_state() -> impl Strategy<Value = ArmState<6>> {
    let big = prop_oneof![
        -1e300f64..1e300,
        -1e6f64..1e6,
        proptest::sample::select(vec![1e300, -1e300, f64::MAX, f64::MIN, 1e20, 0.0])
    ];
    (
        proptest::array::uniform6(big.clone()),
        proptest::array::uniform6(big.clone()),
        proptest::array::uniform6(big),
    )
        .prop_map(|(q, qd, wrench)| ArmState { q, qd, wrench })
}

/// Plausible states near singular configurations, an entry sometimes hostile.
fn sprinkled_state() -> impl Strategy<Value = ArmState<6>> {
    (
        configuration(),
        proptest::array::uniform6(sometimes_hostile(-0.1, 0.1)),
        proptest::array::uniform6(sometimes_hostile(-3.0, 3.0)),
        proptest::array::uniform6(sometimes_hostile(-10.0, 10.0)),
    )
        .prop_map(|(q, dq, qd, wrench)| {
            let mut q = q;
            for (x, d) in q.iter_mut().zip(dq) {
                *x += d;
            }
            ArmState { q, qd, wrench }
        })
}

/// A target near the pose at `q_t`, each field sometimes hostile.
fn target() -> impl Strategy<Value = TaskTarget> {
    (
        configuration(),
        proptest::array::uniform3(sometimes_hostile(-0.05, 0.05)),
        proptest::array::uniform3(sometimes_hostile(-0.1, 0.1)),
        proptest::array::uniform6(sometimes_hostile(-1.0, 1.0)),
        proptest::array::uniform6(sometimes_hostile(-5.0, 5.0)),
        proptest::array::uniform6(sometimes_hostile(-20.0, 20.0)),
        proptest::option::weighted(0.1, (0usize..9, hostile())),
    )
        .prop_map(|(qt, dp, dr, v, a, w, rot_entry)| {
            let mut t = TaskTarget::hold(&Puma560.pose(&qt));
            for (p, d) in t.position.iter_mut().zip(dp) {
                *p += d;
            }
            t.rotation = linalg::mat3_mul(&linalg::rotation_from_vector(dr), &t.rotation);
            if let Some((k, x)) = rot_entry {
                t.rotation[k / 3][k % 3] = x;
            }
            t.velocity = v;
            t.acceleration = a;
            t.wrench = w;
            t
        })
}

fn check_all(steps: &[(ArmState<6>, TaskTarget)], safe_zero: bool) -> Result<(), TestCaseError> {
    for c in controllers(safe_zero) {
        for (k, ((out, rate, virtual_finite), (s, t))) in
            (c.run)(steps).iter().zip(steps.iter()).enumerate()
        {
            let r = verify(out, s, t, c.reads, c.expect, rate.as_ref());
            prop_assert!(
                r.is_ok(),
                "{}: step {k}: {}\nstate {s:?}\ntarget {t:?}",
                c.name,
                r.unwrap_err()
            );
            prop_assert!(
                *virtual_finite,
                "{}: step {k}: the virtual state is not finite",
                c.name
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(vjoint_test_support::property_seed()), ..ProptestConfig::default() })]

    /// Plausible states near singularities with hostile entries sprinkled in.
    #[test]
    fn sprinkled_hostile_entries(s in sprinkled_state(), t in target(), zero in any::<bool>()) {
        check_all(&[(s, t)], zero)?;
    }

    /// Finite but extreme: far outside the joint limits, velocities up to 1e300.
    #[test]
    fn extreme_finite_states(s in extreme_state(), t in target(), zero in any::<bool>()) {
        check_all(&[(s, t)], zero)?;
    }

    /// Every entry arbitrary (mostly non-finite somewhere).
    #[test]
    fn arbitrary_entries(
        q in proptest::array::uniform6(hostile()),
        qd in proptest::array::uniform6(hostile()),
        t in target(),
        zero in any::<bool>(),
    ) {
        check_all(&[(ArmState { q, qd, wrench: [0.0; 6] }, t)], zero)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES / 4, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(vjoint_test_support::property_seed()), ..ProptestConfig::default() })]

    /// Sequences on one workspace: hostile steps between plausible ones must not poison the
    /// virtual state or later steps.
    #[test]
    fn sequences_keep_the_workspace_sane(
        steps in proptest::collection::vec(
            (prop_oneof![6 => sprinkled_state(), 1 => extreme_state()], target()),
            40,
        ),
        zero in any::<bool>(),
    ) {
        check_all(&steps, zero)?;
    }
}

/// After a burst of hostile input, a clean state gives a clean (unfaulted) step again.
#[test]
fn recovers_after_hostile_input() {
    let robot = Puma560;
    let q = [0.3, -0.6, 0.5, 0.4, 0.9, 0.2];
    let clean = ArmState::at_rest(q);
    let target = TaskTarget::hold(&robot.pose(&q));
    let vosc = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let mut ws = vosc.workspace();
    let mut bad = clean;
    for x in [NAN, INF, 1e300, -1e300, f64::MAX] {
        bad.qd[3] = x;
        let out = vosc.step(&robot, &mut ws, &bad, &target);
        assert!(out.fault.is_some(), "qd4 = {x}: faulted");
        assert_eq!(
            out.command,
            gravity_real(&q),
            "qd4 = {x}: gravity compensation"
        );
    }
    let out = vosc.step(&robot, &mut ws, &clean, &target);
    assert_eq!(out.fault, None);
    assert!(ws.virtual_state.max_abs_q() < 1e-6);
    // The plain kernels (D = N) behave the same.
    let plain = Puma560Plain;
    let posc = PlainOsc {
        config: PlainOscConfig::new(&plain, 400.0, 40.0),
    };
    let mut pws = Controller::<6, 6, 6>::workspace(&posc);
    bad.qd[3] = NAN;
    let out = posc.step(&plain, &mut pws, &bad, &target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_eq!(posc.step(&plain, &mut pws, &clean, &target).fault, None);
}

//! Generated kernels against the faer reference (and, with `--features peers`, against the Rust
//! peers `k` and `dynibo`) on the PUMA 560: plain (6 joints) and with the paper's virtual layout
//! (10 joints); plus the full control step of every runtime controller on both backends (the
//! OSC steps three ways: `generated_step`, the robot's generated step function; `generated`,
//! the runtime's algebra on the generated kernels; `reference`).
//!
//! ```sh
//! cargo bench --bench kernels                    # generated vs reference
//! cargo bench --bench kernels --features peers   # and k, dynibo
//! VJOINT_BASELINE=1 cargo bench --bench kernels  # the generated code's baseline (SSE2) build
//! ```
//!
//! Every benchmark walks through 1024 seeded random configurations (one per iteration, so the
//! compiler cannot fold a fixed `q`), with `black_box` on inputs and outputs. Before timing,
//! each implementation is checked against the reference on those configurations. At the end a
//! table of medians and ratios (reference / generated, peer / generated) is printed and written
//! to `target/criterion/vjoint-summary.md`.

// Inputs are indexed by configuration across several parallel tables, on purpose.
#![allow(clippy::needless_range_loop)]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use criterion::Criterion;
use vjoint_generated::{panda, panda_plain, puma560, puma560_plain, ur5e, ur5e_plain};
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_runtime::{
    ArmState, Controller, Damping, Dls, DlsConfig, GravityCompensation, JointVelocityLoop,
    PlainOsc, PlainOscConfig, Robot, SdrConfig, SingularDirectionRemoval, TaskTarget,
    VelocityToTorque, VirtualOsc, VirtualOscConfig, VirtualRrc, VirtualRrcConfig,
};
use vjoint_sim::ReferenceRobot;
use vjoint_test_support::Rng;
use vjoint_test_support::robots::KernelsOnly;

#[path = "pinocchio/draws.rs"]
mod draws;

/// Configurations per benchmark (a power of two: the index wraps with a mask).
const NCFG: usize = draws::NCFG;

fn arr<const K: usize>(v: &[f64]) -> [f64; K] {
    v.try_into().expect("one entry per joint")
}

fn load(name: &str) -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/robots")
        .join(format!("{name}.toml"));
    vjoint_model::load(p).expect("shipped spec").model
}

/// The seeded inputs of one robot: real `q`, augmented `qd` (virtual rates non-zero), the same
/// as augmented vectors for the reference, and per configuration a target near its pose.
struct Inputs<const N: usize, const D: usize> {
    q: Vec<[f64; N]>,
    qd_real: Vec<[f64; N]>,
    qd: Vec<[f64; D]>,
    qa: Vec<Vec<f64>>,
    qda: Vec<Vec<f64>>,
    targets: Vec<TaskTarget>,
}

impl<const N: usize, const D: usize> Inputs<N, D> {
    fn new<R: Robot<N, D, M>, const M: usize>(robot: &R, model: &Model, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let info = robot.info();
        let mut me = Inputs {
            q: Vec::new(),
            qd_real: Vec::new(),
            qd: Vec::new(),
            qa: Vec::new(),
            qda: Vec::new(),
            targets: Vec::new(),
        };
        for _ in 0..NCFG {
            // The draws the Pinocchio export repeats (benches/pinocchio/draws.rs).
            let d = draws::draw(&mut rng, &info.is_virtual, &info.real_index);
            let (q, qd_real, qd) = (arr::<N>(&d.q), arr::<N>(&d.qd_real), arr::<D>(&d.qd));
            // Target: the pose a little way off (a tracking error of a few cm / degrees).
            let q_near = arr::<N>(&d.q_near);
            me.targets.push(TaskTarget::hold(&robot.pose(&q_near)));
            me.qa.push(model.augment(&q, 0.0));
            me.qda.push(qd.to_vec());
            me.q.push(q);
            me.qd_real.push(qd_real);
            me.qd.push(qd);
        }
        me
    }
}

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

fn rows(m: &faer::Mat<f64>) -> Vec<f64> {
    reference::to_rows(m).concat()
}

/// Largest `|got - want|` relative to the largest `|want|` (floor 1).
fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs() / scale)
        .fold(0.0, f64::max)
}

/// The generated kernels agree with the faer functions on every configuration (every kernel
/// but Lambda, where it is defined), before anything is timed.
fn check_agreement<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    label: &str,
    robot: &R,
    model: &Model,
    inp: &Inputs<N, D>,
    tau: &[[f64; D]],
) {
    let mut worst = 0.0f64;
    for i in 0..NCFG {
        let (q, qa, qd, qda) = (&inp.q[i], &inp.qa[i], &inp.qd[i], &inp.qda[i]);
        worst = worst.max(rel_err(
            &flat(&robot.pose(q)),
            &rows(&reference::pose(model, qa)),
        ));
        worst = worst.max(rel_err(
            &flat(&robot.jacobian(q)),
            &rows(&reference::task_jacobian(model, qa)),
        ));
        worst = worst.max(rel_err(
            &flat(&robot.mass_matrix(q)),
            &rows(&reference::mass_matrix(model, qa)),
        ));
        worst = worst.max(rel_err(
            &robot.gravity(q),
            &reference::gravity_torques(model, qa),
        ));
        worst = worst.max(rel_err(
            &robot.bias(q, qd),
            &reference::bias_torques(model, qa, qda),
        ));
        worst = worst.max(rel_err(
            &robot.jdot_qdot(q, qd),
            &reference::jdot_qdot(model, qa, qda),
        ));
        worst = worst.max(rel_err(
            &flat(&robot.mass_matrix_inverse(q).expect("M is SPD")),
            &rows(&reference_mass_inverse(model, qa)),
        ));
        worst = worst.max(rel_err(
            &robot.forward_dynamics(q, qd, &tau[i]).expect("M is SPD"),
            &reference_forward_dynamics(model, qa, qda, &tau[i]),
        ));
    }
    assert!(
        worst < 1e-9,
        "{label}: generated and reference disagree ({worst:e})"
    );
    eprintln!("{label}: generated == reference on {NCFG} configurations (worst {worst:.1e})");
}

/// The generated kernels through the `Robot` trait against the faer functions.
fn kernels<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    c: &mut Criterion,
    label: &str,
    robot: &R,
    model: &Model,
    inp: &Inputs<N, D>,
) {
    // Torques for the forward dynamics.
    let tau: Vec<[f64; D]> = draws::vectors(draws::SEED_TAU, NCFG, D, 20.0)
        .iter()
        .map(|t| arr(t))
        .collect();
    check_agreement(label, robot, model, inp, &tau);

    macro_rules! pair {
        ($kernel:literal, |$i:ident| $gen:expr, $refr:expr) => {{
            let mut g = c.benchmark_group(format!("{label}/{}", $kernel));
            g.bench_function("generated", |b| {
                let mut $i = 0usize;
                b.iter(|| {
                    $i = ($i + 1) & (NCFG - 1);
                    black_box($gen)
                })
            });
            g.bench_function("reference", |b| {
                let mut $i = 0usize;
                b.iter(|| {
                    $i = ($i + 1) & (NCFG - 1);
                    black_box($refr)
                })
            });
            g.finish();
        }};
    }
    pair!(
        "pose",
        |i| robot.pose(black_box(&inp.q[i])),
        reference::pose(model, black_box(&inp.qa[i]))
    );
    pair!(
        "jacobian",
        |i| robot.jacobian(black_box(&inp.q[i])),
        reference::task_jacobian(model, black_box(&inp.qa[i]))
    );
    pair!(
        "mass_matrix",
        |i| robot.mass_matrix(black_box(&inp.q[i])),
        reference::mass_matrix(model, black_box(&inp.qa[i]))
    );
    pair!(
        "gravity",
        |i| robot.gravity(black_box(&inp.q[i])),
        reference::gravity_torques(model, black_box(&inp.qa[i]))
    );
    pair!(
        "bias",
        |i| robot.bias(black_box(&inp.q[i]), black_box(&inp.qd[i])),
        reference::bias_torques(model, black_box(&inp.qa[i]), black_box(&inp.qda[i]))
    );
    pair!(
        "jdot_qdot",
        |i| robot.jdot_qdot(black_box(&inp.q[i]), black_box(&inp.qd[i])),
        reference::jdot_qdot(model, black_box(&inp.qa[i]), black_box(&inp.qda[i]))
    );
    pair!(
        "operational_space_inertia",
        |i| robot.operational_space_inertia(black_box(&inp.q[i])),
        reference::lambda(model, black_box(&inp.qa[i]))
    );
    if label != "puma560_plain" {
        let qdd: Vec<[f64; D]> = draws::vectors(draws::SEED_QDD, NCFG, D, 2.0)
            .iter()
            .map(|t| arr(t))
            .collect();
        // The one Newton-Euler pass with qdd (the generated kernel).
        let id = |q: &[f64; N], qd: &[f64; D], qdd: &[f64; D]| robot.inverse_dynamics(q, qd, qdd);
        let mut worst = 0.0f64;
        for i in 0..NCFG {
            let want = reference::inverse_dynamics(model, &inp.qa[i], &inp.qda[i], &qdd[i]);
            worst = worst.max(rel_err(&id(&inp.q[i], &inp.qd[i], &qdd[i]), &want));
        }
        assert!(
            worst < 1e-9,
            "{label}: inverse dynamics disagree ({worst:e})"
        );
        pair!(
            "inverse_dynamics",
            |i| id(
                black_box(&inp.q[i]),
                black_box(&inp.qd[i]),
                black_box(&qdd[i])
            ),
            reference::inverse_dynamics(
                model,
                black_box(&inp.qa[i]),
                black_box(&inp.qda[i]),
                black_box(&qdd[i])
            )
        );
    }
    pair!(
        "mass_matrix_inverse",
        |i| robot.mass_matrix_inverse(black_box(&inp.q[i])),
        reference_mass_inverse(model, black_box(&inp.qa[i]))
    );
    pair!(
        "forward_dynamics",
        |i| robot.forward_dynamics(
            black_box(&inp.q[i]),
            black_box(&inp.qd[i]),
            black_box(&tau[i])
        ),
        reference_forward_dynamics(
            model,
            black_box(&inp.qa[i]),
            black_box(&inp.qda[i]),
            black_box(&tau[i])
        )
    );
}

/// The reference `M^-1`: faer's CRBA inverted by a checked faer Cholesky.
fn reference_mass_inverse(model: &Model, qa: &[f64]) -> faer::Mat<f64> {
    reference::spd_inverse(&reference::mass_matrix(model, qa)).expect("M is SPD")
}

/// The reference forward dynamics: faer's RNEA at `qdd = 0` for `b + g`, then a faer
/// Cholesky solve with its CRBA.
fn reference_forward_dynamics(model: &Model, qa: &[f64], qda: &[f64], tau: &[f64]) -> Vec<f64> {
    let h = reference::inverse_dynamics(model, qa, qda, &vec![0.0; qda.len()]);
    let rhs: Vec<f64> = tau.iter().zip(&h).map(|(t, h)| t - h).collect();
    let m = reference::mass_matrix(model, qa);
    let llt = m.llt(faer::Side::Lower).expect("M is SPD");
    reference::to_vec(&faer::linalg::solvers::Solve::solve(
        &llt,
        reference::column(&rhs),
    ))
}

/// One controller's `step` on the generated robot and on the reference robot (`step`: the
/// robot has a generated step for this controller, benched as `generated_step`, while
/// `generated` hides it).
fn controller<C, R, const N: usize, const D: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    ctrl: &C,
    robot: &R,
    refr: &ReferenceRobot<N, D, M>,
    inp: &Inputs<N, D>,
    step: bool,
) where
    C: Controller<N, D, M>,
    R: Robot<N, D, M>,
{
    let states: Vec<ArmState<N>> = (0..NCFG)
        .map(|i| ArmState {
            q: inp.q[i],
            qd: inp.qd_real[i],
            wrench: [0.0; 6],
        })
        .collect();
    // Agreement of the two backends on the first step from a fresh workspace.
    let mut worst = 0.0f64;
    let mut faults = 0;
    for i in 0..64 {
        let (mut w1, mut w2) = (ctrl.workspace(), ctrl.workspace());
        let a = ctrl.step(robot, &mut w1, &states[i], &inp.targets[i]);
        let b = ctrl.step(refr, &mut w2, &states[i], &inp.targets[i]);
        faults += usize::from(a.fault.is_some());
        worst = worst.max(rel_err(&a.raw, &b.raw));
    }
    eprintln!("{name}: generated vs reference step, worst {worst:.1e}, {faults}/64 faulted");
    let mut g = c.benchmark_group(name.to_string());
    let kernels_only = KernelsOnly(robot);
    if step {
        let mut worst = 0.0f64;
        for i in 0..64 {
            let (mut w1, mut w2) = (ctrl.workspace(), ctrl.workspace());
            let a = ctrl.step(robot, &mut w1, &states[i], &inp.targets[i]);
            let b = ctrl.step(&kernels_only, &mut w2, &states[i], &inp.targets[i]);
            worst = worst.max(rel_err(&a.raw, &b.raw));
        }
        eprintln!("{name}: generated step vs the runtime's algebra, worst {worst:.1e}");
        g.bench_function("generated_step", |b| {
            let mut ws = ctrl.workspace();
            let mut i = 0usize;
            b.iter(|| {
                i = (i + 1) & (NCFG - 1);
                black_box(ctrl.step(
                    robot,
                    &mut ws,
                    black_box(&states[i]),
                    black_box(&inp.targets[i]),
                ))
            })
        });
    }
    g.bench_function("generated", |b| {
        let mut ws = ctrl.workspace();
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(ctrl.step(
                &kernels_only,
                &mut ws,
                black_box(&states[i]),
                black_box(&inp.targets[i]),
            ))
        })
    });
    g.bench_function("reference", |b| {
        let mut ws = ctrl.workspace();
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(ctrl.step(
                refr,
                &mut ws,
                black_box(&states[i]),
                black_box(&inp.targets[i]),
            ))
        })
    });
    g.finish();
}

const DT: f64 = 1e-3;

/// The OSC step of one of the other arms: `PlainOsc` on a plain arm, `VirtualOsc` on an arm
/// with virtual joints (generated step, runtime algebra on the generated kernels, reference).
fn osc_step<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    c: &mut Criterion,
    label: &str,
    robot: &R,
    model: &Model,
    inp: &Inputs<N, D>,
) {
    let refr = ReferenceRobot::<N, D, M>::new(model).expect("dimensions");
    if robot.info().is_virtual.iter().any(|&v| v) {
        let osc = VirtualOsc {
            config: VirtualOscConfig::new(robot, 100.0, 20.0, DT),
        };
        controller(
            c,
            &format!("{label}/step_virtual_osc"),
            &osc,
            robot,
            &refr,
            inp,
            true,
        );
    } else {
        let osc = PlainOsc {
            config: PlainOscConfig::new(robot, 100.0, 20.0),
        };
        controller(
            c,
            &format!("{label}/step_plain_osc"),
            &osc,
            robot,
            &refr,
            inp,
            true,
        );
    }
}

/// The batch kernels of one robot module over all `NCFG` configurations per iteration
/// (`lanes`: `<kernel>_batch`, `LANES` states at a time; `one_state`: the one-state kernel in a
/// loop over the same states), after checking them equal bit for bit. Per state: the median
/// divided by `NCFG`.
macro_rules! batches {
    ($c:expr, $label:expr, $m:ident, $inp:expr) => {{
        use $m::{DOF, TASK_DIM};
        let inp = $inp;
        let tau: Vec<[f64; DOF]> = draws::vectors(draws::SEED_TAU, NCFG, DOF, 20.0)
            .iter()
            .map(|t| arr(t))
            .collect();
        let mut mass = vec![[[0.0; DOF]; DOF]; NCFG];
        let mut fd = vec![Ok([0.0; DOF]); NCFG];
        let mut lambda = vec![Ok([[0.0; TASK_DIM]; TASK_DIM]); NCFG];
        $m::mass_matrix_batch(&inp.q, &mut mass);
        $m::forward_dynamics_batch(&inp.q, &inp.qd, &tau, &mut fd);
        $m::operational_space_inertia_batch(&inp.q, &mut lambda);
        for i in 0..NCFG {
            assert!(mass[i] == $m::mass_matrix(&inp.q[i]), "{}: batch M", $label);
            assert!(fd[i] == $m::forward_dynamics(&inp.q[i], &inp.qd[i], &tau[i]));
            assert!(lambda[i] == $m::operational_space_inertia(&inp.q[i]));
        }
        let mut g = $c.benchmark_group(format!("{}/batch_mass_matrix", $label));
        g.throughput(criterion::Throughput::Elements(NCFG as u64));
        g.bench_function("lanes", |b| {
            b.iter(|| $m::mass_matrix_batch(black_box(&inp.q), black_box(&mut mass)))
        });
        g.bench_function("one_state", |b| {
            b.iter(|| {
                for (o, q) in mass.iter_mut().zip(black_box(&inp.q)) {
                    *o = $m::mass_matrix(q);
                }
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{}/batch_forward_dynamics", $label));
        g.throughput(criterion::Throughput::Elements(NCFG as u64));
        g.bench_function("lanes", |b| {
            b.iter(|| {
                $m::forward_dynamics_batch(
                    black_box(&inp.q),
                    black_box(&inp.qd),
                    black_box(&tau),
                    black_box(&mut fd),
                )
            })
        });
        g.bench_function("one_state", |b| {
            b.iter(|| {
                for (i, o) in fd.iter_mut().enumerate() {
                    *o = $m::forward_dynamics(
                        black_box(&inp.q[i]),
                        black_box(&inp.qd[i]),
                        black_box(&tau[i]),
                    );
                }
            })
        });
        g.finish();
        let mut g = $c.benchmark_group(format!("{}/batch_operational_space_inertia", $label));
        g.throughput(criterion::Throughput::Elements(NCFG as u64));
        g.bench_function("lanes", |b| {
            b.iter(|| {
                $m::operational_space_inertia_batch(black_box(&inp.q), black_box(&mut lambda))
            })
        });
        g.bench_function("one_state", |b| {
            b.iter(|| {
                for (o, q) in lambda.iter_mut().zip(black_box(&inp.q)) {
                    *o = $m::operational_space_inertia(q);
                }
            })
        });
        g.finish();
    }};
}

fn controllers_augmented(c: &mut Criterion, model: &Model, inp: &Inputs<6, 10>) {
    let robot = puma560::Puma560;
    let refr = ReferenceRobot::<6, 10, 6>::new(model).expect("dimensions");
    let p = "puma560";
    let osc = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 100.0, 20.0, DT),
    };
    controller(
        c,
        &format!("{p}/step_virtual_osc"),
        &osc,
        &robot,
        &refr,
        inp,
        true,
    );
    let rrc = VirtualRrc {
        config: VirtualRrcConfig::new(&robot, 10.0, DT),
    };
    controller(
        c,
        &format!("{p}/step_virtual_rrc"),
        &rrc,
        &robot,
        &refr,
        inp,
        false,
    );
    let vt = VelocityToTorque {
        outer: rrc,
        inner: JointVelocityLoop::new(&robot, 50.0, DT),
    };
    controller(
        c,
        &format!("{p}/step_virtual_rrc_velocity_loop"),
        &vt,
        &robot,
        &refr,
        inp,
        false,
    );
    let grav = GravityCompensation::new(&robot);
    controller(
        c,
        &format!("{p}/step_gravity_compensation"),
        &grav,
        &robot,
        &refr,
        inp,
        false,
    );
}

fn controllers_plain(c: &mut Criterion, model: &Model, inp: &Inputs<6, 6>) {
    let robot = puma560_plain::Puma560Plain;
    let refr = ReferenceRobot::<6, 6, 6>::new(model).expect("dimensions");
    let p = "puma560_plain";
    let osc = PlainOsc {
        config: PlainOscConfig::new(&robot, 100.0, 20.0),
    };
    controller(
        c,
        &format!("{p}/step_plain_osc"),
        &osc,
        &robot,
        &refr,
        inp,
        true,
    );
    let dls = Dls {
        config: DlsConfig::new(
            &robot,
            10.0,
            Damping::Adaptive {
                lambda_max: 0.1,
                epsilon: 0.05,
            },
        ),
    };
    controller(c, &format!("{p}/step_dls"), &dls, &robot, &refr, inp, false);
    let sdr = SingularDirectionRemoval {
        config: SdrConfig::new(&robot, 10.0, 0.05),
    };
    controller(c, &format!("{p}/step_sdr"), &sdr, &robot, &refr, inp, false);
    let grav = GravityCompensation::new(&robot);
    controller(
        c,
        &format!("{p}/step_gravity_compensation"),
        &grav,
        &robot,
        &refr,
        inp,
        false,
    );
}

/// `tau = M qdd + b + g`: the generated one-pass kernel (`generated`) and the three kernels
/// composed (`generated_three_kernels`), against the reference RNEA (and dynibo's RNEA with
/// the peers). Plain PUMA only.
fn inverse_dynamics(c: &mut Criterion, model: &Model, inp: &Inputs<6, 6>) -> Vec<[f64; 6]> {
    let qdd: Vec<[f64; 6]> = draws::vectors(draws::SEED_QDD, NCFG, 6, 2.0)
        .iter()
        .map(|t| arr(t))
        .collect();
    let generated = |q: &[f64; 6], qd: &[f64; 6], qdd: &[f64; 6]| {
        let m = puma560_plain::mass_matrix(q);
        let b = puma560_plain::bias(q, qd);
        let g = puma560_plain::gravity(q);
        let mut tau = [0.0; 6];
        for r in 0..6 {
            let mut s = b[r] + g[r];
            for k in 0..6 {
                s += m[r][k] * qdd[k];
            }
            tau[r] = s;
        }
        tau
    };
    let mut worst = 0.0f64;
    for i in 0..NCFG {
        let want = reference::inverse_dynamics(model, &inp.qa[i], &inp.qda[i], &qdd[i]);
        worst = worst.max(rel_err(&generated(&inp.q[i], &inp.qd[i], &qdd[i]), &want));
        worst = worst.max(rel_err(
            &puma560_plain::inverse_dynamics(&inp.q[i], &inp.qd[i], &qdd[i]),
            &want,
        ));
    }
    assert!(worst < 1e-9, "inverse dynamics disagree ({worst:e})");
    let mut g = c.benchmark_group("puma560_plain/inverse_dynamics");
    g.bench_function("generated", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(puma560_plain::inverse_dynamics(
                black_box(&inp.q[i]),
                black_box(&inp.qd[i]),
                black_box(&qdd[i]),
            ))
        })
    });
    g.bench_function("generated_three_kernels", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(generated(
                black_box(&inp.q[i]),
                black_box(&inp.qd[i]),
                black_box(&qdd[i]),
            ))
        })
    });
    g.bench_function("reference", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(reference::inverse_dynamics(
                model,
                black_box(&inp.qa[i]),
                black_box(&inp.qda[i]),
                black_box(&qdd[i]),
            ))
        })
    });
    g.finish();
    qdd
}

/// What the transcendental calls alone cost: the generated kernels call `libm::sin` and
/// `libm::cos` once per joint angle they read (and once for `q2 + q3`), so six sin/cos pairs
/// are a floor under pose, Jacobian and M; `f64::sin_cos` (the platform's libm) for comparison.
fn trig_floor(c: &mut Criterion, inp: &Inputs<6, 6>) {
    let mut g = c.benchmark_group("floor/six_sin_cos_pairs");
    g.bench_function("libm", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            let q = black_box(&inp.q[i]);
            let sc: [(f64, f64); 6] = std::array::from_fn(|k| (libm::sin(q[k]), libm::cos(q[k])));
            black_box(sc)
        })
    });
    g.bench_function("libm_sincos", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            let q = black_box(&inp.q[i]);
            let sc: [(f64, f64); 6] = std::array::from_fn(|k| libm::sincos(q[k]));
            black_box(sc)
        })
    });
    g.bench_function("std_sin_cos", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            let q = black_box(&inp.q[i]);
            let sc: [(f64, f64); 6] = std::array::from_fn(|k| q[k].sin_cos());
            black_box(sc)
        })
    });
    g.finish();
}

/// Where the virtual-joint OSC step's time goes: the six kernel calls it makes (generated), and
/// the dense algebra it then does on their results (`M = L D L^T`, `M^-1 J^T`,
/// `J M^-1 J^T = L D L^T`, its inverse Lambda, `Jbar`: what the runtime's
/// `dynamically_consistent` does, rebuilt here from the public `linalg`).
fn osc_parts(c: &mut Criterion, inp: &Inputs<6, 10>) {
    use vjoint_runtime::linalg::{self, Ldlt};
    let js: Vec<_> = inp.q.iter().map(puma560::jacobian).collect();
    let ms: Vec<_> = inp.q.iter().map(puma560::mass_matrix).collect();
    let mut g = c.benchmark_group("puma560/step_virtual_osc_parts");
    g.bench_function("kernels_J_M_g_b_jdq_pose", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            let (q, qd) = (black_box(&inp.q[i]), black_box(&inp.qd[i]));
            black_box((
                puma560::jacobian(q),
                puma560::mass_matrix(q),
                puma560::gravity(q),
                puma560::bias(q, qd),
                puma560::jdot_qdot(q, qd),
                puma560::pose(q),
            ))
        })
    });
    g.bench_function("linalg_ldlt_lambda_jbar", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            let (j, m) = (black_box(&js[i]), black_box(&ms[i]));
            let fm = Ldlt::factor(m, 1e-10).ok()?;
            let minv_jt = fm.solve_transposed(j);
            let a = linalg::mat_mul(j, &minv_jt);
            let fa = Ldlt::factor(&a, 1e-10).ok()?;
            let lambda = fa.inverse();
            let jbar = linalg::mat_mul(&minv_jt, &lambda);
            black_box(Some((lambda, jbar)))
        })
    });
    g.bench_function("generated_lambda_kernel", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & (NCFG - 1);
            black_box(puma560::operational_space_inertia(black_box(&inp.q[i])))
        })
    });
    g.finish();
}

#[cfg(feature = "peers")]
mod peers;

// ---------------------------------------------------------------------------------------------
// Summary: medians from criterion's JSON estimates, ratios against "generated".

fn criterion_dir() -> PathBuf {
    if let Some(h) = std::env::var_os("CRITERION_HOME") {
        return PathBuf::from(h);
    }
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(t).join("criterion");
    }
    // target/release/deps/kernels-HASH
    let exe = std::env::current_exe().expect("exe path");
    exe.ancestors()
        .nth(3)
        .map(|t| t.join("criterion"))
        .unwrap_or_else(|| PathBuf::from("target/criterion"))
}

fn read_json(p: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
}

fn summary(since: SystemTime) {
    let dir = criterion_dir();
    // group -> function -> median ns
    let mut table: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    // group -> function -> fastest sample (mean time per iteration of the least disturbed of
    // the samples): on a machine shared with other work this is the steadier figure.
    let mut best: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    let Ok(groups) = std::fs::read_dir(&dir) else {
        return;
    };
    for g in groups.flatten() {
        let Ok(funcs) = std::fs::read_dir(g.path()) else {
            continue;
        };
        for f in funcs.flatten() {
            let new = f.path().join("new");
            let est = new.join("estimates.json");
            let fresh = std::fs::metadata(&est)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= since);
            if !fresh {
                continue;
            }
            let (Some(bm), Some(es)) = (read_json(&new.join("benchmark.json")), read_json(&est))
            else {
                continue;
            };
            let (Some(group), Some(func), Some(median)) = (
                bm["group_id"].as_str(),
                bm["function_id"].as_str(),
                es["median"]["point_estimate"].as_f64(),
            ) else {
                continue;
            };
            table
                .entry(group.to_string())
                .or_default()
                .insert(func.to_string(), median);
            if let Some(sm) = read_json(&new.join("sample.json")) {
                let (Some(iters), Some(times)) = (sm["iters"].as_array(), sm["times"].as_array())
                else {
                    continue;
                };
                let fastest = iters
                    .iter()
                    .zip(times)
                    .filter_map(|(n, t)| Some(t.as_f64()? / n.as_f64()?))
                    .fold(f64::INFINITY, f64::min);
                best.entry(group.to_string())
                    .or_default()
                    .insert(func.to_string(), fastest);
            }
        }
    }
    if table.is_empty() {
        return;
    }
    let fmt = |ns: f64| {
        if ns >= 1e5 {
            format!("{:.1} us", ns / 1e3)
        } else if ns >= 100.0 {
            format!("{ns:.0} ns")
        } else {
            format!("{ns:.1} ns")
        }
    };
    let mut out = String::from(
        "Medians (fastest sample in brackets); ratios of medians.\n\n\
         | benchmark | generated | reference (faer) | ref / gen | k | k / gen | dynibo | dynibo / gen |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mut others = String::new();
    let with_best =
        |group: &str, name: &str, v: f64| match best.get(group).and_then(|b| b.get(name)) {
            Some(&m) => format!("{} ({})", fmt(v), fmt(m)),
            None => fmt(v),
        };
    for (group, f) in &table {
        if !f.contains_key("generated") {
            let cells: Vec<String> = f
                .iter()
                .map(|(k, v)| format!("{k} {}", with_best(group, k, *v)))
                .collect();
            others.push_str(&format!("- {group}: {}\n", cells.join(", ")));
            continue;
        }
        let gen_ns = f.get("generated").copied();
        let cell = |name: &str| match (f.get(name), gen_ns) {
            (Some(&v), Some(g)) => (with_best(group, name, v), format!("{:.1}x", v / g)),
            (Some(&v), None) => (with_best(group, name, v), String::new()),
            _ => (String::new(), String::new()),
        };
        let (r, rr) = cell("reference");
        let (k, kr) = cell("k");
        let (d, dr) = cell("dynibo");
        out.push_str(&format!(
            "| {group} | {} | {r} | {rr} | {k} | {kr} | {d} | {dr} |\n",
            gen_ns
                .map(|g| with_best(group, "generated", g))
                .unwrap_or_default()
        ));
    }
    out.push('\n');
    out.push_str(&others);
    println!("\n{out}");
    let path = dir.join("vjoint-summary.md");
    if std::fs::write(&path, &out).is_ok() {
        println!("(written to {})", path.display());
    }
}

fn main() {
    let since = SystemTime::now() - Duration::from_secs(1);
    // `VJOINT_BASELINE=1`: the generated code's baseline build (SSE2) instead of the AVX2 one
    // it picks on this CPU (`vjoint_kernel::dispatch`), to time the two in one session.
    if std::env::var_os("VJOINT_BASELINE").is_some() {
        vjoint_kernel::dispatch::set_baseline_only(true);
    }
    println!(
        "generated code: {} build",
        if vjoint_kernel::dispatch::uses_avx2() {
            "AVX2"
        } else {
            "baseline"
        }
    );
    // Short windows (the whole run, six arms, about 6 minutes); `--measurement-time` and
    // `--warm-up-time` on the command line override them.
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1200))
        .sample_size(40)
        .nresamples(20_000)
        .configure_from_args();

    let plain = load("puma560_plain");
    let aug = load("puma560");
    let inp_plain = Inputs::new(&puma560_plain::Puma560Plain, &plain, draws::SEED_PLAIN);
    let inp_aug = Inputs::new(&puma560::Puma560, &aug, 2);

    trig_floor(&mut c, &inp_plain);
    kernels(
        &mut c,
        "puma560_plain",
        &puma560_plain::Puma560Plain,
        &plain,
        &inp_plain,
    );
    kernels(&mut c, "puma560", &puma560::Puma560, &aug, &inp_aug);
    let _qdd = inverse_dynamics(&mut c, &plain, &inp_plain);
    #[cfg(feature = "peers")]
    peers::bench(&mut c, &plain, &inp_plain, &_qdd);
    controllers_augmented(&mut c, &aug, &inp_aug);
    osc_parts(&mut c, &inp_aug);
    controllers_plain(&mut c, &plain, &inp_plain);
    batches!(&mut c, "puma560_plain", puma560_plain, &inp_plain);
    batches!(&mut c, "puma560", puma560, &inp_aug);

    // The UR5e and the Panda, plain and with their virtual joints: every kernel and the OSC
    // step, each arm's groups under its own prefix (the plain arms on the configurations the
    // Pinocchio export writes, `draws::SEED_PLAIN`). They ship no batch kernels
    // (`vjoint_generated::BATCH_ROBOTS`).
    macro_rules! arm {
        ($name:literal, $robot:expr, $seed:expr) => {{
            let model = load($name);
            let inp = Inputs::new(&$robot, &model, $seed);
            kernels(&mut c, $name, &$robot, &model, &inp);
            osc_step(&mut c, $name, &$robot, &model, &inp);
        }};
    }
    arm!("ur5e_plain", ur5e_plain::Ur5ePlain, draws::SEED_PLAIN);
    arm!("ur5e", ur5e::Ur5e, 42);
    arm!("panda_plain", panda_plain::PandaPlain, draws::SEED_PLAIN);
    arm!("panda", panda::Panda, 44);

    c.final_summary();
    summary(since);
}

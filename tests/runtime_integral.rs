//! The task-space integral term of the torque controllers (`vjoint_runtime::TaskIntegral`):
//! off it changes nothing; on, it removes the static offset of a biased plant (checked against
//! the offset predicted from the two models' gravity); it has no component along a lost
//! direction (checked with faer's SVD of the reference Jacobian); its state stays clamped
//! under a persistent error; it allocates nothing and reports non-finite inputs.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use faer::Mat;
use faer::linalg::solvers::Solve;
use vjoint::experiments::controllers::run_named;
use vjoint::experiments::report::summarize;
use vjoint::experiments::run::PlantOptions;
use vjoint::experiments::scenarios::scenario;
use vjoint_generated::puma560::Puma560;
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Fault, IntegralState, PlainOsc,
    PlainOscConfig, Robot, TaskGains, TaskIntegral, TaskTarget, VirtualOsc, VirtualOscConfig,
};
use vjoint_sim::{ModelError, ReferencePlant, Simulator, perturb};
use vjoint_test_support::pose::displace;
use vjoint_test_support::puma::{Q_GENERIC, singular_configurations};
use vjoint_test_support::{Rng, shipped};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialised thread-local
// without destructor, so touching it never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

const KP: f64 = 400.0;
const KV: f64 = 40.0;
const DT: f64 = 1e-3;
/// The integral gain of the experiments (1/s^3) and its clamp (m/s^2, rad/s^2).
const KI: f64 = 5000.0;
const CLAMP: f64 = 2.0;

fn vosc(integral: TaskIntegral<6>) -> VirtualOsc<6, 10, 6> {
    let mut config = VirtualOscConfig::new(&Puma560, KP, KV, DT);
    config.integral = integral;
    VirtualOsc { config }
}

fn posc(integral: TaskIntegral<6>) -> PlainOsc<6, 6> {
    let mut config = PlainOscConfig::new(&Puma560, KP, KV);
    config.integral = integral;
    PlainOsc { config }
}

/// Plain OSC's workspace on the augmented PUMA (`D = 10`).
fn pws(p: &PlainOsc<6, 6>) -> vjoint_runtime::PlainOscWorkspace<6> {
    <PlainOsc<6, 6> as Controller<6, 10, 6>>::workspace(p)
}

fn displaced(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3]) -> TaskTarget {
    let (position, rotation) = displace(pose, dp, dr);
    TaskTarget {
        position,
        rotation,
        ..TaskTarget::hold(pose)
    }
}

/// Random states and targets around the generic and the singular PUMA configurations.
fn cases(rng: &mut Rng) -> Vec<(ArmState<6>, TaskTarget)> {
    let mut configs = vec![Q_GENERIC];
    configs.extend(singular_configurations().iter().map(|s| s.q));
    let mut out = Vec::new();
    for q0 in configs {
        for _ in 0..5 {
            let q: [f64; 6] = std::array::from_fn(|i| q0[i] + rng.range(-0.02, 0.02));
            let mut s = ArmState::at_rest(q);
            s.qd = std::array::from_fn(|_| rng.range(-0.5, 0.5));
            let v = std::array::from_fn(|_| rng.range(-0.1, 0.1));
            let a = std::array::from_fn(|_| rng.range(-0.5, 0.5));
            let mut t = displaced(
                &Puma560.pose(&q0),
                [rng.range(-0.01, 0.01), 0.005, -0.003],
                [0.01, rng.range(-0.02, 0.02), 0.0],
            );
            t.velocity = v;
            t.acceleration = a;
            out.push((s, t));
        }
    }
    out
}

/// Off, `step` is `core_step` (the law without the term) bit for bit on every case, whatever
/// the term's gains and the state left in the workspace: the off switch reads nothing.
#[test]
fn off_is_bit_identical_to_the_law_without_the_term() {
    let mut rng = Rng::new(21);
    let cases = cases(&mut rng);
    let mut off_with_gains = TaskIntegral::new(KI, CLAMP, DT);
    off_with_gains.enabled = false;
    for integral in [TaskIntegral::off(), off_with_gains] {
        let (v, p) = (vosc(integral), posc(integral));
        let (mut wv, mut wv_core) = (v.workspace(), v.workspace());
        let (mut wp, mut wp_core) = (pws(&p), pws(&p));
        // Garbage in the term's state: off must not read or change it.
        let garbage = IntegralState {
            z: [1e3; 6],
            frozen: true,
            ..IntegralState::default()
        };
        wv.integral = garbage;
        wv_core.integral = garbage;
        wp.integral = garbage;
        wp_core.integral = garbage;
        for (s, t) in &cases {
            let a = v.step(&Puma560, &mut wv, s, t);
            let b = v.core_step(&Puma560, &mut wv_core, s, t);
            assert_eq!(a, b);
            assert_eq!(wv, wv_core);
            let a = p.step(&Puma560, &mut wp, s, t);
            let b = p.core_step(&Puma560, &mut wp_core, s, t);
            assert_eq!(a, b);
            assert_eq!(wp, wp_core);
        }
        assert_eq!(wv.integral, garbage);
        assert_eq!(wp.integral, garbage);
    }
    // The defaults are off.
    assert!(!VirtualOscConfig::new(&Puma560, KP, KV, DT).integral.enabled);
    assert!(!PlainOscConfig::new(&Puma560, KP, KV).integral.enabled);
}

/// The experiments' numbers are today's: the README's wrist rows (ideal plant), through the
/// default controllers (integral off).
#[test]
fn the_published_wrist_numbers_are_unchanged() {
    let model = shipped::load("puma560");
    let s = scenario("wrist").unwrap();
    let v =
        summarize(&run_named(&Puma560, &model, "virtual-osc", &s, PlantOptions::IDEAL).unwrap());
    let worst = v.max_error_mm.iter().fold(0.0f64, |m, &x| m.max(x));
    // 0.113 mm before virtual-osc's position virtual joints were weighted 50 (issue 20).
    assert_eq!(format!("{worst:.3} {:.2}", v.peak_rate_max.0), "0.002 0.64");
    let p = summarize(&run_named(&Puma560, &model, "plain-osc", &s, PlantOptions::IDEAL).unwrap());
    assert_eq!(
        format!(
            "{:.2} {} {:.1}",
            p.peak_rate_max.0, p.peak_rate_max.1, p.peak_torque
        ),
        "11.68 q4 97.6"
    );
}

/// Hold the nominal pose at `q0` for `seconds` on the reference plant of `plant`; the final
/// true state and pose error (task rows).
fn hold<C: Controller<6, 10, 6>>(
    c: &C,
    plant: &Model,
    q0: [f64; 6],
    seconds: f64,
) -> ([f64; 6], [f64; 6], C::Workspace) {
    let target = TaskTarget::hold(&Puma560.pose(&q0));
    let mut sim = Simulator::new(ReferencePlant::<6>::new(plant).unwrap(), q0);
    let mut ws = c.workspace();
    for _ in 0..(seconds / DT).round() as usize {
        let out = c.step(&Puma560, &mut ws, &sim.measure(), &target);
        assert!(out.fault.is_none());
        sim.step(&out.command).unwrap();
    }
    let gains = TaskGains::uniform(Puma560.info(), 1.0, 1.0);
    let e = gains.pose_error(&Puma560.pose(&sim.q), &target);
    (sim.q, e, ws)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The static offset of plain OSC on a plant whose gravity differs from the model's, by the
/// equilibrium of the two models (faer reference): at rest `J^T Lambda kp e + g_nom = g_true`,
/// so `e = J M_nom^-1 (g_true - g_nom) / kp`.
fn predicted_offset(nominal: &Model, plant: &Model, q: &[f64; 6]) -> [f64; 6] {
    let j = reference::jacobian(nominal, q);
    let m = reference::mass_matrix(nominal, q);
    let (g0, g1) = (
        reference::gravity_torques(nominal, q),
        reference::gravity_torques(plant, q),
    );
    let dg = Mat::from_fn(6, 1, |i, _| g1[i] - g0[i]);
    let x = m.partial_piv_lu().solve(&dg);
    let e = &j * &x;
    std::array::from_fn(|i| e[(i, 0)] / KP)
}

#[test]
fn on_a_biased_plant_the_integral_removes_the_static_offset() {
    let nominal = shipped::load("puma560_plain");
    let plant = perturb(&nominal, &ModelError::new(0.1, 0.005, 2)).unwrap();
    let q0 = Q_GENERIC;
    let on = TaskIntegral::new(KI, CLAMP, DT);

    // Plain OSC, off: the offset is the one the two models' gravity predicts.
    let (q, e_off, _) = hold(&posc(TaskIntegral::off()), &plant, q0, 2.0);
    let want = predicted_offset(&nominal, &plant, &q);
    let diff: Vec<f64> = (0..6).map(|i| e_off[i] - want[i]).collect();
    assert!(norm(&want) > 1e-4, "a visible offset: {want:?}");
    assert!(
        norm(&diff) < 0.02 * norm(&want),
        "sim {e_off:?} vs predicted {want:?}"
    );

    // On: the offset shrinks by more than two orders of magnitude.
    let (_, e_on, ws) = hold(&posc(on), &plant, q0, 3.0);
    assert!(norm(&e_on) < 0.005 * norm(&e_off), "{e_on:?} vs {e_off:?}");
    // The term supplies what the model misses: about kp times the offset it removed.
    let a = ws.integral.acceleration;
    let want_a: Vec<f64> = want.iter().map(|x| KP * x).collect();
    let diff: Vec<f64> = (0..6).map(|i| a[i] - want_a[i]).collect();
    assert!(norm(&diff) < 0.05 * norm(&want_a), "{a:?} vs {want_a:?}");

    // The virtual-joint controller likewise.
    let (_, v_off, _) = hold(&vosc(TaskIntegral::off()), &plant, q0, 2.0);
    let (_, v_on, _) = hold(&vosc(on), &plant, q0, 3.0);
    assert!(norm(&v_off) > 1e-4, "{v_off:?}");
    // It integrates the error its law acts on, `e - J q_v`: the virtual joints keep a small
    // static share of the term's force (`J q_v`), about 1 % of the offset here.
    assert!(norm(&v_on) < 0.03 * norm(&v_off), "{v_on:?} vs {v_off:?}");
}

/// Left singular vectors of the reference `J_r` (faer SVD) with `sigma < 2 * lost`, and the
/// smallest singular value kept.
fn lost_directions(q: &[f64; 6], lost: f64) -> (Vec<[f64; 6]>, f64) {
    let j = reference::jacobian(&shipped::load("puma560_plain"), q);
    let svd = j.svd().unwrap();
    let (u, s) = (svd.U(), svd.S().column_vector());
    let mut dirs = Vec::new();
    let mut kept = f64::INFINITY;
    for k in 0..6 {
        if s[k] < lost {
            dirs.push(std::array::from_fn(|i| u[(i, k)]));
        } else {
            kept = kept.min(s[k]);
        }
    }
    (dirs, kept)
}

#[test]
fn at_a_singular_configuration_the_term_has_no_component_along_the_lost_direction() {
    let integral = TaskIntegral::new(KI, CLAMP, DT);
    let gains = TaskGains::uniform(Puma560.info(), KP, KV);
    let real_index = Puma560.info().real_index;
    let mut checked = 0;
    let mut configs: Vec<[f64; 6]> = singular_configurations().iter().map(|s| s.q).collect();
    // Near the wrist singularity (sigma_min below the threshold, not zero).
    configs.push([0.3, -0.6, 0.5, 0.4, 0.01, 0.2]);
    for q in configs {
        let (lost, kept) = lost_directions(&q, integral.lost_sigma);
        assert!(!lost.is_empty(), "{q:?} is singular");
        let state = ArmState::at_rest(q);
        // A persistent error in every direction, the lost ones included.
        let target = displaced(
            &Puma560.pose(&q),
            [0.002, -0.001, 0.003],
            [0.004, 0.003, -0.002],
        );
        let e = gains.pose_error(&Puma560.pose(&q), &target);
        let mut ist = IntegralState::default();
        // Few enough steps that no row reaches the clamp (the formula below is unclamped).
        let steps = 50;
        let mut t = target;
        for _ in 0..steps {
            t = integral.target::<_, 6, 10>(
                &Puma560,
                &real_index,
                &gains,
                &mut ist,
                &state,
                &[0.0; 10],
                &target,
            );
        }
        let a = ist.acceleration;
        let added: Vec<f64> = (0..6)
            .map(|i| t.acceleration[i] - target.acceleration[i])
            .collect();
        assert_eq!(added, a.to_vec(), "the term is what was added");
        assert!(norm(&a) > 1e-3, "{a:?}");
        for u in &lost {
            let along: f64 = (0..6).map(|i| u[i] * a[i]).sum();
            let z_along: f64 = (0..6).map(|i| u[i] * ist.z[i]).sum();
            assert!(
                along.abs() < 1e-12 * norm(&a),
                "{q:?}: {along} along a lost direction"
            );
            assert!(
                z_along.abs() < 1e-12 * norm(&ist.z),
                "nothing integrated along it"
            );
        }
        // Every other direction at full weight: the term is exactly ki * n dt (I - U U^T) e.
        if kept >= 2.0 * integral.lost_sigma {
            let mut p_e = e;
            for u in &lost {
                let c: f64 = (0..6).map(|i| u[i] * e[i]).sum();
                for i in 0..6 {
                    p_e[i] -= c * u[i];
                }
            }
            let want: Vec<f64> = p_e.iter().map(|x| KI * steps as f64 * DT * x).collect();
            let diff: Vec<f64> = (0..6).map(|i| a[i] - want[i]).collect();
            assert!(norm(&diff) < 1e-9 * norm(&want), "{q:?}: {a:?} vs {want:?}");
            checked += 1;
        }
    }
    assert!(checked >= 3, "{checked}");

    // Through the controller: at the wrist singularity, the workspace's term after 300 steps.
    let q = singular_configurations()[0].q;
    let (lost, _) = lost_directions(&q, DEFAULT_LOST);
    let c = vosc(integral);
    let mut ws = c.workspace();
    let target = displaced(
        &Puma560.pose(&q),
        [0.001, 0.0, 0.001],
        [0.003, 0.002, 0.001],
    );
    for _ in 0..300 {
        let out = c.step(&Puma560, &mut ws, &ArmState::at_rest(q), &target);
        assert!(out.fault.is_none());
    }
    let a = ws.integral.acceleration;
    assert!(norm(&a) > 1e-3);
    let along: f64 = (0..6).map(|i| lost[0][i] * a[i]).sum();
    assert!(along.abs() < 1e-12 * norm(&a), "{along}");
}

const DEFAULT_LOST: f64 = vjoint_runtime::DEFAULT_LOST_SIGMA;

#[test]
fn the_clamp_bounds_the_state_under_a_persistent_error_and_saturation_freezes_it() {
    let mut integral = TaskIntegral::new(KI, CLAMP, DT);
    integral.max_acceleration = [2.0, 1.0, 0.5, 3.0, 0.25, 1.5];
    let gains = TaskGains::uniform(Puma560.info(), KP, KV);
    let real_index = Puma560.info().real_index;
    let q = Q_GENERIC;
    let state = ArmState::at_rest(q);
    // 5 cm and 0.1 rad away, for 20 s: unclamped, ki z would reach 2000 m/s^2.
    let target = displaced(&Puma560.pose(&q), [0.05, -0.05, 0.05], [0.1, -0.1, 0.1]);
    let mut ist = IntegralState::default();
    let mut at_clamp = 0;
    for _ in 0..20_000 {
        integral.target::<_, 6, 10>(
            &Puma560,
            &real_index,
            &gains,
            &mut ist,
            &state,
            &[0.0; 10],
            &target,
        );
        for i in 0..6 {
            let kz = (KI * ist.z[i]).abs();
            assert!(
                kz <= integral.max_acceleration[i] * (1.0 + 1e-12),
                "row {i}: {kz}"
            );
            at_clamp += (kz > 0.999 * integral.max_acceleration[i]) as usize;
        }
        // A projection of the clamped vector: never longer than the clamp vector.
        assert!(norm(&ist.acceleration) <= norm(&integral.max_acceleration) * (1.0 + 1e-12));
    }
    assert!(at_clamp > 0, "the clamp was reached");

    // Saturation freezes the next integration; an unsaturated step releases it.
    let saturated = ControlOutput {
        kind: CommandKind::Torque,
        command: [0.0; 6],
        raw: [0.0; 6],
        saturated: [false, false, true, false, false, false],
        fault: None,
    };
    let mut ist = IntegralState::default();
    integral.target::<_, 6, 10>(
        &Puma560,
        &real_index,
        &gains,
        &mut ist,
        &state,
        &[0.0; 10],
        &target,
    );
    integral.observe(&mut ist, &saturated);
    let frozen = ist.z;
    integral.target::<_, 6, 10>(
        &Puma560,
        &real_index,
        &gains,
        &mut ist,
        &state,
        &[0.0; 10],
        &target,
    );
    assert_eq!(ist.z, frozen);
    let faulted = ControlOutput {
        saturated: [false; 6],
        fault: Some(Fault::NonFiniteOutput),
        ..saturated
    };
    integral.observe(&mut ist, &faulted);
    integral.target::<_, 6, 10>(
        &Puma560,
        &real_index,
        &gains,
        &mut ist,
        &state,
        &[0.0; 10],
        &target,
    );
    assert_eq!(ist.z, frozen);
    integral.observe(
        &mut ist,
        &ControlOutput {
            fault: None,
            ..faulted
        },
    );
    integral.target::<_, 6, 10>(
        &Puma560,
        &real_index,
        &gains,
        &mut ist,
        &state,
        &[0.0; 10],
        &target,
    );
    assert_ne!(ist.z, frozen);
}

#[test]
fn non_finite_inputs_are_reported_and_leave_the_state_alone() {
    let on = TaskIntegral::new(KI, CLAMP, DT);
    let c = vosc(on);
    let p = posc(on);
    let q = Q_GENERIC;
    let target = displaced(&Puma560.pose(&q), [0.01; 3], [0.01; 3]);
    let mut ws = c.workspace();
    let mut wp = pws(&p);
    for _ in 0..10 {
        c.step(&Puma560, &mut ws, &ArmState::at_rest(q), &target);
        p.step(&Puma560, &mut wp, &ArmState::at_rest(q), &target);
    }
    let (z, zp) = (ws.integral.z, wp.integral.z);
    let mut bad = ArmState::at_rest(q);
    bad.qd[3] = f64::NAN;
    let out = c.step(&Puma560, &mut ws, &bad, &target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_eq!(ws.integral.fault, Some(Fault::NonFiniteInput));
    assert_eq!(ws.integral.z, z);
    let mut bad_target = target;
    bad_target.rotation[1][1] = f64::INFINITY;
    let out = p.step(&Puma560, &mut wp, &ArmState::at_rest(q), &bad_target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_eq!(wp.integral.fault, Some(Fault::NonFiniteInput));
    assert_eq!(wp.integral.z, zp);
    // A corrupted integral state is reset, not propagated.
    ws.integral.z[0] = f64::NAN;
    ws.integral.frozen = false;
    let out = c.step(&Puma560, &mut ws, &ArmState::at_rest(q), &target);
    assert!(out.fault.is_none() && out.command.iter().all(|x| x.is_finite()));
    assert!(ws.integral.z.iter().all(|x| x.is_finite()));
}

#[test]
fn steps_with_the_term_on_allocate_nothing() {
    let mut rng = Rng::new(5);
    let mut cases = cases(&mut rng);
    let mut bad = cases[0];
    bad.0.q[2] = f64::NAN;
    cases.push(bad);
    let on = TaskIntegral::new(KI, CLAMP, DT);
    let (c, p) = (vosc(on), posc(on));
    let (mut wv, mut wp) = (c.workspace(), pws(&p));
    let before = allocations();
    for k in 0..200 {
        let (s, t) = &cases[k % cases.len()];
        std::hint::black_box(c.step(&Puma560, &mut wv, s, t));
        std::hint::black_box(p.step(&Puma560, &mut wp, s, t));
    }
    assert_eq!(allocations() - before, 0);
}

//! The generated inverse dynamics, `M^-1` and forward dynamics (compiled Rust from
//! `vjoint-generated`) against the independent faer reference on 1000 seeded random states per
//! shipped robot, the identities `M M^-1 = I` and `ID(q, qd, FD(q, qd, tau)) = tau`, the
//! `Robot` trait's defaults (three kernels and the kernel crate's `Ldlt`) against the
//! overrides, and the reporting of non-finite inputs.
//!
//! Tolerance: 1e-10 relative to the largest reference entry, as every other kernel; for `M^-1`
//! and the forward dynamics the larger of that and `100 cond_1(M) eps` (never needed on the
//! shipped robots: the run reports how often it widened).

// Matrix products over const dimensions index by row and column on purpose.
#![allow(clippy::needless_range_loop)]

use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_runtime::{KernelError, Robot};
use vjoint_test_support::Rng;
use vjoint_test_support::robots::RequiredOnly;

fn load(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/robots")
        .join(format!("{name}.toml"));
    vjoint_model::load(p).unwrap().model
}

fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    got.iter()
        .zip(want)
        .map(|(g, w)| {
            let e = (g - w).abs();
            if e.is_nan() { f64::INFINITY } else { e }
        })
        .fold(0.0, f64::max)
        / scale
}

fn norm1(m: &faer::Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

/// Worst errors per check over the sweep (relative; M^-1 and FD scaled to the 1e-10 bound).
#[derive(Debug, Default)]
struct Worst {
    inverse_dynamics: f64,
    inverse_dynamics_default: f64,
    mass_matrix_inverse: f64,
    mass_matrix_inverse_default: f64,
    identity: f64,
    forward_dynamics: f64,
    forward_dynamics_default: f64,
    round_trip: f64,
    widened: usize,
}

fn sweep<R: Robot<N, D, M> + Copy, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    name: &str,
    seed: u64,
) -> Worst {
    let model = load(name);
    assert_eq!(model.dof(), D);
    let defaults = RequiredOnly(robot);
    let mut rng = Rng::new(seed);
    let mut w = Worst::default();
    for c in 0..1000 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; D] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        let qdd: [f64; D] = std::array::from_fn(|_| rng.range(-5.0, 5.0));
        let tau: [f64; D] = std::array::from_fn(|_| rng.range(-50.0, 50.0));
        let qa = model.augment(&q, 0.0);
        let at = format!("{name} #{c} q = {q:?}");

        let want = reference::inverse_dynamics(&model, &qa, &qd, &qdd);
        let id = robot.inverse_dynamics(&q, &qd, &qdd);
        let e = rel_err(&id, &want);
        assert!(e < 1e-10, "inverse dynamics {e:e} at {at}");
        w.inverse_dynamics = w.inverse_dynamics.max(e);
        let e = rel_err(&defaults.inverse_dynamics(&q, &qd, &qdd), &want);
        assert!(e < 1e-10, "default inverse dynamics {e:e} at {at}");
        w.inverse_dynamics_default = w.inverse_dynamics_default.max(e);

        let m = reference::mass_matrix(&model, &qa);
        let minv_ref = reference::spd_inverse(&m).expect("the shipped robots' M is SPD");
        let cond = norm1(&m) * norm1(&minv_ref);
        let tol = 1e-10f64.max(100.0 * cond * f64::EPSILON);
        if tol > 1e-10 {
            w.widened += 1;
        }
        let scale = 1e-10 / tol;
        let want = reference::to_rows(&minv_ref).concat();
        let minv = robot.mass_matrix_inverse(&q).expect("M^-1");
        let e = rel_err(&flat(&minv), &want);
        assert!(e < tol, "M^-1 {e:e} at {at}");
        w.mass_matrix_inverse = w.mass_matrix_inverse.max(e * scale);
        let e = rel_err(
            &flat(&defaults.mass_matrix_inverse(&q).expect("default M^-1")),
            &want,
        );
        assert!(e < tol, "default M^-1 {e:e} at {at}");
        w.mass_matrix_inverse_default = w.mass_matrix_inverse_default.max(e * scale);

        let mg = robot.mass_matrix(&q);
        let mut prod = Vec::new();
        let mut eye = Vec::new();
        for i in 0..D {
            for j in 0..D {
                prod.push((0..D).map(|k| mg[i][k] * minv[k][j]).sum::<f64>());
                eye.push(if i == j { 1.0 } else { 0.0 });
            }
        }
        let e = rel_err(&prod, &eye);
        assert!(e < tol, "M M^-1 - I {e:e} at {at}");
        w.identity = w.identity.max(e * scale);

        let h = reference::inverse_dynamics(&model, &qa, &qd, &[0.0; D]);
        let rhs: Vec<f64> = tau.iter().zip(&h).map(|(t, h)| t - h).collect();
        let want = reference::to_vec(&(&minv_ref * reference::column(&rhs)));
        let fd = robot
            .forward_dynamics(&q, &qd, &tau)
            .expect("forward dynamics");
        let e = rel_err(&fd, &want);
        assert!(e < tol, "forward dynamics {e:e} at {at}");
        w.forward_dynamics = w.forward_dynamics.max(e * scale);
        let fdd = defaults
            .forward_dynamics(&q, &qd, &tau)
            .expect("default forward dynamics");
        let e = rel_err(&fdd, &want);
        assert!(e < tol, "default forward dynamics {e:e} at {at}");
        w.forward_dynamics_default = w.forward_dynamics_default.max(e * scale);

        let back = robot.inverse_dynamics(&q, &qd, &fd);
        let e = rel_err(&back, &tau);
        assert!(e < tol, "ID(FD(tau)) - tau {e:e} at {at}");
        w.round_trip = w.round_trip.max(e * scale);
    }
    eprintln!("{name}: worst over 1000 states: {w:?}");
    w
}

#[test]
fn puma560_dynamics_match_the_reference() {
    sweep(&vjoint_generated::puma560::Puma560, "puma560", 11);
}

#[test]
fn puma560_plain_dynamics_match_the_reference() {
    sweep(
        &vjoint_generated::puma560_plain::Puma560Plain,
        "puma560_plain",
        12,
    );
}

#[test]
fn planar2_dynamics_match_the_reference() {
    sweep(&vjoint_generated::planar2::Planar2, "planar2", 13);
}

#[test]
fn non_finite_inputs_are_reported_by_generated_and_default_kernels() {
    use vjoint_generated::puma560_plain::Puma560Plain as P;
    let ok = [0.1, -0.4, 0.3, 0.2, 0.5, -0.1];
    let mut bad_q = ok;
    bad_q[2] = f64::NAN;
    let mut bad_v = ok;
    bad_v[4] = f64::INFINITY;
    let nf = Some(KernelError::NonFiniteInput);
    for r in [&P as &dyn Robot<6, 6, 6>, &RequiredOnly(&P)] {
        assert_eq!(r.mass_matrix_inverse(&bad_q).err(), nf);
        assert_eq!(r.forward_dynamics(&bad_q, &ok, &ok).err(), nf);
        assert_eq!(r.forward_dynamics(&ok, &bad_v, &ok).err(), nf);
        assert_eq!(r.forward_dynamics(&ok, &ok, &bad_v).err(), nf);
        assert!(r.forward_dynamics(&ok, &ok, &ok).is_ok());
    }
}

/// The generated inverse dynamics is one pass, not `M qdd + b + g`: the two agree (above) but
/// are different code; at `qdd = 0` both give `b + g`, and with `qd = qdd = 0` the gravity
/// torques.
#[test]
fn inverse_dynamics_at_rest_is_gravity() {
    use vjoint_generated::puma560::Puma560 as P;
    let mut rng = Rng::new(5);
    for _ in 0..100 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        let g = P.gravity(&q);
        let id = P.inverse_dynamics(&q, &[0.0; 10], &[0.0; 10]);
        assert!(rel_err(&id, &g) < 1e-13, "{id:?} vs {g:?}");
    }
}

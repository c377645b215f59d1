//! The symbolic inverse dynamics, `M^-1` and forward dynamics, evaluated by the graph
//! interpreter, against the independent faer reference (its RNEA with `qdd`, its CRBA inverted
//! by a faer Cholesky, `qdd` by a faer solve) on seeded random chains and the shipped robots,
//! plus the identities `M M^-1 = I` and `ID(q, qd, FD(q, qd, tau)) = tau` and the agreement of
//! the interpreted pivots with the reference's positive-definiteness verdict.
//!
//! Tolerances: the inverse dynamics 1e-10 relative to the largest reference entry (floor 1), as
//! every other kernel; `M^-1` and the forward dynamics inherit the conditioning of M, so their
//! bound is 1e-10 or `100 cond_1(M) eps`, whichever is larger (as the Lambda comparisons).

use std::f64::consts::PI;

use vjoint_codegen::sym::Kernels;
use vjoint_kernel::RELATIVE_PIVOT_TOLERANCE;
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_test_support::Rng;
use vjoint_test_support::measure::rel_err;
use vjoint_test_support::spec::random_spec;

const TOL: f64 = 1e-10;

fn rows(m: &faer::Mat<f64>) -> Vec<f64> {
    reference::to_rows(m).concat()
}

fn norm1(m: &faer::Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn random_q(rng: &mut Rng, model: &Model) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| match j.kind {
            vjoint_model::JointKind::Revolute => rng.range(-PI, PI),
            vjoint_model::JointKind::Prismatic => rng.range(-0.5, 0.5),
        })
        .collect()
}

fn random_vec(rng: &mut Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| rng.range(-s, s)).collect()
}

#[derive(Default)]
struct Worst {
    id: f64,
    minv: f64,
    fd: f64,
    identity: f64,
    round_trip: f64,
    configs: usize,
    widened: usize,
}

/// Compare the three kernels of `model` at `count` random states; panics on a mismatch.
fn check(model: &Model, rng: &mut Rng, count: usize, worst: &mut Worst) {
    let k = Kernels::build(model);
    let dof = model.dof();
    for c in 0..count {
        let q = random_q(rng, model);
        let qd = random_vec(rng, dof, 2.0);
        let qdd = random_vec(rng, dof, 5.0);
        let tau = random_vec(rng, dof, 20.0);
        let qa = model.augment(&q, 0.0);
        let at = format!("{} config {c}: q = {q:?}", model.name);
        worst.configs += 1;

        let id = k.eval_vector_with(&k.inverse_dynamics, &q, &qd, &qdd, &[]);
        let want = reference::inverse_dynamics(model, &qa, &qd, &qdd);
        let e = rel_err(&id, &want, 1.0);
        assert!(e < TOL, "inverse dynamics {e:e} at {at}\n{id:?}\n{want:?}");
        worst.id = worst.id.max(e);

        let m = reference::mass_matrix(model, &qa);
        let pivots = k.eval_vector(&k.mass_pivots, &q, &qd);
        let scale = pivots.iter().fold(0.0f64, |a, &b| a.max(b));
        let pd = pivots.iter().all(|&d| d > RELATIVE_PIVOT_TOLERANCE * scale);
        let minv_ref = reference::spd_inverse(&m);
        assert_eq!(pd, minv_ref.is_ok(), "pivot verdict at {at}: {pivots:?}");
        let Ok(minv_ref) = minv_ref else { continue };
        let cond = norm1(&m) * norm1(&minv_ref);
        let tol = TOL.max(100.0 * cond * f64::EPSILON);
        if tol > TOL {
            worst.widened += 1;
        }

        let minv = k.eval_matrix(&k.mass_inverse, &q, &qd).concat();
        let e = rel_err(&minv, &rows(&minv_ref), 1.0);
        assert!(e < tol, "M^-1 {e:e} (cond {cond:.1e}) at {at}");
        worst.minv = worst.minv.max(e / (tol / TOL));

        // M M^-1 = I (generated M^-1 against the reference M).
        let mut prod = Vec::with_capacity(dof * dof);
        for i in 0..dof {
            for j in 0..dof {
                prod.push((0..dof).map(|l| m[(i, l)] * minv[l * dof + j]).sum::<f64>());
            }
        }
        let eye: Vec<f64> = (0..dof * dof)
            .map(|x| if x / dof == x % dof { 1.0 } else { 0.0 })
            .collect();
        let e = rel_err(&prod, &eye, 1.0);
        assert!(e < tol, "M M^-1 - I {e:e} at {at}");
        worst.identity = worst.identity.max(e / (tol / TOL));

        let fd = k.eval_vector_with(&k.forward_dynamics, &q, &qd, &[], &tau);
        let h = reference::inverse_dynamics(model, &qa, &qd, &vec![0.0; dof]);
        let rhs: Vec<f64> = tau.iter().zip(&h).map(|(t, h)| t - h).collect();
        let want = reference::to_vec(&(&minv_ref * reference::column(&rhs)));
        let e = rel_err(&fd, &want, 1.0);
        assert!(e < tol, "forward dynamics {e:e} (cond {cond:.1e}) at {at}");
        worst.fd = worst.fd.max(e / (tol / TOL));

        // ID(q, qd, FD(q, qd, tau)) = tau, through the reference's RNEA.
        let back = reference::inverse_dynamics(model, &qa, &qd, &fd);
        let e = rel_err(&back, &tau, 1.0);
        assert!(e < tol, "ID(FD(tau)) - tau {e:e} at {at}");
        worst.round_trip = worst.round_trip.max(e / (tol / TOL));
    }
}

fn report(title: &str, w: &Worst) {
    eprintln!(
        "{title}: {} configurations ({} with the bound widened by cond(M)); worst relative error (M^-1, FD and the identities scaled to the 1e-10 bound where cond(M) widened it): inverse dynamics {:.1e}, M^-1 {:.1e}, M M^-1 - I {:.1e}, forward dynamics {:.1e}, ID(FD) - tau {:.1e}",
        w.configs, w.widened, w.id, w.minv, w.identity, w.fd, w.round_trip
    );
}

#[test]
fn shipped_robots_match_the_reference() {
    let mut rng = Rng::new(0x1d_f0);
    let mut w = Worst::default();
    for name in ["puma560.toml", "puma560_plain.toml", "planar2.toml"] {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../generated/robots")
            .join(name);
        let model = vjoint_model::load(p).unwrap().model;
        check(&model, &mut rng, 200, &mut w);
    }
    report("shipped robots", &w);
}

#[test]
fn random_chains_match_the_reference() {
    let mut rng = Rng::new(0x5eed_0f0d);
    let mut w = Worst::default();
    for i in 0..300 {
        let n = 2 + i % 11;
        let nv = rng.int(0, 6);
        let spec = random_spec(&mut rng, "random", n, nv);
        check(&spec.model(), &mut rng, 4, &mut w);
    }
    report("random chains", &w);
    assert!(w.configs >= 1200);
}

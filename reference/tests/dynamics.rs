//! Mass matrix, gravity and Coriolis torques, each against an independent route.

use faer::{Mat, Side};
use vjoint_model::{ChainJoint, Model};
use vjoint_reference::{
    bias_torques, forward_kinematics, gravity_torques, inverse_dynamics, kinetic_energy,
    link_jacobian, mass_matrix, potential_energy, rnea_with_gravity,
};
use vjoint_test_support::{
    Rng,
    chain::{RandomOptions, along, bump, random_model, random_q, random_vec},
    mat::{max_abs, max_diff},
    measure::max_diff_vec,
    shipped::load,
};

fn models(rng: &mut Rng, count: usize) -> Vec<Model> {
    let mut out: Vec<Model> = vjoint_test_support::shipped::NAMES
        .iter()
        .map(|n| load(n))
        .collect();
    out.extend((0..count).map(|_| random_model(rng, &RandomOptions::default())));
    out
}

/// `sum_i Jv_i^T m_i Jv_i + Jw_i^T (R I_i R^T) Jw_i` over the links, plus the rotor and
/// virtual inertias on the diagonal.
fn mass_by_com_jacobians(model: &Model, q: &[f64]) -> Mat<f64> {
    let dof = model.dof();
    let kin = forward_kinematics(model, q);
    let mut m = Mat::<f64>::zeros(dof, dof);
    for (i, joint) in model.joints.iter().enumerate() {
        let link = &joint.link;
        let j = link_jacobian(model, q, i, link.com);
        let jv = Mat::from_fn(3, dof, |r, c| j[(r, c)]);
        let jw = Mat::from_fn(3, dof, |r, c| j[(r + 3, c)]);
        let rot = &kin.link_frames[i].rotation;
        let r = Mat::from_fn(3, 3, |a, b| rot[a][b]);
        let inertia = Mat::from_fn(3, 3, |a, b| link.inertia[a][b]);
        let ib = &r * &inertia * r.transpose();
        m += jv.transpose() * &jv * faer::Scale(link.mass) + jw.transpose() * &ib * &jw;
    }
    for (k, c) in model.chain.iter().enumerate() {
        m[(k, k)] += match *c {
            ChainJoint::Real(i) => model.joints[i].rotor_inertia,
            ChainJoint::Virtual(v) => model.virtual_joints[v].inertia,
        };
    }
    m
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_matches_two_other_routes() {
    let mut rng = Rng::new(1);
    let (mut worst_jac, mut worst_rnea, mut min_eig) = (0.0_f64, 0.0_f64, f64::INFINITY);
    for model in models(&mut rng, 200) {
        let q = random_q(&mut rng, &model, 0.5);
        let m = mass_matrix(&model, &q);
        let scale = max_abs(&m).max(1.0);
        assert_eq!(max_diff(&m, &m.transpose().to_owned()), 0.0, "M symmetric");
        let eig = m.self_adjoint_eigenvalues(Side::Lower).unwrap();
        assert!(eig[0] > 0.0, "M positive definite: {eig:?}");
        min_eig = min_eig.min(eig[0]);
        // Route 2: link COM Jacobians.
        let m2 = mass_by_com_jacobians(&model, &q);
        let e = max_diff(&m, &m2) / scale;
        assert!(e < 1e-12, "{}: CRBA vs COM Jacobians {e:e}", model.name);
        worst_jac = worst_jac.max(e);
        // Route 3: columns of RNEA with unit accelerations, no velocity, no gravity.
        let zero = vec![0.0; model.dof()];
        for c in 0..model.dof() {
            let mut e_c = zero.clone();
            e_c[c] = 1.0;
            let col = rnea_with_gravity(&model, &q, &zero, &e_c, [0.0; 3]);
            for r in 0..model.dof() {
                let e = (col[r] - m[(r, c)]).abs() / scale;
                assert!(e < 1e-12, "{}: RNEA column {c} row {r}: {e:e}", model.name);
                worst_rnea = worst_rnea.max(e);
            }
        }
    }
    println!(
        "M: worst rel. |CRBA - COM Jacobians| {worst_jac:e}, |CRBA - RNEA columns| {worst_rnea:e}, smallest eigenvalue {min_eig:e}"
    );
}

#[test]
fn gravity_is_the_gradient_of_potential_energy() {
    let mut rng = Rng::new(2);
    let h = 1e-6;
    let mut worst = 0.0_f64;
    for model in models(&mut rng, 200) {
        let q = random_q(&mut rng, &model, 0.5);
        let g = gravity_torques(&model, &q);
        let fd: Vec<f64> = (0..model.dof())
            .map(|j| {
                (potential_energy(&model, &bump(&q, j, h))
                    - potential_energy(&model, &bump(&q, j, -h)))
                    / (2.0 * h)
            })
            .collect();
        let e = max_diff_vec(&g, &fd);
        assert!(
            e < 1e-6,
            "{}: |g - dV/dq| = {e:e}\n{g:?}\n{fd:?}",
            model.name
        );
        worst = worst.max(e);
    }
    println!("worst |g - dV/dq (FD)|: {worst:e}");
}

#[test]
fn bias_matches_rnea_minus_gravity_and_the_christoffel_route() {
    let mut rng = Rng::new(3);
    let h = 1e-5;
    let (mut worst_rnea, mut worst_fd) = (0.0_f64, 0.0_f64);
    for model in models(&mut rng, 150) {
        let dof = model.dof();
        let q = random_q(&mut rng, &model, 0.5);
        let qd = random_vec(&mut rng, dof, 1.5);
        let b = bias_torques(&model, &q, &qd);
        // Route 1: full RNEA at qdd = 0 minus g.
        let tau = inverse_dynamics(&model, &q, &qd, &vec![0.0; dof]);
        let g = gravity_torques(&model, &q);
        let b1: Vec<f64> = tau.iter().zip(&g).map(|(t, g)| t - g).collect();
        let e1 = max_diff_vec(&b, &b1);
        assert!(e1 < 1e-10, "{}: |b - (RNEA - g)| = {e1:e}", model.name);
        worst_rnea = worst_rnea.max(e1);
        // Route 2 (Lagrange): b = Mdot qd - 1/2 d/dq (qd^T M qd), Mdot by FD along qd.
        let mdot = (mass_matrix(&model, &along(&q, &qd, h))
            - mass_matrix(&model, &along(&q, &qd, -h)))
            * faer::Scale(1.0 / (2.0 * h));
        let b2: Vec<f64> = (0..dof)
            .map(|i| {
                let mdot_qd: f64 = (0..dof).map(|j| mdot[(i, j)] * qd[j]).sum();
                let dt = (kinetic_energy(&model, &bump(&q, i, h), &qd)
                    - kinetic_energy(&model, &bump(&q, i, -h), &qd))
                    / (2.0 * h);
                mdot_qd - dt
            })
            .collect();
        let scale = b.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
        let e2 = max_diff_vec(&b, &b2) / scale;
        assert!(
            e2 < 1e-7,
            "{}: |b - Christoffel FD| = {e2:e}\n{b:?}\n{b2:?}",
            model.name
        );
        worst_fd = worst_fd.max(e2);
        // b is quadratic in qd.
        let b3 = bias_torques(&model, &q, &qd.iter().map(|x| 3.0 * x).collect::<Vec<_>>());
        assert!(max_diff_vec(&b3, &b.iter().map(|x| 9.0 * x).collect::<Vec<_>>()) < 1e-9 * scale);
    }
    println!(
        "b: worst |b - (RNEA - g)| {worst_rnea:e}, worst rel. |b - Christoffel FD| {worst_fd:e}"
    );
}

#[test]
fn energy_balance_along_a_trajectory() {
    // d/dt (T + V) = qd^T tau with tau = M qdd + b + g: check by FD along q(t) = q0 + t qd0 + t^2/2 qdd0.
    let mut rng = Rng::new(4);
    let h = 1e-5;
    let mut worst = 0.0_f64;
    for model in models(&mut rng, 50) {
        let dof = model.dof();
        let q0 = random_q(&mut rng, &model, 0.5);
        let qd0 = random_vec(&mut rng, dof, 1.0);
        let qdd0 = random_vec(&mut rng, dof, 1.0);
        let state = |t: f64| {
            let q: Vec<f64> = (0..dof)
                .map(|i| q0[i] + t * qd0[i] + 0.5 * t * t * qdd0[i])
                .collect();
            let qd: Vec<f64> = (0..dof).map(|i| qd0[i] + t * qdd0[i]).collect();
            (q, qd)
        };
        let energy = |t: f64| {
            let (q, qd) = state(t);
            kinetic_energy(&model, &q, &qd) + potential_energy(&model, &q)
        };
        let power_fd = (energy(h) - energy(-h)) / (2.0 * h);
        let tau = inverse_dynamics(&model, &q0, &qd0, &qdd0);
        let power: f64 = tau.iter().zip(&qd0).map(|(t, v)| t * v).sum();
        let e = (power - power_fd).abs() / power.abs().max(1.0);
        assert!(e < 1e-7, "{}: power {power} vs FD {power_fd}", model.name);
        worst = worst.max(e);
    }
    println!("worst rel. |qd^T tau - d(T+V)/dt|: {worst:e}");
}

#[test]
fn real_block_of_augmented_puma_equals_plain_puma() {
    let aug = load("puma560");
    let plain = load("puma560_plain");
    let real = aug.real_chain_indices();
    let mut rng = Rng::new(5);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let qr = random_vec(&mut rng, 6, 3.0);
        let qdr = random_vec(&mut rng, 6, 2.0);
        let q = aug.augment(&qr, 0.0);
        let qd = aug.augment(&qdr, 0.0);
        let ma = mass_matrix(&aug, &q);
        let mp = mass_matrix(&plain, &qr);
        let ga = gravity_torques(&aug, &q);
        let gp = gravity_torques(&plain, &qr);
        let ba = bias_torques(&aug, &q, &qd);
        let bp = bias_torques(&plain, &qr, &qdr);
        for i in 0..6 {
            for j in 0..6 {
                worst = worst.max((ma[(real[i], real[j])] - mp[(i, j)]).abs());
            }
            worst = worst.max((ga[real[i]] - gp[i]).abs());
            worst = worst.max((ba[real[i]] - bp[i]).abs());
        }
    }
    assert!(worst < 1e-12, "real block differs by {worst:e}");
    // The base prismatic block is the whole arm's mass plus the virtual inertia, constant.
    let q = aug.augment(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 0.0);
    let m = mass_matrix(&aug, &q);
    let total: f64 = aug.joints.iter().map(|j| j.link.mass).sum();
    for i in 0..3 {
        assert!((m[(i, i)] - (total + 50.0)).abs() < 1e-12);
    }
    println!("worst |M_rr(aug) - M(plain)|, |g|, |b|: {worst:e}");
}

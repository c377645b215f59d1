//! Lambda, Jbar, N and the weighted inverse: identities, error cases, and the damped
//! least-squares equivalence of `docs/design.md`, section 1.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use vjoint_model::{Attachment, JointKind, Model, TwistRow, VirtualJoint};
use vjoint_reference::{
    InverseError, forward_kinematics, lambda, mass_matrix, operational_space, task_jacobian,
    weighted_inverse, weighted_inverse_diag,
};
use vjoint_test_support::{
    Rng,
    chain::{RandomOptions, build_model, random_model, random_q, random_vec},
    mat::{max_abs, max_diff},
    shipped::load,
};

fn random_task(rng: &mut Rng) -> Vec<TwistRow> {
    let mut rows: Vec<TwistRow> = TwistRow::ALL
        .into_iter()
        .filter(|_| rng.coin(0.5))
        .collect();
    if rows.is_empty() {
        rows.push(TwistRow::ALL[rng.int(0, 5)]);
    }
    rows
}

#[test]
fn lambda_jbar_and_nullspace_identities() {
    let mut rng = Rng::new(31);
    let mut models = vec![load("puma560"), load("planar2")];
    for _ in 0..300 {
        let task = random_task(&mut rng);
        models.push(random_model(
            &mut rng,
            &RandomOptions {
                max_virtual: 4,
                task_rows: Some(task),
            },
        ));
    }
    let (mut ok, mut worst) = (0, [0.0_f64; 5]);
    for model in &models {
        let q = random_q(&mut rng, model, 0.0);
        let Ok(os) = operational_space(model, &q) else {
            continue;
        };
        ok += 1;
        let m = os.mass.clone();
        let j = &os.jacobian;
        let mi = m.partial_piv_lu().inverse();
        let a = j * &mi * j.transpose();
        let dim = model.task_dim();
        let dof = model.dof();
        let errs = [
            // Lambda (J M^-1 J^T) = I
            max_diff(&(&os.lambda * &a), &Mat::identity(dim, dim)),
            // J Jbar = I
            max_diff(&(j * &os.jbar), &Mat::identity(dim, dim)),
            // N Jbar = 0
            max_abs(&(&os.nullspace * &os.jbar)),
            // J N = 0
            max_abs(&(j * &os.nullspace)),
            // dynamic consistency: J M^-1 N^T = 0
            max_abs(&(j * &mi * os.nullspace.transpose())),
        ];
        let cond = max_abs(&os.lambda).max(1.0) * max_abs(&a).max(1.0);
        for (k, e) in errs.iter().enumerate() {
            assert!(
                *e < 1e-9 * cond,
                "{}: identity {k} off by {e:e} (cond {cond:e})",
                model.name
            );
            worst[k] = worst[k].max(*e / cond);
        }
        // Jbar_W with W = M is the same Jbar.
        let jw = weighted_inverse(j, &m).unwrap();
        assert!(max_diff(&jw, &os.jbar) < 1e-9 * cond);
        // Dense and diagonal weights agree.
        let w: Vec<f64> = (0..dof).map(|_| rng.range(0.5, 5.0)).collect();
        let wd = Mat::from_fn(dof, dof, |r, c| if r == c { w[r] } else { 0.0 });
        let a1 = weighted_inverse_diag(j, &w).unwrap();
        let a2 = weighted_inverse(j, &wd).unwrap();
        assert!(max_diff(&a1, &a2) < 1e-9 * cond);
        assert!(max_diff(&(j * &a1), &Mat::identity(dim, dim)) < 1e-9 * cond);
    }
    assert!(
        ok > 200,
        "only {ok} of {} models had a full-rank task",
        models.len()
    );
    println!(
        "{ok} models; worst (scaled) Lambda A - I {:e}, J Jbar - I {:e}, N Jbar {:e}, J N {:e}, J M^-1 N^T {:e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
}

#[test]
fn singular_task_is_an_error() {
    // The straight planar arm without its virtual joint: x along the arm is lost.
    let plain = load("planar2").without_virtual_joints();
    match lambda(&plain, &[0.3, 0.0]) {
        Err(InverseError::RankDeficient { row }) => assert!(row < 2),
        other => panic!("expected RankDeficient, got {other:?}"),
    }
    assert!(lambda(&load("planar2"), &[0.3, 0.0, 0.0]).is_ok());
    // A non-positive weight.
    let j = task_jacobian(&plain, &[0.3, 0.5]);
    assert_eq!(
        weighted_inverse_diag(&j, &[1.0, 0.0]),
        Err(InverseError::NotPositiveDefinite { index: 1 })
    );
    let w = Mat::from_fn(2, 2, |r, c| if r == c { [1.0, -1.0][r] } else { 0.0 });
    assert!(matches!(
        weighted_inverse(&j, &w),
        Err(InverseError::NotPositiveDefinite { index: 1 })
    ));
    // More task rows than joints.
    let mut m = plain.clone();
    m.task_rows = vec![TwistRow::X, TwistRow::Y, TwistRow::Rz];
    assert!(matches!(
        lambda(&m, &[0.3, 0.5]),
        Err(InverseError::RankDeficient { .. })
    ));
}

/// The plain PUMA with six virtual joints at the control point (after q6, origin = the wrist
/// centre): prismatic along the base axes, then revolute about them, at configuration `q`.
fn puma_with_six_virtual(q: &[f64]) -> Model {
    let plain = load("puma560_plain");
    let kin = forward_kinematics(&plain, q);
    let r = kin.link_frames[5].rotation;
    // Base axis e_i in frame 6: row i of R (R^T e_i).
    let mut virtual_joints = Vec::new();
    for (kind, tag) in [(JointKind::Prismatic, "p"), (JointKind::Revolute, "r")] {
        for (i, axis) in r.iter().enumerate() {
            virtual_joints.push(VirtualJoint {
                name: format!("v{tag}{i}"),
                kind,
                after: Attachment::Joint(5),
                axis: *axis,
                origin: plain.control_point.offset,
                inertia: 1.0,
                stiffness: 0.0,
                damping: 0.0,
            });
        }
    }
    build_model(
        "puma_dls",
        plain.placement,
        plain.joints.clone(),
        virtual_joints,
        plain.control_point,
        TwistRow::ALL.to_vec(),
    )
}

#[test]
fn six_virtual_joints_at_the_control_point_give_damped_least_squares() {
    let plain = load("puma560_plain");
    let mut rng = Rng::new(41);
    let mut worst = 0.0_f64;
    let mut configs: Vec<Vec<f64>> = (0..10).map(|_| random_vec(&mut rng, 6, 2.5)).collect();
    configs.push(vec![0.3, -0.4, 0.5, 0.7, 0.0, -0.6]); // wrist singular
    configs.push(vec![0.0; 6]);
    for qr in &configs {
        let model = puma_with_six_virtual(qr);
        let q = model.augment(qr, 0.0);
        let j = task_jacobian(&model, &q);
        // The virtual block of J is the identity.
        for r in 0..6 {
            for c in 0..6 {
                let expect = if r == c { 1.0 } else { 0.0 };
                assert!((j[(r, 6 + c)] - expect).abs() < 1e-15);
            }
        }
        let jr = task_jacobian(&plain, qr);
        for w in [0.01, 0.1, 1.0, 10.0, 100.0] {
            let weights: Vec<f64> = (0..12).map(|k| if k < 6 { 1.0 } else { w }).collect();
            let jbar = weighted_inverse_diag(&j, &weights).unwrap();
            let inner = &jr * jr.transpose() + Mat::<f64>::identity(6, 6) * faer::Scale(1.0 / w);
            let dls = jr.transpose() * inner.partial_piv_lu().inverse();
            let real = Mat::from_fn(6, 6, |r, c| jbar[(r, c)]);
            let e = max_diff(&real, &dls);
            assert!(e < 1e-12 * max_abs(&dls).max(1.0), "w = {w}: {e:e}");
            worst = worst.max(e / max_abs(&dls).max(1.0));
        }
    }
    // The mass matrix of such a model is block diagonal (virtual joints move no link).
    let model = puma_with_six_virtual(&configs[0]);
    let m = mass_matrix(&model, &model.augment(&configs[0], 0.0));
    for r in 0..6 {
        for c in 6..12 {
            assert_eq!(m[(r, c)], 0.0);
        }
    }
    println!("worst rel. |real rows of Jbar_W - DLS|: {worst:e}");
}

/// The error names the FIRST pivot at or below the tolerance, also when a later pivot is
/// negative and faer's factorisation stops there (at the PUMA's triple singularity the
/// generated kernel and the reference disagreed on the pivot before this was so).
#[test]
fn rank_deficiency_reports_the_first_small_pivot() {
    let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) => 1.0,
        (1, 1) => 1e-14,
        (2, 2) => -1.0,
        _ => 0.0,
    });
    assert_eq!(
        vjoint_reference::spd_inverse(&a).unwrap_err(),
        InverseError::RankDeficient { row: 1 }
    );
    let b = Mat::from_fn(3, 3, |i, j| if i == j { [1.0, 0.5, -1.0][i] } else { 0.0 });
    assert_eq!(
        vjoint_reference::spd_inverse(&b).unwrap_err(),
        InverseError::RankDeficient { row: 2 }
    );
}

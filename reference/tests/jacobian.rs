//! The geometric Jacobian against central finite differences of forward kinematics.

use faer::Mat;
use vjoint_model::Model;
use vjoint_reference::{forward_kinematics, jacobian, link_jacobian, pose, task_jacobian};
use vjoint_test_support::{
    Rng,
    chain::{RandomOptions, bump, random_model, random_q},
    mat::max_diff,
    shipped::load,
};

const H: f64 = 1e-6;

/// Finite-difference Jacobian of a frame given by `frame(q) -> (rotation, point)`: linear rows
/// from the point, angular rows from the skew part of `dR R^T`.
fn fd_jacobian(q: &[f64], frame: impl Fn(&[f64]) -> ([[f64; 3]; 3], [f64; 3])) -> Mat<f64> {
    let (r0, _) = frame(q);
    let mut out = Mat::<f64>::zeros(6, q.len());
    for j in 0..q.len() {
        let (rp, pp) = frame(&bump(q, j, H));
        let (rm, pm) = frame(&bump(q, j, -H));
        for r in 0..3 {
            out[(r, j)] = (pp[r] - pm[r]) / (2.0 * H);
        }
        // W = dR R^T is skew: w = [W21 - W12, W02 - W20, W10 - W01] / 2.
        let mut w = [[0.0; 3]; 3];
        for (a, row) in w.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x = (0..3)
                    .map(|k| (rp[a][k] - rm[a][k]) / (2.0 * H) * r0[b][k])
                    .sum();
            }
        }
        out[(3, j)] = 0.5 * (w[2][1] - w[1][2]);
        out[(4, j)] = 0.5 * (w[0][2] - w[2][0]);
        out[(5, j)] = 0.5 * (w[1][0] - w[0][1]);
    }
    out
}

fn control_frame(model: &Model) -> impl Fn(&[f64]) -> ([[f64; 3]; 3], [f64; 3]) + '_ {
    move |q| {
        let k = forward_kinematics(model, q);
        (k.control_frame.rotation, k.control_point)
    }
}

fn check_model(model: &Model, q: &[f64]) -> f64 {
    let j = jacobian(model, q);
    let fd = fd_jacobian(q, control_frame(model));
    let err = max_diff(&j, &fd);
    assert!(
        err < 1e-7,
        "{}: |J - J_fd| = {err:e}\nJ = {j:?}\nfd = {fd:?}",
        model.name
    );
    // The pose agrees with the kinematics' control frame.
    let p = pose(model, q);
    let k = forward_kinematics(model, q);
    for r in 0..3 {
        assert_eq!(p[(r, 3)], k.control_point[r]);
    }
    // Task rows are a row selection of the full Jacobian.
    let t = task_jacobian(model, q);
    for (r, row) in model.task_rows.iter().enumerate() {
        for c in 0..model.dof() {
            assert_eq!(t[(r, c)], j[(row.index(), c)]);
        }
    }
    err
}

#[test]
fn puma_jacobians_match_finite_differences() {
    let mut rng = Rng::new(7);
    let mut worst = 0.0_f64;
    for name in vjoint_test_support::shipped::NAMES {
        let model = load(name);
        for _ in 0..20 {
            // Non-zero virtual positions too: FK must honour them.
            let q = random_q(&mut rng, &model, 0.5);
            worst = worst.max(check_model(&model, &q));
        }
    }
    println!("worst |J - J_fd| on the shipped specs: {worst:e}");
}

#[test]
fn random_chain_jacobians_match_finite_differences() {
    let mut rng = Rng::new(20240611);
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        let model = random_model(&mut rng, &RandomOptions::default());
        let q = random_q(&mut rng, &model, 0.7);
        worst = worst.max(check_model(&model, &q));
    }
    println!("worst |J - J_fd| on 300 random chains: {worst:e}");
}

#[test]
fn link_com_jacobians_match_finite_differences() {
    let mut rng = Rng::new(99);
    let mut worst = 0.0_f64;
    for _ in 0..100 {
        let model = random_model(&mut rng, &RandomOptions::default());
        let q = random_q(&mut rng, &model, 0.7);
        for i in 0..model.n_real() {
            let com = model.joints[i].link.com;
            let j = link_jacobian(&model, &q, i, com);
            let fd = fd_jacobian(&q, |q| {
                let k = forward_kinematics(&model, q);
                let f = k.link_frames[i];
                (f.rotation, f.transform_point(com))
            });
            let err = max_diff(&j, &fd);
            assert!(err < 1e-7, "link {i}: {err:e}");
            worst = worst.max(err);
        }
    }
    println!("worst |J_com - fd| on random chains: {worst:e}");
}

#[test]
fn virtual_joint_columns_follow_the_paper() {
    // puma560 at zero virtual positions: v1..v3 are [e_i; 0], v4 is [x4 x (p - o4); x4].
    let model = load("puma560");
    let q = model.augment(&[0.3, -0.4, 0.5, 0.7, 0.2, -0.6], 0.0);
    let j = jacobian(&model, &q);
    for (c, e) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        .iter()
        .enumerate()
    {
        for r in 0..3 {
            assert_eq!(j[(r, c)], e[r]);
            assert_eq!(j[(r + 3, c)], 0.0);
        }
    }
    let k = forward_kinematics(&model, &q);
    let x4 = k.link_frames[3].transform_vector([1.0, 0.0, 0.0]);
    let v4 = model.virtual_chain_indices()[3];
    for r in 0..3 {
        // The control point is the wrist centre, on axis v4: no linear part.
        assert!(j[(r, v4)].abs() < 1e-15);
        assert!((j[(r + 3, v4)] - x4[r]).abs() < 1e-15);
    }
}

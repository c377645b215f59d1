//! The paper's PUMA 560 singularities (section 4): the plain arm's Jacobian loses rank, the
//! augmented one (puma560.toml) keeps it, and Lambda follows.

use vjoint_reference::{InverseError, forward_kinematics, lambda, task_jacobian};
use vjoint_test_support::{
    chain::bump,
    mat::min_singular_value,
    puma::{A3, D4},
    shipped::load,
};

/// Wrist centre in frame 1's axes (base rotated by q1): x1 is the reach, y1 the shoulder offset.
fn wrist_in_frame1(q: &[f64]) -> [f64; 3] {
    let plain = load("puma560_plain");
    let p = forward_kinematics(&plain, q).control_point;
    let (s1, c1) = q[0].sin_cos();
    [c1 * p[0] + s1 * p[1], -s1 * p[0] + c1 * p[1], p[2]]
}

/// Solve for q2 (Newton, FD derivative) so that the wrist centre's reach x1 is 0: the wrist
/// centre on the line parallel to axis 1 through the shoulder offset.
fn head_singular(mut q: Vec<f64>) -> Vec<f64> {
    for _ in 0..50 {
        let f = wrist_in_frame1(&q)[0];
        if f.abs() < 1e-15 {
            break;
        }
        let h = 1e-7;
        let df = (wrist_in_frame1(&bump(&q, 1, h))[0] - wrist_in_frame1(&bump(&q, 1, -h))[0])
            / (2.0 * h);
        q[1] -= f / df;
    }
    q
}

#[test]
fn puma_singularities_plain_vs_augmented() {
    let plain = load("puma560_plain");
    let aug = load("puma560");
    let elbow_q3 = D4.atan2(A3); // d4 c3 - a3 s3 = 0
    let head = head_singular(vec![0.3, -0.5, 0.4, 0.7, 0.6, -0.6]);
    let w = wrist_in_frame1(&head);
    println!(
        "head: q2 = {:.12}, wrist centre in frame 1 = {w:?} (|y1| = d2 + d3 = 0.1501 is the shoulder offset; x = y = 0 is unreachable)",
        head[1]
    );
    assert!(w[0].abs() < 1e-12 && (w[1].abs() - 0.1501).abs() < 1e-12);
    let cases = [
        ("regular", vec![0.3, -0.5, 0.4, 0.7, 0.6, -0.6], false),
        ("wrist s5 = 0", vec![0.3, -0.5, 0.4, 0.7, 0.0, -0.6], true),
        (
            "wrist q5 = pi",
            vec![0.3, -0.5, 0.4, 0.7, std::f64::consts::PI, -0.6],
            true,
        ),
        (
            "elbow d4 c3 = a3 s3",
            vec![0.3, -0.5, elbow_q3, 0.7, 0.6, -0.6],
            true,
        ),
        ("head x1 = 0", head, true),
    ];
    for (name, qr, singular) in cases {
        let (s5, c3, s3) = (qr[4].sin(), qr[2].cos(), qr[2].sin());
        let jp = task_jacobian(&plain, &qr);
        let q = aug.augment(&qr, 0.0);
        let ja = task_jacobian(&aug, &q);
        let sp = min_singular_value(&jp);
        let sa = min_singular_value(&ja);
        println!(
            "{name:>20}: sin q5 = {s5:+.1e}, d4 c3 - a3 s3 = {:+.1e}; sigma_min plain = {sp:.3e}, augmented = {sa:.6}",
            D4 * c3 - A3 * s3
        );
        let lp = lambda(&plain, &qr);
        let la = lambda(&aug, &q);
        assert!(la.is_ok(), "{name}: augmented Lambda failed: {la:?}");
        assert!(sa > 0.05, "{name}: augmented sigma_min {sa:e}");
        if singular {
            assert!(sp < 1e-12, "{name}: plain sigma_min {sp:e}");
            assert!(
                matches!(lp, Err(InverseError::RankDeficient { .. })),
                "{name}: plain Lambda should be rank deficient, got {lp:?}"
            );
        } else {
            assert!(sp > 0.05, "{name}: plain sigma_min {sp:e}");
            assert!(lp.is_ok());
        }
    }
}

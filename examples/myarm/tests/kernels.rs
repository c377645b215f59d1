//! The user's generated kernels against the reference, straight from the user's own spec, and
//! the virtual joints doing their job at the arm's singularities.

use vjoint_example_myarm::myarm;
use vjoint_reference as reference;

fn model() -> vjoint_model::Model {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/myarm.toml");
    vjoint_model::load(p).unwrap().model
}

fn close(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-10 * scale, "{what}: {g} vs {w}");
    }
}

#[test]
fn kernels_match_the_reference() {
    let model = model();
    assert_eq!(model.dof(), myarm::DOF);
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    };
    for _ in 0..200 {
        let q = [next(), next(), next()];
        let qd: [f64; myarm::DOF] = std::array::from_fn(|_| next());
        let qa = model.augment(&q, 0.0);
        let flat = |m: &[Vec<f64>]| m.concat();
        close(
            "jacobian",
            &myarm::jacobian(&q).concat(),
            &flat(&reference::to_rows(&reference::task_jacobian(&model, &qa))),
        );
        close(
            "mass",
            &myarm::mass_matrix(&q).concat(),
            &flat(&reference::to_rows(&reference::mass_matrix(&model, &qa))),
        );
        close(
            "gravity",
            &myarm::gravity(&q),
            &reference::gravity_torques(&model, &qa),
        );
        close(
            "bias",
            &myarm::bias(&q, &qd),
            &reference::bias_torques(&model, &qa, &qd),
        );
    }
}

#[test]
fn virtual_joints_keep_lambda_at_both_singularities() {
    // The elbow stretched (q3 = 0), and the arm straight up (q2 = pi/2, q3 = 0), where the
    // tip is on the turret axis as well: elbow and shoulder singular at once.
    for q in [[0.3, 0.4, 0.0], [0.3, std::f64::consts::FRAC_PI_2, 0.0]] {
        let l = myarm::operational_space_inertia(&q).expect("augmented Lambda exists");
        assert!(l.concat().iter().all(|x| x.is_finite()));
        // The real 3x3 Jacobian is singular there.
        let j = myarm::jacobian(&q);
        let real: Vec<[f64; 3]> = (0..3)
            .map(|r| std::array::from_fn(|c| j[r][myarm::REAL_INDEX[c]]))
            .collect();
        let det = real[0][0] * (real[1][1] * real[2][2] - real[1][2] * real[2][1])
            - real[0][1] * (real[1][0] * real[2][2] - real[1][2] * real[2][0])
            + real[0][2] * (real[1][0] * real[2][1] - real[1][1] * real[2][0]);
        assert!(det.abs() < 1e-12, "q = {q:?}: det J_real = {det}");
    }
}

//! `evaluate` returns the same numbers as the individual functions, with the right shapes.

use vjoint_reference::{
    bias_torques, evaluate, gravity_torques, jdot_qdot, lambda, mass_matrix, pose, task_jacobian,
    to_rows,
};
use vjoint_test_support::shipped::load;

#[test]
fn evaluate_bundles_everything() {
    for name in vjoint_test_support::shipped::NAMES {
        let model = load(name);
        let n = model.n_real();
        let qr: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0)).collect();
        let qdr: Vec<f64> = (0..n).map(|i| 0.3 - 0.1 * i as f64).collect();
        let e = evaluate(&model, &qr, &qdr);
        let q = model.augment(&qr, 0.0);
        let qd = model.augment(&qdr, 0.0);
        assert_eq!(e.joints.len(), model.dof());
        assert_eq!(e.task_rows.len(), model.task_dim());
        assert_eq!(e.pose, to_rows(&pose(&model, &q)));
        assert_eq!(e.jacobian, to_rows(&task_jacobian(&model, &q)));
        assert_eq!(e.mass, to_rows(&mass_matrix(&model, &q)));
        assert_eq!(e.gravity, gravity_torques(&model, &q));
        assert_eq!(e.bias, bias_torques(&model, &q, &qd));
        assert_eq!(e.jdot_qdot, jdot_qdot(&model, &q, &qd));
        assert_eq!(e.lambda, lambda(&model, &q).ok().map(|l| to_rows(&l)));
        assert!(e.lambda.is_some(), "{name}: regular configuration");
        let json = serde_json::to_value(&e).unwrap();
        for key in [
            "joints", "pose", "jacobian", "mass", "gravity", "bias", "lambda",
        ] {
            assert!(json.get(key).is_some(), "missing JSON key {key}");
        }
    }
    // The straight planar arm without its virtual joint has no Lambda.
    let plain = load("planar2").without_virtual_joints();
    assert_eq!(evaluate(&plain, &[0.2, 0.0], &[0.0, 0.0]).lambda, None);
}

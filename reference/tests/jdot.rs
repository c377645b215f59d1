//! `Jdot qd` against finite differences of the Jacobian along `qd`.

use vjoint_reference::{jacobian, jdot_qdot, jdot_qdot_full, task_jacobian};
use vjoint_test_support::{
    Rng,
    chain::{RandomOptions, along, random_model, random_q, random_vec},
    shipped::load,
};

#[test]
fn jdot_qdot_matches_finite_differences_of_j() {
    let mut rng = Rng::new(11);
    let h = 1e-6;
    let mut worst = 0.0_f64;
    let mut models: Vec<_> = vjoint_test_support::shipped::NAMES
        .iter()
        .map(|n| load(n))
        .collect();
    models.extend((0..300).map(|_| random_model(&mut rng, &RandomOptions::default())));
    for model in &models {
        let q = random_q(&mut rng, model, 0.5);
        let qd = random_vec(&mut rng, model.dof(), 1.5);
        let jp = jacobian(model, &along(&q, &qd, h));
        let jm = jacobian(model, &along(&q, &qd, -h));
        let full = jdot_qdot_full(model, &q, &qd);
        for r in 0..6 {
            let fd: f64 = (0..model.dof())
                .map(|c| (jp[(r, c)] - jm[(r, c)]) / (2.0 * h) * qd[c])
                .sum();
            let e = (fd - full[r]).abs();
            assert!(
                e < 1e-7,
                "{}: row {r}: {} vs FD {fd} ({e:e})",
                model.name,
                full[r]
            );
            worst = worst.max(e);
        }
        let task = jdot_qdot(model, &q, &qd);
        let t = task_jacobian(model, &q);
        assert_eq!(task.len(), t.nrows());
        for (r, row) in model.task_rows.iter().enumerate() {
            assert_eq!(task[r], full[row.index()]);
        }
    }
    println!("worst |Jdot qd - FD|: {worst:e}");
}

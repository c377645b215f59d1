//! Model error as a plant option: the seeded perturbation of a model's inertial parameters
//! (`vjoint_sim::perturb`) and its use as the plant of a closed-loop run while the controller
//! keeps the nominal kernels.

use faer::{Mat, Side};
use vjoint::experiments::controllers::run_named;
use vjoint::experiments::report::summarize;
use vjoint::experiments::run::{Outcome, PlantModel, PlantOptions};
use vjoint::experiments::scenarios::scenario;
use vjoint_generated::puma560::Puma560;
use vjoint_model::Model;
use vjoint_sim::{ModelError, perturb};
use vjoint_test_support::chain::{RandomOptions, random_model};
use vjoint_test_support::{Rng, shipped};

/// The models the properties are checked on: the shipped arms and 100 random chains (whose
/// random inertias are not always physically realisable: both branches of the law).
fn models() -> Vec<Model> {
    let mut rng = Rng::new(13);
    let mut out = vec![
        shipped::load("puma560"),
        shipped::load("puma560_plain"),
        shipped::load("planar2"),
    ];
    out.extend((0..100).map(|_| random_model(&mut rng, &RandomOptions::default())));
    out
}

/// Principal moments by faer's symmetric eigensolver (an independent route from the
/// implementation's Jacobi sweeps), ascending.
fn principal_moments(i: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = Mat::from_fn(3, 3, |r, c| i[r][c]);
    let e = m.self_adjoint_eigenvalues(Side::Lower).unwrap();
    [e[0], e[1], e[2]]
}

/// Positive semidefinite and the triangle inequality `I_a + I_b >= I_c` on the principal
/// moments (the smallest two against the largest implies the rest), to `tol` of the trace.
fn realisable(i: &[[f64; 3]; 3], tol: f64) -> bool {
    let [a, b, c] = principal_moments(i);
    let t = tol * (a + b + c).abs().max(f64::MIN_POSITIVE);
    a >= -t && a + b >= c - t
}

const TEN_PERCENT: ModelError = ModelError {
    mass: 0.1,
    inertia: 0.1,
    com: 0.005,
    rotor_inertia: 0.1,
    seed: 7,
};

#[test]
fn zero_error_is_the_identity() {
    for model in models() {
        assert_eq!(perturb(&model, &ModelError::NONE).unwrap(), model);
        // Zero amounts with any seed.
        let zero = ModelError::new(0.0, 0.0, 99);
        assert_eq!(perturb(&model, &zero).unwrap(), model);
    }
}

#[test]
fn perturbed_inertias_stay_physically_valid() {
    let mut checked = (0, 0);
    for model in models() {
        for seed in 0..5 {
            // Up to 50 % on the inertias: far past the 10 % of the experiments.
            let error = ModelError {
                inertia: 0.5,
                seed,
                ..TEN_PERCENT
            };
            let p = perturb(&model, &error).unwrap();
            for (j0, j1) in model.joints.iter().zip(&p.joints) {
                let (i0, i1) = (&j0.link.inertia, &j1.link.inertia);
                for r in 0..3 {
                    for c in 0..3 {
                        // Symmetric as the nominal is (the random tensors are to rounding).
                        let asym = (i0[r][c] - i0[c][r]).abs() * 2.0;
                        let ulp = 4.0 * f64::EPSILON * i1[r][c].abs();
                        assert!((i1[r][c] - i1[c][r]).abs() <= asym + ulp, "{i1:?}");
                    }
                }
                let [a0, ..] = principal_moments(i0);
                let [a1, ..] = principal_moments(i1);
                if realisable(i0, 1e-12) {
                    assert!(realisable(i1, 1e-12), "{}: {i0:?} -> {i1:?}", model.name);
                    checked.0 += 1;
                } else {
                    checked.1 += 1;
                }
                // Definiteness kept: positive definite stays so, semidefinite stays >= 0.
                let scale = 1e-12 * (i0[0][0] + i0[1][1] + i0[2][2]).abs();
                if a0 > scale {
                    assert!(a1 > 0.0, "{}: {i0:?} -> {i1:?}", model.name);
                } else if a0 >= -scale {
                    assert!(a1 >= -2.0 * scale.max(1e-300), "{i1:?}");
                }
                assert!(j1.link.mass >= 0.0 && j1.rotor_inertia >= 0.0);
            }
        }
    }
    // Both branches ran: realisable tensors stretched, the others scaled.
    assert!(checked.0 > 100 && checked.1 > 10, "{checked:?}");
}

#[test]
fn every_amount_stays_within_its_bound_and_the_bounds_are_reached() {
    let e = TEN_PERCENT;
    // The largest relative deviation seen per quantity, to show the draws span the bound.
    let mut seen = [0.0f64; 4];
    for model in models() {
        for seed in 0..5 {
            let p = perturb(&model, &ModelError { seed, ..e }).unwrap();
            for (j0, j1) in model.joints.iter().zip(&p.joints) {
                let rel = |a: f64, b: f64| if a == 0.0 { 0.0 } else { (b / a - 1.0).abs() };
                let dm = rel(j0.link.mass, j1.link.mass);
                assert!(dm <= e.mass * (1.0 + 1e-12), "mass {dm}");
                if j0.link.mass == 0.0 {
                    assert_eq!(j1.link.mass, 0.0);
                }
                for r in 0..3 {
                    for c in 0..3 {
                        let (a, b) = (j0.link.inertia[r][c], j1.link.inertia[r][c]);
                        // Same sign (or both zero) and within the relative bound.
                        assert!(a * b >= 0.0 && (a != 0.0 || b.abs() < 1e-15 * (1.0 + a.abs())));
                        let d = rel(a, b);
                        assert!(
                            d <= e.inertia * (1.0 + 1e-9),
                            "inertia[{r}][{c}]: {a} -> {b}"
                        );
                        seen[1] = seen[1].max(d / e.inertia);
                    }
                }
                let shift: f64 = (0..3)
                    .map(|k| (j1.link.com[k] - j0.link.com[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(shift <= e.com * (1.0 + 1e-12), "COM shift {shift}");
                let dr = rel(j0.rotor_inertia, j1.rotor_inertia);
                assert!(dr <= e.rotor_inertia * (1.0 + 1e-12), "rotor {dr}");
                seen[0] = seen[0].max(dm / e.mass);
                seen[2] = seen[2].max(shift / e.com);
                seen[3] = seen[3].max(dr / e.rotor_inertia);
            }
            // Nothing else changes.
            let mut back = p.clone();
            for (j, j0) in back.joints.iter_mut().zip(&model.joints) {
                j.link = j0.link;
                j.rotor_inertia = j0.rotor_inertia;
            }
            assert_eq!(back, model);
        }
    }
    assert!(
        seen.iter().all(|&s| s > 0.9),
        "bounds nearly reached: {seen:?}"
    );
}

#[test]
fn different_seeds_give_different_plants_and_a_seed_always_the_same() {
    let puma = shipped::load("puma560_plain");
    let plants: Vec<Model> = (1..=3)
        .map(|seed| {
            perturb(
                &puma,
                &ModelError {
                    seed,
                    ..TEN_PERCENT
                },
            )
            .unwrap()
        })
        .collect();
    for a in 0..3 {
        for b in a + 1..3 {
            for (ja, jb) in plants[a].joints.iter().zip(&plants[b].joints).skip(1) {
                assert_ne!(ja.link.mass, jb.link.mass);
                assert_ne!(ja.link.com, jb.link.com);
                assert_ne!(ja.rotor_inertia, jb.rotor_inertia);
            }
        }
    }
    let again = perturb(
        &puma,
        &ModelError {
            seed: 1,
            ..TEN_PERCENT
        },
    )
    .unwrap();
    assert_eq!(again, plants[0]);
}

#[test]
fn out_of_range_amounts_are_refused_with_the_field() {
    let puma = shipped::load("puma560");
    for (error, field) in [
        (
            ModelError {
                mass: 1.0,
                ..TEN_PERCENT
            },
            "mass",
        ),
        (
            ModelError {
                inertia: -0.1,
                ..TEN_PERCENT
            },
            "inertia",
        ),
        (
            ModelError {
                rotor_inertia: f64::NAN,
                ..TEN_PERCENT
            },
            "rotor_inertia",
        ),
        (
            ModelError {
                com: f64::INFINITY,
                ..TEN_PERCENT
            },
            "com",
        ),
    ] {
        let e = perturb(&puma, &error).unwrap_err();
        assert_eq!(e.field, field);
        assert!(
            e.to_string()
                .starts_with(&format!("model error: {field}: must be"))
        );
    }
    // Through the experiments API: the run ends before its first step, saying why.
    let s = scenario("yardstick").unwrap();
    let bad = PlantOptions::IDEAL.with_model_error(ModelError {
        mass: 2.0,
        ..TEN_PERCENT
    });
    let run = run_named(&Puma560, &puma, "virtual-osc", &s, bad).unwrap();
    assert!(run.records.is_empty());
    match run.outcome {
        Outcome::Diverged { t, reason } => {
            assert_eq!(t, 0.0);
            assert!(reason.contains("model error: mass"), "{reason}");
        }
        Outcome::Completed => panic!("an invalid model error must not run"),
    }
}

#[test]
fn model_error_runs_on_the_perturbed_reference_and_is_recorded() {
    let puma = shipped::load("puma560");
    let s = scenario("yardstick").unwrap();
    let nominal = run_named(&Puma560, &puma, "plain-osc", &s, PlantOptions::IDEAL).unwrap();
    // Asking for the generated plant: it cannot be perturbed, the reference runs instead.
    let options = PlantOptions::model_error(1).with_model(PlantModel::Generated);
    let run = run_named(&Puma560, &puma, "plain-osc", &s, options).unwrap();
    assert_eq!(run.plant_model, PlantModel::Reference);
    assert_eq!(run.model_error, options.model_error);
    assert_eq!(run.stem(), "yardstick-plain-osc-model-error-1");
    assert!(!run.realistic);
    let (a, b) = (summarize(&nominal), summarize(&run));
    assert!(a.completed && b.completed);
    // The nominal plain OSC tracks the yardstick exactly (0.000 mm in the README); on the
    // perturbed plant its model no longer cancels the dynamics and it lags.
    let worst = |s: &vjoint::experiments::report::Summary| {
        s.max_error_mm.iter().fold(0.0f64, |m, &x| m.max(x))
    };
    assert!(worst(&a) < 0.005, "{}", worst(&a));
    assert!(
        worst(&b) > 10.0 * worst(&a).max(1e-3),
        "{} vs {}",
        worst(&b),
        worst(&a)
    );
    // Zero amounts: the nominal run, bit for bit.
    let zero = PlantOptions::IDEAL.with_model_error(ModelError::new(0.0, 0.0, 5));
    let same = run_named(&Puma560, &puma, "plain-osc", &s, zero).unwrap();
    assert_eq!(same.records, nominal.records);
}

#[test]
fn cli_model_error_plant_runs_three_seeds_on_the_reference() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args([
            "simulate",
            "yardstick",
            "--controller",
            "plain-osc",
            "--plant",
            "model-error",
            "--json",
        ])
        .output()
        .expect("the vjoint binary runs");
    assert!(out.status.success(), "{out:?}");
    let runs: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = runs.as_array().unwrap();
    assert_eq!(runs.len(), 3, "one run per seed");
    let errors: Vec<f64> = runs
        .iter()
        .map(|r| r["max_error_mm"][2].as_f64().unwrap())
        .collect();
    assert!(
        errors[0] != errors[1] && errors[1] != errors[2],
        "{errors:?}"
    );
    let note = String::from_utf8_lossy(&out.stderr);
    assert!(note.contains("rows in seed order [1, 2, 3]"), "{note}");
}

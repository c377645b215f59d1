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

/// The controllers of the model-error table: the experiments' `virtual-osc` and `plain-osc`
/// (same gains and null-space damping as `run_named`), with the integral term `integral`.
fn run_with_integral(
    scenario_name: &str,
    controller: &str,
    integral: vjoint_runtime::TaskIntegral<6>,
    options: PlantOptions,
) -> vjoint::experiments::run::Run {
    use vjoint::experiments::controllers::{DT, KP, KV, NULL_SPACE_DAMPING_RATE};
    use vjoint::experiments::run::simulate;
    use vjoint_runtime::{PlainOsc, PlainOscConfig, VirtualOsc, VirtualOscConfig};
    let model = shipped::load("puma560");
    let s = scenario(scenario_name).unwrap();
    match controller {
        "virtual-osc" => {
            let mut config = VirtualOscConfig::new(&Puma560, KP, KV, DT);
            for k in 3..6 {
                config.null_space_damping_rate[k] = NULL_SPACE_DAMPING_RATE;
            }
            config.integral = integral;
            simulate(
                &Puma560,
                &model,
                controller,
                &VirtualOsc { config },
                &s,
                options,
            )
        }
        _ => {
            let mut config = PlainOscConfig::new(&Puma560, KP, KV);
            config.integral = integral;
            simulate(
                &Puma560,
                &model,
                controller,
                &PlainOsc { config },
                &s,
                options,
            )
        }
    }
}

/// The largest position error on any axis (mm) after the start-up transient (t >= 0.5 s: at
/// t = 0 the biased plant sags until the loop catches it): the offset the term is for.
fn settled_mm(run: &vjoint::experiments::run::Run) -> f64 {
    run.records
        .iter()
        .filter(|r| r.t >= 0.5)
        .flat_map(|r| (0..3).map(|i| (r.desired[i] - r.actual[i]).abs() * 1e3))
        .fold(0.0f64, f64::max)
}

fn worst_mm(s: &vjoint::experiments::report::Summary) -> f64 {
    s.max_error_mm.iter().fold(0.0f64, |m, &x| m.max(x))
}

#[test]
fn with_model_error_the_virtual_joints_still_pass_the_wrist_and_plain_osc_still_flips_q4() {
    use vjoint_generated::puma560::VELOCITY_LIMIT;
    let puma = shipped::load("puma560");
    let s = scenario("wrist").unwrap();
    for seed in 1..=3 {
        let options = PlantOptions::model_error(seed);
        let v = summarize(&run_named(&Puma560, &puma, "virtual-osc", &s, options).unwrap());
        assert!(v.completed, "{}", v.status);
        assert!(worst_mm(&v) < 0.5, "seed {seed}: {} mm", worst_mm(&v));
        for j in [3, 5] {
            assert!(
                v.peak_rate[j] < VELOCITY_LIMIT[j],
                "seed {seed}: {:?}",
                v.peak_rate
            );
        }
        assert!(v.peak_acceleration < 20.0, "{}", v.peak_acceleration);
        let p = summarize(&run_named(&Puma560, &puma, "plain-osc", &s, options).unwrap());
        let over = [3, 5]
            .iter()
            .any(|&j| p.peak_rate[j] > 2.0 * VELOCITY_LIMIT[j]);
        assert!(
            over,
            "seed {seed}: plain OSC should flip the wrist: {:?}",
            p.peak_rate
        );
    }
}

#[test]
fn the_integral_term_removes_most_of_the_model_error_offset() {
    use vjoint_runtime::TaskIntegral;
    let on = TaskIntegral::new(5000.0, 2.0, 1e-3);
    let off = TaskIntegral::off();
    // Seed 2: the largest offset of the three.
    let options = PlantOptions::model_error(2);
    for c in ["virtual-osc", "plain-osc"] {
        let a = settled_mm(&run_with_integral("yardstick", c, off, options));
        let b = settled_mm(&run_with_integral("yardstick", c, on, options));
        assert!(a > 0.2 && b < 0.2 * a, "{c}: {a} mm -> {b} mm");
    }
    // Through the wrist singularity: the offset goes, the pass stays as smooth.
    let a = run_with_integral("wrist", "virtual-osc", off, options);
    let b = run_with_integral("wrist", "virtual-osc", on, options);
    let (sa, sb) = (settled_mm(&a), settled_mm(&b));
    assert!(sb < 0.5 * sa, "{sa} mm -> {sb} mm");
    let (ra, ta) = near_singularity(&a);
    let (rb, tb) = near_singularity(&b);
    assert!(ra > 0.0 && (rb - ra).abs() < 0.1 * ra, "rates {ra} -> {rb}");
    assert!((tb - ta).abs() < 0.1 * ta, "torques {ta} -> {tb}");
}

/// Peak |joint rate| and |torque| while `sigma_min(J_r) < 0.02` (the singular region).
fn near_singularity(run: &vjoint::experiments::run::Run) -> (f64, f64) {
    let mut out = (0.0f64, 0.0f64);
    for r in run.records.iter().filter(|r| r.sigma_min < 0.02) {
        out.0 = r.qd.iter().fold(out.0, |m, v| m.max(v.abs()));
        out.1 = r.tau.iter().fold(out.1, |m, v| m.max(v.abs()));
    }
    out
}

/// The table of the README (`cargo test --release --test model_error -- --ignored
/// --nocapture`): ideal plant, model error, model error with the integral term.
#[test]
#[ignore = "measurement: prints the model-error table"]
fn measure_model_error_with_and_without_the_integral() {
    use vjoint_runtime::TaskIntegral;
    let ki: f64 = std::env::var("KI")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000.0);
    let on = TaskIntegral::new(ki, 2.0, 1e-3);
    let scenarios: Vec<String> = std::env::var("SCENARIOS")
        .unwrap_or("wrist,combined,yardstick".into())
        .split(',')
        .map(String::from)
        .collect();
    println!("ki = {ki} 1/s^3, clamp 2 m/s^2");
    println!(
        "scenario   controller   plant          max|e| (mm) t>0.5s  rms   peak rate      peak tau  near-singular rate / tau  sat%"
    );
    for s in &scenarios {
        for c in ["virtual-osc", "plain-osc"] {
            let mut rows = vec![(
                "ideal".to_string(),
                PlantOptions::IDEAL,
                TaskIntegral::off(),
            )];
            for seed in 1..=3 {
                rows.push((
                    format!("error {seed}"),
                    PlantOptions::model_error(seed),
                    TaskIntegral::off(),
                ));
                rows.push((
                    format!("error {seed} + I"),
                    PlantOptions::model_error(seed),
                    on,
                ));
            }
            rows.push(("ideal + I".to_string(), PlantOptions::IDEAL, on));
            rows.push((
                "noisy".to_string(),
                PlantOptions::realistic(),
                TaskIntegral::off(),
            ));
            rows.push(("noisy + I".to_string(), PlantOptions::realistic(), on));
            for (label, options, integral) in rows {
                let run = run_with_integral(s, c, integral, options);
                let sum = summarize(&run);
                let worst = sum.max_error_mm.iter().fold(0.0f64, |m, &x| m.max(x));
                let (nr, nt) = near_singularity(&run);
                let settled = settled_mm(&run);
                let t_max = run
                    .records
                    .iter()
                    .map(|r| {
                        let e: f64 = (0..3).map(|i| (r.desired[i] - r.actual[i]).powi(2)).sum();
                        (e, r.t)
                    })
                    .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m })
                    .1;
                println!(
                    "{s:10} {c:12} {label:14} {worst:10.3} {settled:7.3} {:6.3} {:8.2} ({}) {:8.1}  {nr:8.2} / {nt:6.1}  {:5.1}  t={t_max:.2}  {}",
                    sum.rms_error_mm.iter().map(|x| x * x).sum::<f64>().sqrt(),
                    sum.peak_rate_max.0,
                    sum.peak_rate_max.1,
                    sum.peak_torque,
                    100.0 * sum.saturated_fraction,
                    if sum.completed { "" } else { &sum.status }
                );
            }
        }
    }
}

/// Jacobi sweeps per step of the integral term along the wrist and combined paths, warm-started
/// (the term's own basis) against a cold start (identity every step).
#[test]
#[ignore = "measurement: prints the sweep counts"]
fn measure_integral_sweeps() {
    use vjoint_runtime::{ArmState, IntegralState, Robot, TaskGains, TaskIntegral};
    let on = TaskIntegral::new(5000.0, 2.0, 1e-3);
    let gains = TaskGains::uniform(Puma560.info(), 400.0, 40.0);
    let ri = Puma560.info().real_index;
    for s in ["wrist", "combined"] {
        let run = run_with_integral(s, "virtual-osc", on, PlantOptions::IDEAL);
        let sc = scenario(s).unwrap();
        let (mut warm, mut cold) = (IntegralState::default(), IntegralState::default());
        let (mut sw, mut sc_) = (0usize, 0usize);
        let (mut max_w, mut max_c) = (0usize, 0usize);
        for r in &run.records {
            let q: [f64; 6] = std::array::from_fn(|i| r.q[i]);
            let st = ArmState::at_rest(q);
            let t = sc.target(r.t);
            on.target(&Puma560, &ri, &gains, &mut warm, &st, &[0.0; 10], &t);
            cold.basis = IntegralState::<6>::default().basis;
            on.target(&Puma560, &ri, &gains, &mut cold, &st, &[0.0; 10], &t);
            sw += warm.sweeps;
            sc_ += cold.sweeps;
            max_w = max_w.max(warm.sweeps);
            max_c = max_c.max(cold.sweeps);
        }
        let n = run.records.len() as f64;
        println!(
            "{s}: sweeps per step warm {:.2} (max {max_w}), cold {:.2} (max {max_c})",
            sw as f64 / n,
            sc_ as f64 / n
        );
    }
}

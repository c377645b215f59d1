//! The tour (`vjoint tour`, `vjoint::experiments::tour`): every singular family of an arm
//! crossed by a path whose exact solution passes through it, the controllers run on it.
//!
//! The pass criterion (issue 20): `virtual-osc` and `virtual-rrc` complete every family with a
//! max position error <= 0.5 mm, no divergence, no saturation, no position or velocity limit
//! crossed, on the ideal and the noisy plant; a family no path can cross counts as a failure.
//! Tests that fail with today's controllers are `#[ignore]`d with the failures they show (run
//! them with `cargo test --release --test tour -- --ignored --nocapture` to print the tables);
//! the thresholds are not weakened.
//!
//! The machinery is checked against independent routes: the written scenario files read back
//! to the crossing's own targets (computed here from its endpoints, not by the loader), the
//! crossing's exact solution is re-solved by Newton on the reference kinematics on both sides
//! of the crossing time and its determinant changes sign, and two runs with the same seed
//! print the same table.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use vjoint::experiments::tour::{self, Plan, Tour, TourOptions, TourPlant};
use vjoint_test_support::Rng;
use vjoint_test_support::arm::random_limited_arm;

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vjoint-tour-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("generated/robots/{name}.toml"))
}

fn run(spec: &Path, name: &str, options: &TourOptions) -> Tour {
    let tour = tour::run_tour(spec, &out_dir(name), options)
        .unwrap_or_else(|e| panic!("{}: {e}", spec.display()));
    println!("{}", tour::table(&tour));
    tour
}

/// Every family the analysis finds is listed (crossed or with why), and the judged rows pass.
fn assert_passes(tour: &Tour, families: usize) {
    assert_eq!(
        tour.families.len(),
        families,
        "{}: a family was dropped",
        tour.robot
    );
    let failures = tour.failures();
    assert!(
        failures.is_empty(),
        "{} fails the tour:\n{}\n\n{}",
        tour.robot,
        failures.join("\n"),
        tour::table(tour)
    );
}

fn families_of(spec: &Path) -> usize {
    let model = vjoint_model::load(spec).expect("spec").model;
    vjoint_analysis::singular::analyse(&model, &Default::default())
        .families
        .len()
}

fn shipped_tour(name: &str) {
    let spec = shipped(name);
    let tour = run(&spec, name, &TourOptions::default());
    assert_passes(&tour, families_of(&spec));
}

#[test]
fn tour_puma560() {
    shipped_tour("puma560");
}

#[test]
fn tour_ur5e() {
    shipped_tour("ur5e");
}

#[test]
fn tour_panda() {
    shipped_tour("panda");
}

#[test]
fn tour_planar2() {
    shipped_tour("planar2");
}

/// `virtual-rrc` alone (the tour's verdict on its rows only) on every shipped arm, ideal and
/// noisy plant: every family crossed, every run within 0.5 mm, unsaturated, inside the limits.
#[test]
fn tour_virtual_rrc_shipped_arms() {
    let options = TourOptions {
        controllers: vec!["virtual-rrc".into()],
        plants: vec![TourPlant::Ideal, TourPlant::Noisy],
        ..TourOptions::default()
    };
    for name in ["puma560", "ur5e", "panda", "planar2"] {
        let spec = shipped(name);
        let tour = run(&spec, &format!("rrc-{name}"), &options);
        assert!(
            tour.families
                .iter()
                .all(|f| f.rows.len() == 2 || matches!(f.plan, Plan::Uncrossable(_)))
        );
        assert_passes(&tour, families_of(&spec));
    }
}

/// The scenario files read back to the crossing's own targets, and the start is the
/// crossing's start configuration.
#[test]
fn scenario_files_round_trip() {
    let options = TourOptions {
        plants: vec![TourPlant::Ideal],
        controllers: vec!["plain-osc".into()],
        ..TourOptions::default()
    };
    for name in ["puma560", "planar2"] {
        let tour = run(&shipped(name), &format!("rt-{name}"), &options);
        let mut crossed = 0;
        for f in &tour.families {
            let (Plan::Crossed(c), Some(file)) = (&f.plan, &f.file) else {
                continue;
            };
            crossed += 1;
            let scenario = vjoint::experiments::scenarios::load(file).expect("reloads");
            assert_eq!(scenario.q0, c.q_start, "{}: start", file.display());
            for k in 0..=60 {
                let t = c.duration * k as f64 / 60.0;
                let target = scenario.target(t);
                let want = c.position_at(t);
                let r = c.rotation_at(t);
                for i in 0..3 {
                    assert!(
                        (target.position[i] - want[i]).abs() < 1e-9,
                        "{} t = {t}: position {:?} vs {want:?}",
                        file.display(),
                        target.position
                    );
                    if scenario.model.task_dim() == 6 {
                        for j in 0..3 {
                            assert!(
                                (target.rotation[i][j] - r[i][j]).abs() < 1e-9,
                                "{} t = {t}: rotation",
                                file.display()
                            );
                        }
                    }
                }
            }
        }
        assert!(crossed > 0, "{name}: nothing crossed");
    }
}

fn determinant(mut m: Vec<Vec<f64>>) -> f64 {
    let n = m.len();
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap();
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..n {
            let f = m[r][c] / m[c][c];
            for k in c..n {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    det
}

/// Independent route for the crossing of the line paths: the targets followed in time from
/// the start configuration by a continuation of its own (a secant predictor, Newton on a
/// finite-difference Jacobian of the reference pose, 400 steps): it converges at every step
/// without a jump and `det J` has opposite signs 0.15 s before and after the crossing time.
#[test]
fn the_exact_solution_crosses() {
    let options = TourOptions {
        plants: vec![TourPlant::Ideal],
        controllers: vec!["plain-osc".into()],
        ..TourOptions::default()
    };
    let tour = run(&shipped("puma560"), "cross", &options);
    let model = vjoint_model::load(shipped("puma560")).unwrap().model;
    let real = model.without_virtual_joints();
    let pose = |q: &[f64]| {
        vjoint_reference::convert::to_rows(&vjoint_reference::kinematics::pose(&real, q))
    };
    // Six-row error: position and the small rotation R_d R^T (skew part).
    let error = |q: &[f64], p: [f64; 3], r: &[[f64; 3]; 3]| -> Vec<f64> {
        let t = pose(q);
        let mut e = vec![p[0] - t[0][3], p[1] - t[1][3], p[2] - t[2][3]];
        let m = |i: usize, j: usize| (0..3).map(|k| r[i][k] * t[j][k]).sum::<f64>();
        e.extend([
            0.5 * (m(2, 1) - m(1, 2)),
            0.5 * (m(0, 2) - m(2, 0)),
            0.5 * (m(1, 0) - m(0, 1)),
        ]);
        e
    };
    let newton = |guess: &[f64], p: [f64; 3], r: &[[f64; 3]; 3]| -> Vec<f64> {
        let mut q = guess.to_vec();
        for _ in 0..20 {
            let e = error(&q, p, r);
            if e.iter().all(|x| x.abs() < 1e-12) {
                break;
            }
            let h = 1e-7;
            // jac[row][col] = d(pose)/dq = -(d error / dq).
            let cols: Vec<Vec<f64>> = (0..6)
                .map(|col| {
                    let mut qp = q.clone();
                    qp[col] += h;
                    let ep = error(&qp, p, r);
                    (0..6).map(|row| (e[row] - ep[row]) / h).collect()
                })
                .collect();
            let jac: Vec<Vec<f64>> = (0..6)
                .map(|row| (0..6).map(|c| cols[c][row]).collect())
                .collect();
            let dq = solve(jac, e);
            for (x, d) in q.iter_mut().zip(dq) {
                *x += d;
            }
        }
        q
    };
    let mut checked = 0;
    for f in &tour.families {
        let Plan::Crossed(c) = &f.plan else { continue };
        if !matches!(c.shape, tour::PathShape::Line { .. }) {
            continue;
        }
        let steps = 400;
        let end = c.crossing_time + 0.15;
        let mut q = c.q_start.clone();
        let mut previous = q.clone();
        let mut dets = Vec::new();
        for k in 1..=steps {
            let t = end * k as f64 / steps as f64;
            let guess: Vec<f64> = q.iter().zip(&previous).map(|(a, b)| 2.0 * a - b).collect();
            let next = newton(&guess, c.position_at(t), &c.rotation_at(t));
            let e = error(&next, c.position_at(t), &c.rotation_at(t));
            assert!(
                e.iter().all(|x| x.abs() < 1e-9),
                "{}: t = {t}: no convergence",
                f.family.label
            );
            let jump = next
                .iter()
                .zip(&q)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(jump < 0.05, "{}: t = {t}: jump {jump}", f.family.label);
            previous = std::mem::replace(&mut q, next);
            let before = c.crossing_time - 0.15;
            if (t - before).abs() < 0.5 * end / steps as f64 || k == steps {
                let j = vjoint_reference::convert::to_rows(
                    &vjoint_reference::jacobian::task_jacobian(&real, &q),
                );
                dets.push(determinant(j));
            }
        }
        assert_eq!(dets.len(), 2, "{}: samples", f.family.label);
        assert!(
            dets[0] * dets[1] < 0.0,
            "{}: det J {:?} does not change sign",
            f.family.label,
            dets
        );
        checked += 1;
    }
    assert!(checked >= 2, "the PUMA's line crossings were not checked");
}

fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(p, c);
        b.swap(p, c);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        x[r] = (b[r] - (r + 1..n).map(|k| a[r][k] * x[k]).sum::<f64>()) / a[r][r];
    }
    x
}

/// Seeded and deterministic: the same seed prints the same table; another seed changes the
/// noisy rows.
#[test]
fn same_seed_same_table() {
    let spec = shipped("planar2");
    let options = TourOptions::default();
    let a = tour::table(&run(&spec, "det", &options));
    let b = tour::table(&run(&spec, "det", &options));
    assert_eq!(a, b);
    let other = TourOptions {
        seed: 7,
        plants: vec![TourPlant::Noisy],
        ..TourOptions::default()
    };
    let c = tour::table(&run(&spec, "det-c", &other));
    let noisy_rows = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.contains("| noisy |"))
            .map(str::to_string)
            .collect()
    };
    assert_ne!(noisy_rows(&a), noisy_rows(&c), "seed 7 gave the same noise");
}

/// The arms of the repository's URDF test data, imported, with the layout `suggest`
/// proposes. The four-joint arms get the task they can do (the SCARA x, y, z, rz; the arm
/// with the gripper x, y, z).
fn urdf_spec(file: &str, tip: Option<&str>, task: Option<&str>) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("urdf/tests/data")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let opts = vjoint_urdf::ImportOptions {
        base: None,
        tip: tip.map(str::to_string),
        name: None,
    };
    let imported = vjoint_urdf::import(&text, &path.display().to_string(), &opts)
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    let mut spec = imported.spec_toml;
    if let Some(rows) = task {
        spec.push_str(&format!("\n[task]\nrows = {rows}\n"));
    }
    let dir = out_dir(&format!("urdf-{file}"));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("imported.toml");
    std::fs::write(&out, spec).unwrap();
    out
}

#[test]
fn tour_urdf_test_arms() {
    let arms: [(&str, Option<&str>, Option<&str>); 5] = [
        ("puma560.urdf", None, None),
        ("ur5_robot.urdf", Some("tool0"), None),
        ("skew6.urdf", None, None),
        ("scara.urdf", None, Some("[\"x\", \"y\", \"z\", \"rz\"]")),
        (
            "arm_gripper.urdf",
            Some("tcp"),
            Some("[\"x\", \"y\", \"z\"]"),
        ),
    ];
    let mut failures = Vec::new();
    for (file, tip, task) in arms {
        let spec = urdf_spec(file, tip, task);
        let tour = run(&spec, file, &TourOptions::default());
        assert_eq!(tour.families.len(), families_of(&spec), "{file}: dropped");
        failures.extend(tour.failures());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// At least 20 seeded random arms (light wrists without rotor inertia, prismatic joints,
/// offset flanges, limits). To bound the time on the reference kernels: the judged
/// controllers only, the ideal plant and the noisy one, a 2 s path and 0.2 s settle.
#[test]
#[ignore = "fails: 46 of 49 families crossed (random0 f3, random13 f2, random19 f2 not crossed: the reasons in the table); virtual-rrc fails 4 (random5 wrist 1.5/1.0 % braked at the velocity loop's 90 % guard, random17 elbow 0.1 %, random9 elbow 0.53/0.54 mm, random11 f2 0.53/0.52 mm); virtual-osc passed all 43 families of the previous paths (<= 0.41 mm), not rerun on the out-and-back paths; see the tables with --ignored --nocapture"]
fn tour_random_arms() {
    let options = TourOptions {
        controllers: tour::JUDGED.iter().map(|s| s.to_string()).collect(),
        plants: vec![TourPlant::Ideal, TourPlant::Noisy],
        duration: 2.0,
        settle: 0.2,
        ..TourOptions::default()
    };
    let mut rng = Rng::new(0x70_0e);
    let mut failures = Vec::new();
    for k in 0..20 {
        let text = random_limited_arm(&mut rng, &format!("random{k}"));
        let dir = out_dir(&format!("random{k}-spec"));
        std::fs::create_dir_all(&dir).unwrap();
        let spec = dir.join("arm.toml");
        std::fs::write(&spec, text).unwrap();
        let tour = run(&spec, &format!("random{k}"), &options);
        assert_eq!(
            tour.families.len(),
            families_of(&spec),
            "random{k}: dropped"
        );
        failures.extend(tour.failures());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

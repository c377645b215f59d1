//! Scenario files: the shipped ones reproduce the built-in scenarios they replaced (the code
//! that built them is kept here as the independent route), bad files are refused with the
//! file, the field and the problem, and a spec that is not compiled runs on the reference
//! kernels and says so.

use vjoint::experiments::controllers::{self, run_named};
use vjoint::experiments::report::summarize;
use vjoint::experiments::robots::Kernels;
use vjoint::experiments::run::PlantOptions;
use vjoint::experiments::scenarios::{Scenario, shipped};
use vjoint::experiments::trajectory::{Path, TaskPath};
use vjoint_generated::{planar2, puma560};
use vjoint_runtime::{Robot, TaskTarget};

fn rotation(pose: &[[f64; 4]; 4]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        r[i].copy_from_slice(&pose[i][..3]);
    }
    r
}

fn position(pose: &[[f64; 4]; 4]) -> [f64; 3] {
    [pose[0][3], pose[1][3], pose[2][3]]
}

/// The built-in scenarios' inverse kinematics (damped Newton on the plain PUMA's kernels), as
/// it was.
fn puma_ik(p: [f64; 3], r: &[[f64; 3]; 3], guess: [f64; 6]) -> [f64; 6] {
    use vjoint_generated::puma560_plain as plain;
    let mut q = guess;
    for _ in 0..200 {
        let pose = plain::pose(&q);
        let mut e = [0.0; 6];
        for i in 0..3 {
            e[i] = p[i] - pose[i][3];
        }
        let eo = vjoint_runtime::linalg::orientation_error(r, &rotation(&pose));
        e[3..].copy_from_slice(&eo);
        if e.iter().map(|x| x * x).sum::<f64>().sqrt() < 1e-13 {
            break;
        }
        let j = plain::jacobian(&q);
        let mut a = vjoint_runtime::linalg::mat_mat_t(&j);
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1e-8;
        }
        let Ok(f) = vjoint_runtime::linalg::Ldlt::factor(&a, 0.0) else {
            break;
        };
        let y = f.solve(&e);
        let dq = vjoint_runtime::linalg::mat_t_vec(&j, &y);
        for i in 0..6 {
            q[i] += dq[i];
        }
    }
    q
}

/// The built-in scenario as the code before scenario files built it: `(q0, path, rotation)`.
fn built_in(name: &str) -> (Vec<f64>, Path, [[f64; 3]; 3]) {
    match name {
        "wrist" | "yardstick" => {
            let guess = if name == "wrist" {
                [0.0, -0.3, 0.5, 0.0, 0.07, 0.0]
            } else {
                [0.0, -0.3, 0.5, 0.0, 0.9, 0.0]
            };
            let pose0 = puma560::Puma560.pose(&guess);
            let r = vjoint_runtime::linalg::mat3_mul(
                &vjoint_runtime::linalg::rotation_about([1.0, 0.0, 0.0], 0.005),
                &rotation(&pose0),
            );
            let from = position(&pose0);
            let q0 = puma_ik(from, &r, guess);
            let to = [from[0], from[1], from[2] + 0.12];
            let path = Path::Line {
                from,
                to,
                duration: 3.0,
            };
            (q0.to_vec(), path, r)
        }
        "combined" => {
            let (a3, d4) = (-0.0203f64, 0.4331f64);
            let up = [0.0, -std::f64::consts::FRAC_PI_2, d4.atan2(a3), 0.0, 0.0, 0.0];
            let pose = puma560::Puma560.pose(&up);
            let r = rotation(&pose);
            let path = Path::Parabola {
                apex: position(&pose),
                along: [1.0, 0.0, 0.0],
                half_width: 0.2,
                curvature: 1.5,
                duration: 6.0,
            };
            let start = path.sample(0.0).0;
            let q0 = puma_ik(start, &r, [0.0, -1.9, 1.3, 0.0, 0.2, 0.0]);
            (q0.to_vec(), path, r)
        }
        "planar2" => {
            let q0 = [0.3, 1.2];
            let pose = planar2::Planar2.pose(&q0);
            let from = position(&pose);
            let reach = 0.9;
            let rr = (from[0] * from[0] + from[1] * from[1]).sqrt();
            let to = [from[0] * reach / rr, from[1] * reach / rr, 0.0];
            let path = Path::OutAndBack {
                from,
                to,
                duration: 4.0,
            };
            (q0.to_vec(), path, rotation(&pose))
        }
        _ => unreachable!(),
    }
}

#[test]
#[ignore = "prints the literals the shipped files hold"]
fn print_literals() {
    let (a3, d4) = (-0.0203f64, 0.4331f64);
    println!("STRAIGHT_Q3 = {:?}", d4.atan2(a3));
    let Path::OutAndBack { to, .. } = built_in("planar2").1 else {
        unreachable!()
    };
    println!("TO = {to:?}");
}

fn max_error_mm(s: &vjoint::experiments::report::Summary) -> f64 {
    s.max_error_mm.iter().fold(0.0, |a, &b| f64::max(a, b))
}

/// The shipped files give the built-in scenarios: the same start configuration and the same
/// target at every control step.
#[test]
fn shipped_files_reproduce_the_built_in_scenarios() {
    for name in ["wrist", "combined", "planar2", "yardstick"] {
        let s = shipped(name).unwrap();
        let (q0, path, r) = built_in(name);
        assert_eq!(s.q0, q0, "{name}: start configuration");
        assert_eq!(s.settle, 0.5);
        assert_eq!(s.path.duration(), path.duration(), "{name}");
        let steps = (s.duration() / 1e-3).round() as usize;
        let mut worst = 0.0f64;
        for k in 0..steps {
            let t = k as f64 * 1e-3;
            let a = s.target(t);
            let b = path.target(t, r);
            for i in 0..3 {
                worst = worst.max((a.position[i] - b.position[i]).abs());
                for j in 0..3 {
                    worst = worst.max((a.rotation[i][j] - b.rotation[i][j]).abs());
                }
            }
            for i in 0..6 {
                worst = worst.max((a.velocity[i] - b.velocity[i]).abs());
                worst = worst.max((a.acceleration[i] - b.acceleration[i]).abs());
            }
        }
        assert!(worst <= 1e-15, "{name}: targets differ by {worst}");
        assert_eq!(
            s.kernels,
            Kernels::Generated(if name == "planar2" { "planar2" } else { "puma560" })
        );
    }
}

/// File-driven runs equal the built-in runs: every controller, both plants, same max error
/// and peak rate to 1e-12.
#[test]
fn shipped_file_runs_equal_the_built_in_runs() {
    let puma = vjoint_model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/generated/robots/puma560.toml"
    ))
    .unwrap()
    .model;
    let planar = vjoint_model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/generated/robots/planar2.toml"
    ))
    .unwrap()
    .model;
    for name in ["wrist", "combined", "planar2", "yardstick"] {
        let file = shipped(name).unwrap();
        let (q0, path, r) = built_in(name);
        let old = Scenario {
            q0,
            path: TaskPath::constant(path, r),
            ..file.clone()
        };
        for plant in [PlantOptions::IDEAL, PlantOptions::realistic()] {
            for c in controllers::NAMES {
                let (a, b) = if name == "planar2" {
                    (
                        run_named(&planar2::Planar2, &planar, c, &file, plant).unwrap(),
                        run_named(&planar2::Planar2, &planar, c, &old, plant).unwrap(),
                    )
                } else {
                    (
                        run_named(&puma560::Puma560, &puma, c, &file, plant).unwrap(),
                        run_named(&puma560::Puma560, &puma, c, &old, plant).unwrap(),
                    )
                };
                let (sa, sb) = (summarize(&a), summarize(&b));
                assert!(
                    (max_error_mm(&sa) - max_error_mm(&sb)).abs() < 1e-12
                        && (sa.peak_rate_max.0 - sb.peak_rate_max.0).abs() < 1e-12,
                    "{name} {c}: {} vs {} mm",
                    max_error_mm(&sa),
                    max_error_mm(&sb)
                );
                assert_eq!(a.records.len(), b.records.len());
            }
        }
    }
}

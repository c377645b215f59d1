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
use vjoint_runtime::Robot;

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
            let up = [
                0.0,
                -std::f64::consts::FRAC_PI_2,
                d4.atan2(a3),
                0.0,
                0.0,
                0.0,
            ];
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
            Kernels::Generated(if name == "planar2" {
                "planar2"
            } else {
                "puma560"
            })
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

fn tmp(dir: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const PUMA_SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/generated/robots/puma560.toml");

/// A scenario on the PUMA with `body` after the spec line (the wrist start unless `body`
/// has its own `[start]`).
fn puma_scenario(body: &str) -> String {
    format!("spec = {PUMA_SPEC:?}\n{body}")
}

const START: &str = "[start]\nq = [0.0, -0.3, 0.5, 0.0, 0.6, 0.0]\n";
const LINE: &str = "[[path]]\nkind = \"line\"\noffset = [0.0, 0.0, 0.05]\nduration = 1.0\n";

/// The first error of loading `text` as `name.toml` in a fresh folder.
fn load_error(name: &str, text: &str) -> String {
    let d = tmp(&format!("bad-{name}"));
    let f = d.join(format!("{name}.toml"));
    std::fs::write(&f, text).unwrap();
    match vjoint::experiments::scenarios::load(&f) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("{name}.toml")),
                "{name}: names no file: {msg}"
            );
            msg
        }
    }
}

#[test]
fn bad_files_are_refused_with_file_field_and_problem() {
    let cases: Vec<(&str, String, &str)> = vec![
        ("syntax", puma_scenario("settle = = 1\n"), ".toml:2: error:"),
        (
            "unknown-field",
            puma_scenario(&format!("speed = 1.0\n{START}{LINE}")),
            "unknown field `speed`",
        ),
        (
            "unknown-segment-field",
            puma_scenario(&format!("{START}{LINE}radius = 0.1\n")),
            "unknown field `radius`",
        ),
        (
            "short-q",
            puma_scenario(&format!("[start]\nq = [0.0, 0.1]\n{LINE}")),
            "error: start.q: 2 values, but puma560 has 6 real joints",
        ),
        (
            "line-without-target",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"line\"\nduration = 1.0\n"
            )),
            "error: path[0].to: a line segment needs exactly one of to, to_at, offset, to_start",
        ),
        (
            "reach-without-turning-point",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"reach\"\nduration = 1.0\n"
            )),
            "error: path[0].to: a reach segment needs exactly one of to, to_at, offset (its turning point)",
        ),
        (
            "reach-to-start",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"reach\"\nto_start = true\noffset = [0.0, 0.0, 0.01]\nduration = 1.0\n"
            )),
            "error: path[0].to_start: not a field of a reach segment",
        ),
        (
            "field-of-another-kind",
            puma_scenario(&format!("{START}{LINE}angle = 1.0\n")),
            "error: path[0].angle: not a field of a line segment",
        ),
        (
            "duration",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"hold\"\nduration = -1.0\n"
            )),
            "error: path[0].duration: must be a finite number > 0, got -1",
        ),
        (
            "no-path",
            puma_scenario(START),
            "error: path: needs at least one segment",
        ),
        (
            "unknown-kind",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"spiral\"\nduration = 1.0\n"
            )),
            "unknown variant `spiral`",
        ),
        (
            "unknown-controller",
            puma_scenario(&format!("{START}{LINE}[[controllers]]\nname = \"pid\"\n")),
            "error: controllers[0].name: unknown controller \"pid\"",
        ),
        (
            "foreign-gain",
            puma_scenario(&format!(
                "{START}{LINE}[[controllers]]\nname = \"dls\"\nkp = 100.0\n"
            )),
            "error: controllers[0].kp: dls has no such gain (it takes k_rate, velocity_loop, damping)",
        ),
        (
            "integral-on-a-rate-controller",
            puma_scenario(&format!(
                "{START}{LINE}[[controllers]]\nname = \"sdr\"\nintegral = {{ ki = 1.0, max_acceleration = 1.0 }}\n"
            )),
            "error: controllers[0].integral: sdr has no integral term",
        ),
        (
            "model-error",
            puma_scenario(&format!(
                "{START}{LINE}[plant]\nmodel_error = {{ mass = 1.5, seeds = [1] }}\n"
            )),
            "error: plant.model_error.mass: must be >= 0 and < 1, got 1.5",
        ),
        (
            "missing-spec",
            format!("spec = \"nowhere.toml\"\n{START}{LINE}"),
            "error: spec: the spec",
        ),
        (
            "parabola-gap",
            puma_scenario(&format!(
                "{START}{LINE}[[path]]\nkind = \"parabola\"\napex = [0.3, 0.1, 0.9]\nalong = [1.0, 0.0, 0.0]\nhalf_width = 0.1\ncurvature = 1.0\nduration = 1.0\n"
            )),
            "error: path[1]: the parabola starts at",
        ),
        (
            "unreachable-start",
            puma_scenario(&format!(
                "{START}[[path]]\nkind = \"parabola\"\napex = [3.0, 0.0, 0.5]\nalong = [1.0, 0.0, 0.0]\nhalf_width = 0.1\ncurvature = 1.0\nduration = 1.0\n"
            )),
            "error: start.q: no configuration near q reaches the start pose",
        ),
        (
            "orientation-on-a-planar-arm",
            format!(
                "spec = {:?}\n[start]\nq = [0.3, 1.2]\n[[path]]\nkind = \"hold\"\nduration = 1.0\nrpy = [0.0, 0.0, 0.1]\n",
                concat!(env!("CARGO_MANIFEST_DIR"), "/generated/robots/planar2.toml")
            ),
            "error: path[0]: planar2's task has no orientation rows (x, y)",
        ),
    ];
    for (name, text, expected) in cases {
        let msg = load_error(name, &text);
        assert!(msg.contains(expected), "{name}: {msg}");
    }
    // Every problem of a file at once, one line each.
    let msg = load_error(
        "several",
        &puma_scenario(
            "settle = -1.0\n[start]\nq = [0.0]\n[[path]]\nkind = \"hold\"\nduration = 0.0\n",
        ),
    );
    assert_eq!(msg.lines().count(), 3, "{msg}");
    // The command line: exit status 2 and the message, no panic.
    let d = tmp("bad-cli");
    let f = d.join("cli.toml");
    std::fs::write(&f, puma_scenario(&format!("{START}{LINE}speed = 1\n"))).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .arg("simulate")
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cli.toml:") && err.contains("unknown field `speed`"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// Write a copy of the shipped PUMA spec with `edit` applied, and a wrist-like scenario on
/// it; returns the scenario file.
fn copied_puma(dir: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let d = tmp(dir);
    let spec = edit(std::fs::read_to_string(PUMA_SPEC).unwrap());
    std::fs::write(d.join("arm.toml"), spec).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/scenarios/wrist.toml"
    ))
    .unwrap()
    .replace("../../generated/robots/puma560.toml", "arm.toml")
    .replace("name = \"wrist\"", "name = \"copy\"");
    let f = d.join("copy.toml");
    std::fs::write(&f, text).unwrap();
    f
}

/// The same spec under another name is not compiled: it runs on the reference kernels and
/// gives the generated kernels' run (an independent route to the same numbers).
#[test]
fn an_uncompiled_spec_runs_on_the_reference_kernels_with_the_same_result() {
    let f = copied_puma("renamed", |s| {
        s.replace("name = \"puma560\"", "name = \"puma560_copy\"")
    });
    let copy = vjoint::experiments::scenarios::load(&f).unwrap();
    assert_eq!(copy.kernels, Kernels::Reference);
    let wrist = shipped("wrist").unwrap();
    for (a, b) in copy.q0.iter().zip(&wrist.q0) {
        assert!((a - b).abs() < 1e-12, "{:?} vs {:?}", copy.q0, wrist.q0);
    }
    let specs = [controllers::ControllerSpec::named("virtual-osc")];
    let (runs, k) = controllers::run_specs(&copy, &specs, &[PlantOptions::IDEAL]).unwrap();
    assert_eq!(k, Kernels::Reference);
    let (gen_runs, gk) = controllers::run_specs(&wrist, &specs, &[PlantOptions::IDEAL]).unwrap();
    assert_eq!(gk, Kernels::Generated("puma560"));
    let (a, b) = (summarize(&runs[0]), summarize(&gen_runs[0]));
    assert!(a.completed && b.completed);
    assert!(
        (max_error_mm(&a) - max_error_mm(&b)).abs() < 1e-6,
        "{} vs {} mm",
        max_error_mm(&a),
        max_error_mm(&b)
    );
    for (x, y) in a.peak_rate.iter().zip(&b.peak_rate) {
        assert!(
            (x - y).abs() < 1e-6,
            "{:?} vs {:?}",
            a.peak_rate,
            b.peak_rate
        );
    }
}

/// A spec with a changed mass is not the compiled PUMA although it has its name: it runs on
/// the reference kernels, and `vjoint simulate` says so.
#[test]
fn a_changed_spec_runs_on_the_reference_kernels_and_says_so() {
    let f = copied_puma("heavier", |s| s.replacen("mass = 17.4", "mass = 19.0", 1));
    let s = vjoint::experiments::scenarios::load(&f).unwrap();
    assert_eq!(s.model.name, "puma560");
    assert_eq!(s.kernels, Kernels::Reference);
    assert!(
        s.description.contains("on the reference kernels"),
        "{}",
        s.description
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .arg("simulate")
        .arg(&f)
        .args(["--controller", "virtual-osc", "--plant", "ideal"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(
            "is not among the compiled robots: the controllers run on the reference kernels"
        ),
        "{out}"
    );
    let row = out.lines().find(|l| l.starts_with("copy ")).unwrap();
    assert!(row.ends_with("completed"), "{row}");
}

/// Dimensions the reference kernels are not built for: a clear error, exit status 2.
#[test]
fn a_spec_of_unsupported_dimensions_is_refused() {
    let d = tmp("four-links");
    let mut spec =
        String::from("name = \"planar4\"\ndh = \"standard\"\ngravity = [0.0, -9.81, 0.0]\n");
    for k in 1..=4 {
        spec.push_str(&format!(
            "[[joints]]\nname = \"q{k}\"\nkind = \"revolute\"\na = 0.3\n[joints.link]\nmass = 1.0\ncom = [-0.15, 0.0, 0.0]\ninertia = {{ yy = 0.0075, zz = 0.0075 }}\n"
        ));
    }
    spec.push_str("[control_point]\nframe = \"q4\"\n[task]\nrows = [\"x\", \"y\"]\n");
    std::fs::write(d.join("planar4.toml"), spec).unwrap();
    let f = d.join("reach.toml");
    std::fs::write(
        &f,
        "spec = \"planar4.toml\"\n[start]\nq = [0.3, 0.5, 0.5, 0.5]\n[[path]]\nkind = \"hold\"\nduration = 1.0\n",
    )
    .unwrap();
    let e = vjoint::experiments::scenarios::load(&f)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("reach.toml: error: spec: planar4 is not among the compiled robots")
            && e.contains("(2, 2, 2), (2, 3, 2)")
            && e.contains("it has (4, 4, 2)"),
        "{e}"
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .arg("simulate")
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{o:?}");
}

/// The commented example loads, and its features do what they say: a segment's turn, an arc
/// back to its start height, gain overrides, model error per seed.
#[test]
fn the_example_file_loads_and_means_what_it_says() {
    let s = vjoint::experiments::scenarios::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/scenarios/example.toml"
    ))
    .unwrap();
    assert_eq!(s.path.segments.len(), 4);
    let names: Vec<&str> = s.controllers.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["virtual-osc", "plain-osc", "dls-adaptive"]);
    assert_eq!(s.controllers[2].gains.lambda_max, Some(0.1));
    assert!(s.controllers[0].gains.integral.is_some());
    let errors = s.plant.model_errors();
    assert_eq!(errors.iter().map(|e| e.seed).collect::<Vec<_>>(), [1, 2]);
    assert_eq!(errors[0].rotor_inertia, 0.1);
    // The path ends where it started (to_start), turned 0.2 rad about z by the arc segment.
    let start = s.target(0.0);
    let end = s.target(s.duration());
    for i in 0..3 {
        assert!((start.position[i] - end.position[i]).abs() < 1e-15);
    }
    let e = vjoint_runtime::linalg::orientation_error(&end.rotation, &start.rotation);
    assert!(
        (e[2] - 0.2).abs() < 1e-12 && e[0].abs() < 1e-12 && e[1].abs() < 1e-12,
        "{e:?}"
    );
    // Half a turn of the arc about x through a centre 5 cm above: 10 cm higher at its end.
    let after_arc = s.target(3.0).position;
    let after_line = s.target(1.0).position;
    assert!((after_arc[2] - after_line[2] - 0.1).abs() < 1e-12);
    assert!((after_arc[1] - after_line[1]).abs() < 1e-12);
}

/// `[plant] model_error` and a controller's `integral` reach the run: one plant per seed
/// (different plants, the seed recorded), and on the yardstick the integral term takes the
/// steady offset that model error leaves (RMS error at most half of the run without it).
#[test]
fn model_error_and_the_integral_term_reach_the_runs() {
    let d = tmp("integral");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/scenarios/yardstick.toml"
    ))
    .unwrap()
    .replace("../../generated/robots/puma560.toml", PUMA_SPEC);
    let plant = "[plant]\nruns = \"realistic\"\nnoise = { q_std = 0.0, qd_std = 0.0 }\ndelay_steps = 0\nfriction = 0.0\nmodel_error = { mass = 0.1, inertia = 0.1, com = 0.005, rotor = 0.1, seeds = [1, 2, 3] }\n";
    let mut rms = Vec::new();
    for integral in ["", "integral = { ki = 2000.0, max_acceleration = 2.0 }\n"] {
        let f = d.join("y.toml");
        std::fs::write(
            &f,
            // The gains this integral gain was chosen for (plain-osc's; virtual-osc's own
            // bandwidth is four times higher, and its offset under model error smaller).
            format!(
                "{base}\n[[controllers]]\nname = \"virtual-osc\"\nkp = 400.0\nkv = 40.0\n{integral}{plant}"
            ),
        )
        .unwrap();
        let s = vjoint::experiments::scenarios::load(&f).unwrap();
        let plants: Vec<PlantOptions> = s
            .plant
            .model_errors()
            .into_iter()
            .map(|e| s.plant.realistic.with_model_error(e))
            .collect();
        assert!(
            plants
                .iter()
                .all(|p| p.noise.is_none() && p.delay_steps == 0)
        );
        let (runs, _) = controllers::run_specs(&s, &s.controllers, &plants).unwrap();
        let seeds: Vec<u64> = runs.iter().map(|r| r.model_error.unwrap().seed).collect();
        assert_eq!(seeds, [1, 2, 3]);
        let r: Vec<f64> = runs
            .iter()
            .map(|r| {
                let s = summarize(r);
                assert!(s.completed, "{}", s.status);
                s.rms_error_mm.iter().map(|x| x * x).sum::<f64>().sqrt()
            })
            .collect();
        assert!(r[0] != r[1] && r[1] != r[2], "{r:?}");
        rms.push(r);
    }
    for (k, (with, without)) in rms[1].iter().zip(&rms[0]).enumerate() {
        assert!(
            *with < 0.5 * without,
            "seed {}: {with} vs {without} mm",
            k + 1
        );
    }
}

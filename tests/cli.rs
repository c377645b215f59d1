//! The `vjoint` program end to end: exit codes, one-line errors, and `eval` through the
//! generated kernels agreeing with `eval` through the reference.

mod cli_support;
use cli_support::{scratch, stderr, stdout, vjoint};

use std::path::Path;

fn robot(name: &str) -> String {
    format!("generated/robots/{name}.toml")
}

#[test]
fn check_accepts_the_shipped_robots() {
    for r in ["puma560", "puma560_plain", "planar2"] {
        let o = vjoint(&["check", &robot(r)]);
        assert!(o.status.success(), "{r}: {}", stderr(&o));
        assert!(stdout(&o).contains(&format!("{r} (")), "{}", stdout(&o));
    }
    let o = vjoint(&["check", &robot("puma560")]);
    let out = stdout(&o);
    assert!(out.contains("6 real + 4 virtual"), "{out}");
}

#[test]
fn check_rejects_a_bad_spec_with_exit_2_and_one_line_per_problem() {
    let src = std::fs::read_to_string(robot("planar2"))
        .unwrap()
        .replacen("mass = 1.0", "mass = -1.0", 1)
        .replacen("after = \"q2\"", "after = \"q7\"", 1);
    let p = scratch("bad.toml", &src);
    let o = vjoint(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains(": error: ")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("joints[0].link.mass: must be >= 0"))
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("virtual_joints[0].after: names no joint"))
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn malformed_and_missing_files_exit_2() {
    let p = scratch("broken.toml", "name = \"x\"\ndh = [\n");
    let o = vjoint(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("broken.toml:"), "{}", stderr(&o));
    let o = vjoint(&["eval", "no/such/robot.toml", "--q", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read"));
}

#[test]
fn eval_rejects_bad_joint_vectors() {
    let o = vjoint(&["eval", &robot("puma560"), "--q", "0,0,0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected 6 values"), "{}", stderr(&o));
    let o = vjoint(&["eval", &robot("planar2"), "--q", "0,abc"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a number"));
    let o = vjoint(&["eval", &robot("planar2"), "--q", "0,nan"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("finite"));
}

#[test]
fn generated_backend_refuses_unknown_or_modified_robots() {
    let src = std::fs::read_to_string(robot("planar2")).unwrap().replacen(
        "name = \"planar2\"",
        "name = \"myarm\"",
        1,
    );
    let p = scratch("myarm.toml", &src);
    let o = vjoint(&[
        "eval",
        p.to_str().unwrap(),
        "--q",
        "0,0",
        "--backend",
        "generated",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no generated kernels"),
        "{}",
        stderr(&o)
    );
    // Same name, different virtual joint: the fingerprint catches it.
    let src = std::fs::read_to_string(robot("planar2")).unwrap().replacen(
        "stiffness = 20000.0",
        "stiffness = 30000.0",
        1,
    );
    let p = scratch("planar2.toml", &src);
    let o = vjoint(&[
        "eval",
        p.to_str().unwrap(),
        "--q",
        "0,0",
        "--backend",
        "generated",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("different spec"), "{}", stderr(&o));
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = vjoint(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("eval --json prints one JSON object")
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Number(n) => vec![n.as_f64().unwrap()],
        serde_json::Value::Array(a) => a.iter().flat_map(numbers).collect(),
        _ => vec![],
    }
}

#[test]
fn eval_generated_equals_eval_reference() {
    let cases = [
        (
            "puma560",
            "0.1,-0.7,1.2,0.4,0.9,-0.3",
            "0.5,-0.2,0.3,1.0,-0.8,0.4",
        ),
        (
            "puma560_plain",
            "0.1,-0.7,1.2,0.4,0.9,-0.3",
            "0.5,-0.2,0.3,1.0,-0.8,0.4",
        ),
        ("planar2", "0.4,1.1", "0.7,-0.5"),
        // The wrist singularity of the plain arm: Lambda is null on both sides.
        ("puma560_plain", "0.1,-0.7,1.2,0.4,0,-0.3", "0,0,0,0,0,0"),
    ];
    for (r, q, qd) in cases {
        let spec = robot(r);
        let a = json(&["eval", &spec, "--q", q, "--qd", qd, "--json"]);
        let b = json(&[
            "eval",
            &spec,
            "--q",
            q,
            "--qd",
            qd,
            "--json",
            "--backend",
            "generated",
        ]);
        assert_eq!(a["backend"], "reference");
        assert_eq!(b["backend"], "generated");
        assert_eq!(a["joints"], b["joints"]);
        for key in [
            "pose",
            "jacobian",
            "mass",
            "gravity",
            "bias",
            "jdot_qdot",
            "lambda",
        ] {
            assert_eq!(a[key].is_null(), b[key].is_null(), "{r} {key}");
            let (x, y) = (numbers(&a[key]), numbers(&b[key]));
            assert_eq!(x.len(), y.len(), "{r} {key}");
            let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).abs() <= 1e-10 * scale, "{r} {key}: {u} vs {v}");
            }
        }
    }
    let a = json(&["eval", &robot("puma560"), "--q", "0,0,0,0,0,0", "--json"]);
    assert_eq!(a["joints"][7]["name"], "v4");
    assert_eq!(a["joints"][7]["virtual"], true);
    assert_eq!(a["joints"][7]["kind"], "revolute");
    assert_eq!(a["jacobian"].as_array().unwrap().len(), 6);
    assert_eq!(a["jacobian"][0].as_array().unwrap().len(), 10);
}

#[test]
fn generate_writes_the_library_output() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("planar2.rs");
    let o = vjoint(&["generate", &robot("planar2"), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("// Generated by vjoint-codegen"));
    assert!(text.contains("pub fn operational_space_inertia"));
    assert!(stderr(&o).contains("mass_matrix"), "op counts on stderr");
}

#[test]
fn generate_names_the_kernel_crate_and_refuses_a_bad_kernel_path() {
    let o = vjoint(&["generate", &robot("planar2")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("impl ::vjoint_kernel::Robot<N_REAL, DOF, TASK_DIM> for Planar2"));
    assert!(
        !text.contains("vjoint_runtime"),
        "generated code never names the runtime"
    );

    let o = vjoint(&[
        "generate",
        &robot("planar2"),
        "--kernel-path",
        "not a path!",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("planar2.toml: error: kernel path"), "{err}");
}

#[test]
fn help_documents_each_subcommand_with_an_example() {
    for sub in ["check", "eval", "generate"] {
        let o = vjoint(&[sub, "--help"]);
        assert!(o.status.success());
        assert!(
            stdout(&o).contains("Example: vjoint"),
            "{sub}: {}",
            stdout(&o)
        );
    }
}

/// `vjoint export --mjcf`: the file holds one joint per real joint and no virtual joint; a
/// missing spec and an unwritable output are one line and exit 2.
#[test]
fn export_writes_the_real_arm_as_mjcf() {
    let out = scratch("puma560.xml", "");
    let o = vjoint(&["export", &robot("puma560"), "--mjcf", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let xml = std::fs::read_to_string(&out).unwrap();
    assert_eq!(xml.matches("<joint name=").count(), 6);
    assert!(!xml.contains("name=\"v1\""));
    let o = vjoint(&["export", "no/such.toml", "--mjcf", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim().lines().count(), 1, "{}", stderr(&o));
    let o = vjoint(&["export", &robot("puma560"), "--mjcf", "/no/such/dir/x.xml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
}

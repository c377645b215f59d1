//! Physically invalid but well-formed specs through `vjoint check`, end to end (issue 7): each
//! is reported as an error (exit 2) or a warning (exit 0) on one line that names the file, the
//! field and what to change.
//! - a link mass of 1e300 (error), a gravity of 1.8e308 (error: found by the mutation fuzzer);
//! - an indefinite inertia tensor (error);
//! - a virtual joint whose axis is parallel to, and through, a real joint's axis, so its column
//!   duplicates the real one everywhere (warning: useless);
//! - a virtual layout that does not restore rank at the arm's position singularities
//!   (warning: the lost direction and what to add).

mod cli_support;
use cli_support::scratch;

use std::path::Path;
use std::process::{Command, Output};

fn spec(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("generated/robots/{name}.toml")),
    )
    .unwrap()
}

/// Replace exactly one occurrence.
fn mutate(src: &str, from: &str, to: &str) -> String {
    assert_eq!(src.matches(from).count(), 1, "{from:?} occurs once");
    src.replacen(from, to, 1)
}

fn check(name: &str, content: &str) -> (Output, String, String) {
    let p = scratch(name, content);
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(["check", p.to_str().unwrap()])
        .output()
        .expect("run vjoint");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    (o, out, err)
}

/// Exit 2, and one stderr line `FILE:LINE: error: FIELD: ...` containing every fragment.
fn rejected(name: &str, content: &str, fragments: &[&str]) {
    let (o, _, err) = check(name, content);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert!(!lines.is_empty());
    for l in &lines {
        assert!(l.contains(name), "{name}: every line names the file: {l}");
    }
    assert!(
        lines
            .iter()
            .any(|l| l.contains(": error: ") && fragments.iter().all(|f| l.contains(f))),
        "{name}: no error line with {fragments:?}:\n{err}"
    );
}

/// Exit 0, and one stderr warning line containing every fragment.
fn warned(name: &str, content: &str, fragments: &[&str]) -> String {
    let (o, out, err) = check(name, content);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{name}: a warning is not a rejection: {err}"
    );
    assert!(
        err.lines().any(|l| l.contains(name)
            && l.contains(": warning: ")
            && fragments.iter().all(|f| l.contains(f))),
        "{name}: no warning line with {fragments:?}:\n{err}"
    );
    out
}

#[test]
fn unphysical_magnitudes_are_errors() {
    rejected(
        "heavy.toml",
        &mutate(&spec("puma560_plain"), "mass = 17.4", "mass = 1e300"),
        &[
            "joints[1].link.mass",
            "not a physical link mass",
            "check the units",
        ],
    );
    rejected(
        "gravity.toml",
        &mutate(
            &spec("planar2"),
            "gravity = [0.0, -9.81, 0.0]",
            "gravity = [1.7976931348623157e308, -9.81, 0.0]",
        ),
        &["gravity", "not a physical gravity", "check the units"],
    );
}

#[test]
fn an_indefinite_inertia_is_an_error() {
    rejected(
        "indefinite.toml",
        &mutate(
            &spec("puma560_plain"),
            "inertia = { xx = 0.066, yy = 0.0125, zz = 0.066 }",
            "inertia = { xx = 0.066, yy = 0.0125, zz = 0.066, xy = 0.05 }",
        ),
        &["joints[2].link.inertia", "positive semi-definite"],
    );
}

#[test]
fn a_virtual_joint_parallel_to_a_real_axis_is_a_warning() {
    // Revolute about the base z axis through the origin: exactly joint 1's axis.
    let src = mutate(
        &spec("puma560"),
        "[control_point]",
        "[[virtual_joints]]\nname = \"vz\"\nkind = \"revolute\"\nafter = \"base\"\naxis = [0.0, 0.0, 1.0]\ninertia = 1.0\nstiffness = 10.0\n\n[control_point]",
    );
    warned(
        "parallel.toml",
        &src,
        &["vz", "same Jacobian column as q1", "move it"],
    );
}

#[test]
fn a_layout_that_does_not_restore_rank_is_a_warning() {
    // Only the wrist's virtual joint v4: the elbow and head singularities stay uncovered.
    let mut src = spec("puma560");
    for name in ["v1", "v2", "v3"] {
        let start = src
            .find(&format!("[[virtual_joints]]\nname = \"{name}\""))
            .unwrap_or_else(|| panic!("{name} table"));
        let end = start + 1 + src[start + 1..].find("\n[").unwrap();
        src.replace_range(start..end, "");
    }
    let out = warned(
        "uncovered.toml",
        &src,
        &[
            "do not restore rank",
            "lost task direction",
            "add a virtual joint along it",
        ],
    );
    assert!(out.contains("NOT covered"), "{out}");
}

//! `placement = "urdf"`: every rule of the URDF-style joint placements and the control point's
//! orientation, one defect per spec, and the typed model a good spec gives.

use vjoint_model::{
    Attachment, DhConvention, JointPlacement, Placement, from_toml_str, rpy_matrix,
};

const GOOD: &str = r#"name = "two"
placement = "urdf"

[[joints]]
name = "j1"
kind = "revolute"
origin = { xyz = [0.0, 0.0, 0.1], rpy = [0.0, 0.0, 0.0] }
axis = [0.0, 0.0, 1.0]
[joints.link]
mass = 1.0
com = [0.0, 0.0, 0.05]

[[joints]]
name = "j2"
kind = "prismatic"
origin = { xyz = [0.3, 0.0, 0.0], rpy = [1.5707963267948966, 0.0, 0.2] }
axis = [0.0, 2.0, 0.0]
[joints.link]
mass = 0.5

[control_point]
frame = "j2"
offset = [0.0, 0.1, 0.0]
rpy = [0.0, 0.0, 0.5]
"#;

fn mutate(src: &str, from: &str, to: &str) -> String {
    assert_eq!(
        src.matches(from).count(),
        1,
        "pattern {from:?} must occur once"
    );
    src.replacen(from, to, 1)
}

/// Rejected, with one line holding every fragment; every line names the file, one per problem.
fn rejects(src: &str, fragments: &[&str]) {
    let err = from_toml_str(src, "bad.toml").expect_err("spec must be rejected");
    let lines: Vec<String> = err.errors.iter().map(|d| d.to_string()).collect();
    assert!(
        lines
            .iter()
            .any(|l| fragments.iter().all(|f| l.contains(f))),
        "no error line contains all of {fragments:?}; got:\n{}",
        lines.join("\n")
    );
    for l in &lines {
        assert!(l.starts_with("bad.toml"), "names the file: {l}");
        assert!(!l.contains('\n'), "one line per problem: {l:?}");
    }
}

#[test]
fn a_good_urdf_spec_gives_typed_placements() {
    let m = from_toml_str(GOOD, "good.toml").unwrap().model;
    assert_eq!(m.placement, Placement::Urdf);
    assert_eq!(m.dh(), None);
    let JointPlacement::Urdf(p) = m.joints[1].placement else {
        panic!("urdf placement expected")
    };
    assert_eq!(p.xyz, [0.3, 0.0, 0.0]);
    assert_eq!(p.rpy, [std::f64::consts::FRAC_PI_2, 0.0, 0.2]);
    assert_eq!(p.axis, [0.0, 1.0, 0.0], "normalised on load");
    assert_eq!(m.control_point.frame, Attachment::Joint(1));
    assert_eq!(m.control_point.rpy, [0.0, 0.0, 0.5]);
}

#[test]
fn rpy_matrix_is_rz_ry_rx() {
    // Rz(y) Ry(p) Rx(r) applied to e_x, by hand: (cy cp, sy cp, -sp).
    let (r, p, y) = (0.3f64, -0.7f64, 1.1f64);
    let m = rpy_matrix([r, p, y]);
    let col0 = [m[0][0], m[1][0], m[2][0]];
    let want = [y.cos() * p.cos(), y.sin() * p.cos(), -p.sin()];
    for k in 0..3 {
        assert!((col0[k] - want[k]).abs() < 1e-15);
    }
    // Roll alone turns e_y into (0, cos r, sin r).
    let m = rpy_matrix([r, 0.0, 0.0]);
    assert!((m[1][1] - r.cos()).abs() < 1e-15 && (m[2][1] - r.sin()).abs() < 1e-15);
}

#[test]
fn dh_and_placement_together_are_refused() {
    let src = mutate(
        GOOD,
        "placement = \"urdf\"\n",
        "placement = \"urdf\"\ndh = \"modified\"\n",
    );
    rejects(&src, &["placement", "both given"]);
}

#[test]
fn unknown_placement_keyword_is_refused() {
    let src = mutate(GOOD, "placement = \"urdf\"", "placement = \"sdf\"");
    rejects(&src, &["unknown variant", "sdf"]);
}

#[test]
fn urdf_joint_needs_origin() {
    let src = mutate(
        GOOD,
        "origin = { xyz = [0.0, 0.0, 0.1], rpy = [0.0, 0.0, 0.0] }\n",
        "",
    );
    rejects(&src, &["joints[0].origin", "missing field"]);
}

#[test]
fn urdf_joint_needs_axis() {
    let src = mutate(GOOD, "axis = [0.0, 0.0, 1.0]\n", "");
    rejects(&src, &["bad.toml:", "joints[0].axis", "missing field"]);
}

#[test]
fn urdf_joint_refuses_every_dh_field() {
    for field in ["a", "alpha", "d", "theta"] {
        let src = mutate(
            GOOD,
            "axis = [0.0, 0.0, 1.0]\n",
            &format!("axis = [0.0, 0.0, 1.0]\n{field} = 0.1\n"),
        );
        rejects(
            &src,
            &[&format!("joints[0].{field}:"), "DH field", "origin"],
        );
    }
}

#[test]
fn dh_joint_refuses_origin_and_axis() {
    let puma = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../generated/robots/puma560_plain.toml"
    ))
    .unwrap();
    for (field, text) in [
        ("origin", "origin = { xyz = [0.0, 0.0, 0.0] }"),
        ("axis", "axis = [0.0, 0.0, 1.0]"),
    ] {
        let src = mutate(
            &puma,
            "kind = \"revolute\"\na = 0.4318",
            &format!("kind = \"revolute\"\n{text}\na = 0.4318"),
        );
        rejects(
            &src,
            &[
                &format!("joints[2].{field}:"),
                "only for placement = \"urdf\"",
            ],
        );
    }
    // control_point.rpy is allowed for DH specs too.
    let src = mutate(
        &puma,
        "[control_point]\n",
        "[control_point]\nrpy = [0.1, 0.2, 0.3]\n",
    );
    let m = from_toml_str(&src, "ok.toml").unwrap().model;
    assert_eq!(m.placement, Placement::Dh(DhConvention::Modified));
    assert_eq!(m.control_point.rpy, [0.1, 0.2, 0.3]);
}

#[test]
fn origin_must_be_finite() {
    let src = mutate(GOOD, "xyz = [0.0, 0.0, 0.1]", "xyz = [0.0, nan, 0.1]");
    rejects(&src, &["joints[0].origin.xyz", "finite"]);
    let src = mutate(GOOD, "rpy = [0.0, 0.0, 0.0] }", "rpy = [0.0, inf, 0.0] }");
    rejects(&src, &["joints[0].origin.rpy", "finite"]);
}

#[test]
fn origin_must_be_a_physical_length() {
    let src = mutate(GOOD, "xyz = [0.3, 0.0, 0.0]", "xyz = [3000.0, 0.0, 0.0]");
    rejects(&src, &["joints[1].origin.xyz", "not a physical length"]);
}

#[test]
fn axis_must_be_finite_and_non_zero() {
    let src = mutate(GOOD, "axis = [0.0, 2.0, 0.0]", "axis = [0.0, 0.0, 0.0]");
    rejects(&src, &["joints[1].axis", "zero axis"]);
    let src = mutate(GOOD, "axis = [0.0, 2.0, 0.0]", "axis = [0.0, -inf, 0.0]");
    rejects(&src, &["joints[1].axis", "finite"]);
}

#[test]
fn control_point_rpy_must_be_finite() {
    let src = mutate(GOOD, "rpy = [0.0, 0.0, 0.5]", "rpy = [0.0, nan, 0.5]");
    rejects(&src, &["control_point.rpy", "finite"]);
}

#[test]
fn origin_refuses_unknown_keys() {
    let src = mutate(
        GOOD,
        "rpy = [0.0, 0.0, 0.0] }",
        "rpy = [0.0, 0.0, 0.0], quat = 1 }",
    );
    rejects(&src, &["unknown field", "quat"]);
}

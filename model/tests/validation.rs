//! Every validation rule, triggered from a spec file with one defect, and its message checked
//! for the field, the line and what is wrong. The shipped specs must pass cleanly.

use vjoint_model::{Attachment, ChainJoint, JointKind, Severity, TwistRow, from_toml_str, load};

fn robots() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots")
}

fn plain_src() -> String {
    std::fs::read_to_string(robots().join("puma560_plain.toml")).unwrap()
}

fn planar_src() -> String {
    std::fs::read_to_string(robots().join("planar2.toml")).unwrap()
}

/// Replace exactly one occurrence (the test itself must not silently do nothing).
fn mutate(src: &str, from: &str, to: &str) -> String {
    assert_eq!(
        src.matches(from).count(),
        1,
        "pattern {from:?} must occur once"
    );
    src.replacen(from, to, 1)
}

/// The spec must be rejected with an error whose rendered line contains every fragment.
fn rejects(src: &str, fragments: &[&str]) -> Vec<String> {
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
    lines
}

fn line_of(src: &str, needle: &str) -> usize {
    src.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn shipped_specs_are_valid() {
    for (file, n, v, m) in [
        ("puma560.toml", 6, 4, 6),
        ("puma560_plain.toml", 6, 0, 6),
        ("planar2.toml", 2, 1, 2),
        ("ur5e.toml", 6, 3, 6),
        ("ur5e_plain.toml", 6, 0, 6),
        ("panda.toml", 7, 2, 6),
        ("panda_plain.toml", 7, 0, 6),
    ] {
        let checked = load(robots().join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let model = checked.model;
        assert_eq!(
            (model.n_real(), model.n_virtual(), model.task_dim()),
            (n, v, m)
        );
        // The only warning the PUMA may raise is link 1's triangle inequality.
        for w in &checked.warnings {
            assert!(
                w.field == "joints[0].link.inertia" && w.message.contains("triangle"),
                "{file}: unexpected warning {w}"
            );
        }
    }
}

#[test]
fn puma_chain_is_the_papers_ten_joint_mechanism() {
    let model = load(robots().join("puma560.toml")).unwrap().model;
    let names: Vec<&str> = model.chain.iter().map(|&j| model.joint_name(j)).collect();
    assert_eq!(
        names,
        ["v1", "v2", "v3", "q1", "q2", "q3", "q4", "v4", "q5", "q6"]
    );
    assert_eq!(model.chain[7], ChainJoint::Virtual(3));
    let v4 = &model.virtual_joints[3];
    assert_eq!(v4.after, Attachment::Joint(3));
    assert_eq!(v4.kind, JointKind::Revolute);
    assert_eq!(v4.axis, [1.0, 0.0, 0.0]);
    assert_eq!(model.control_point.frame, Attachment::Joint(5));
    assert_eq!(model.task_rows, TwistRow::ALL.to_vec());
    // Default damping is critical: 2 sqrt(k m).
    assert!((v4.damping - 2.0 * (10000.0f64 * 1.0).sqrt()).abs() < 1e-12);
    // Rotor inertia as Jm G^2.
    assert!((model.joints[0].rotor_inertia - 291e-6 * 62.6111f64.powi(2)).abs() < 1e-12);
}

#[test]
fn puma_link1_triangle_inequality_is_a_warning_not_an_error() {
    let checked = load(robots().join("puma560_plain.toml")).unwrap();
    let w = &checked.warnings[0];
    assert_eq!(w.severity, Severity::Warning);
    assert!(w.to_string().contains("joints[0].link.inertia"));
    assert!(w.to_string().contains("triangle inequality"));
}

#[test]
fn malformed_toml_names_the_line() {
    let src = mutate(&plain_src(), "d = 0.2435", "d = 0.2435 0.1");
    let lines = rejects(&src, &["bad.toml:"]);
    let want = format!("bad.toml:{}:", line_of(&src, "d = 0.2435 0.1"));
    assert!(lines[0].starts_with(&want), "{} vs {want}", lines[0]);
}

#[test]
fn unknown_field_is_an_error() {
    let src = mutate(&plain_src(), "d = 0.2435", "d = 0.2435\nlenght = 2.0");
    let lines = rejects(&src, &["unknown field", "lenght"]);
    let want = format!("bad.toml:{}:", line_of(&src, "lenght"));
    assert!(lines[0].starts_with(&want), "{} vs {want}", lines[0]);
}

#[test]
fn unknown_field_in_link_is_an_error() {
    let src = mutate(&plain_src(), "mass = 17.4", "mass = 17.4\ncolour = 1");
    rejects(&src, &["unknown field", "colour"]);
}

#[test]
fn missing_field_is_an_error() {
    let src = mutate(
        &plain_src(),
        "kind = \"revolute\"\na = 0.4318",
        "a = 0.4318",
    );
    rejects(&src, &["missing field", "kind"]);
    let src = mutate(&plain_src(), "dh = \"modified\"\n", "");
    rejects(&src, &["missing field", "dh"]);
}

#[test]
fn unknown_keyword_is_an_error() {
    let src = mutate(&plain_src(), "dh = \"modified\"", "dh = \"craig\"");
    rejects(&src, &["craig"]);
    let src = mutate(
        &plain_src(),
        "kind = \"revolute\"\na = 0.4318",
        "kind = \"spherical\"\na = 0.4318",
    );
    rejects(&src, &["spherical"]);
}

#[test]
fn non_finite_numbers_are_errors() {
    let src = mutate(&plain_src(), "a = 0.4318", "a = nan");
    rejects(&src, &["joints[2].a", "finite", "NaN"]);
    let src = mutate(&plain_src(), "mass = 17.4", "mass = inf");
    rejects(&src, &["joints[1].link.mass", "finite"]);
    let src = mutate(
        &plain_src(),
        "gravity = [0.0, 0.0, -9.81]",
        "gravity = [0.0, -inf, -9.81]",
    );
    rejects(&src, &["gravity", "finite"]);
    let src = mutate(
        &plain_src(),
        "offset = [0.0, 0.0, 0.0]",
        "offset = [0.0, nan, 0.0]",
    );
    rejects(&src, &["control_point.offset", "finite"]);
}

#[test]
fn semantic_errors_name_the_joint_tables_line() {
    let src = mutate(&plain_src(), "mass = 4.8", "mass = -4.8");
    let lines = rejects(&src, &["joints[2].link.mass", "must be >= 0", "-4.8"]);
    // The line of the third [[joints]] table.
    let table_line = src
        .lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("[[joints]]"))
        .nth(2)
        .unwrap()
        .0
        + 1;
    assert!(
        lines[0].starts_with(&format!(
            "bad.toml:{table_line}: error: joints[2].link.mass"
        )),
        "{}",
        lines[0]
    );
}

#[test]
fn indefinite_inertia_is_an_error() {
    let src = mutate(
        &plain_src(),
        "inertia = { xx = 0.066, yy = 0.0125, zz = 0.066 }",
        "inertia = { xx = 0.066, yy = 0.0125, zz = 0.066, xy = 0.05 }",
    );
    rejects(&src, &["joints[2].link.inertia", "positive semi-definite"]);
    let src = mutate(
        &plain_src(),
        "inertia = { xx = 1.8e-3, yy = 1.8e-3, zz = 1.3e-3 }",
        "inertia = { xx = -1.8e-3, yy = 1.8e-3, zz = 1.3e-3 }",
    );
    rejects(&src, &["joints[3].link.inertia", "positive semi-definite"]);
}

#[test]
fn negative_rotor_inertia_and_bad_limits_are_errors() {
    let src = mutate(
        &plain_src(),
        "rotor_inertia = 4.754246358025",
        "rotor_inertia = -1.0",
    );
    rejects(&src, &["joints[1].rotor_inertia", ">= 0"]);
    let src = mutate(
        &plain_src(),
        "position = [-2.7925, 2.7925]",
        "position = [2.7925, -2.7925]",
    );
    rejects(&src, &["joints[0].limits.position", "below"]);
    let src = mutate(&plain_src(), "velocity = 8.0", "velocity = 0.0");
    rejects(&src, &["joints[0].limits.velocity", "> 0"]);
    let src = mutate(&plain_src(), "effort = 97.6", "effort = -97.6");
    rejects(&src, &["joints[0].limits.effort", "> 0"]);
}

#[test]
fn zero_axis_is_an_error() {
    let src = mutate(
        &planar_src(),
        "axis = [1.0, 0.0, 0.0]",
        "axis = [0.0, 0.0, 0.0]",
    );
    rejects(&src, &["virtual_joints[0].axis", "zero axis"]);
}

#[test]
fn axis_is_normalised() {
    let src = mutate(
        &planar_src(),
        "axis = [1.0, 0.0, 0.0]",
        "axis = [3.0, 4.0, 0.0]",
    );
    let model = from_toml_str(&src, "ok.toml").unwrap().model;
    let a = model.virtual_joints[0].axis;
    assert!((a[0] - 0.6).abs() < 1e-15 && (a[1] - 0.8).abs() < 1e-15);
}

#[test]
fn duplicate_names_are_errors() {
    let src = mutate(&plain_src(), "name = \"q5\"", "name = \"q2\"");
    rejects(
        &src,
        &["joints[4].name", "duplicate name \"q2\"", "joints[1]"],
    );
    // Virtual and real joints share one namespace.
    let src = mutate(&planar_src(), "name = \"v1\"", "name = \"q1\"");
    rejects(&src, &["virtual_joints[0].name", "duplicate name \"q1\""]);
}

#[test]
fn after_and_frame_must_name_a_joint() {
    let src = mutate(&planar_src(), "after = \"q2\"", "after = \"q9\"");
    rejects(
        &src,
        &["virtual_joints[0].after", "names no joint", "q9", "q1, q2"],
    );
    let src = mutate(&planar_src(), "frame = \"q2\"", "frame = \"elbow\"");
    rejects(&src, &["control_point.frame", "names no joint", "elbow"]);
    let src = mutate(&planar_src(), "frame = \"q2\"", "frame = \"v1\"");
    rejects(&src, &["control_point.frame", "is a virtual joint"]);
}

#[test]
fn virtual_inertia_must_be_positive() {
    let src = mutate(&planar_src(), "inertia = 2.0", "inertia = 0.0");
    rejects(&src, &["virtual_joints[0].inertia", "must be > 0"]);
    let src = mutate(&planar_src(), "inertia = 2.0", "inertia = -2.0");
    rejects(&src, &["virtual_joints[0].inertia", "must be > 0"]);
    let src = mutate(&planar_src(), "stiffness = 20000.0", "stiffness = -1.0");
    rejects(&src, &["virtual_joints[0].stiffness", ">= 0"]);
}

#[test]
fn empty_chain_is_an_error() {
    let src = "name = \"empty\"\ndh = \"standard\"\n[control_point]\nframe = \"base\"\n";
    rejects(src, &["joints", "chain is empty"]);
}

#[test]
fn task_rows_must_be_known_and_distinct() {
    let src = mutate(
        &planar_src(),
        "rows = [\"x\", \"y\"]",
        "rows = [\"x\", \"w\"]",
    );
    rejects(&src, &["task.rows[1]", "unknown task row \"w\""]);
    let src = mutate(
        &planar_src(),
        "rows = [\"x\", \"y\"]",
        "rows = [\"x\", \"x\"]",
    );
    rejects(&src, &["task.rows[1]", "repeated"]);
    let src = mutate(&planar_src(), "rows = [\"x\", \"y\"]", "rows = []");
    rejects(&src, &["task.rows", "no task rows"]);
}

#[test]
fn name_must_be_an_identifier() {
    let src = mutate(&planar_src(), "name = \"planar2\"", "name = \"2-link arm\"");
    rejects(&src, &["name", "not a Rust identifier"]);
}

#[test]
fn every_problem_is_reported_not_just_the_first() {
    let src = mutate(&plain_src(), "mass = 4.8", "mass = -4.8");
    let src = mutate(&src, "effort = 97.6", "effort = 0.0");
    let src = mutate(&src, "name = \"q5\"", "name = \"q2\"");
    let err = from_toml_str(&src, "bad.toml").unwrap_err();
    assert_eq!(err.errors.len(), 3, "{err}");
    assert_eq!(err.to_string().lines().count(), 3);
}

#[test]
fn control_point_before_the_last_joint_warns() {
    let src = mutate(&plain_src(), "frame = \"q6\"", "frame = \"q4\"");
    let checked = from_toml_str(&src, "w.toml").unwrap();
    assert!(
        checked
            .warnings
            .iter()
            .any(|w| w.field == "control_point.frame" && w.message.contains("q5, q6"))
    );
}

#[test]
fn unreadable_file_is_an_error_not_a_panic() {
    let err = load("/nonexistent/robot.toml").unwrap_err();
    assert!(err.to_string().contains("/nonexistent/robot.toml"));
    assert!(err.to_string().contains("cannot read"));
}

#[test]
fn unphysical_magnitudes_are_errors_that_name_the_units() {
    let src = mutate(&plain_src(), "mass = 17.4", "mass = 1e300");
    rejects(
        &src,
        &["joints[1].link.mass", "not a physical link mass", "units"],
    );
    let src = mutate(&plain_src(), "a = 0.4318", "a = 4318.0");
    rejects(&src, &["joints[2].a", "not a physical length"]);
    let src = mutate(
        &plain_src(),
        "inertia = { xx = 0.066, yy = 0.0125, zz = 0.066 }",
        "inertia = { xx = 6.6e9, yy = 0.0125, zz = 0.066 }",
    );
    rejects(&src, &["joints[2].link.inertia", "not physical"]);
}

/// Found by the spec fuzzer: a virtual origin of `-1e300` m passed validation and made the
/// reference's M non-finite. Lengths of virtual joints and of the control point are bounded
/// like the links' lengths, and a virtual inertia like a link's mass or inertia.
#[test]
fn virtual_origins_offsets_and_inertias_must_be_physical() {
    let src = std::fs::read_to_string(robots().join("puma560.toml")).unwrap();
    let origins: Vec<_> = src.match_indices("origin = [").collect();
    assert!(
        !origins.is_empty(),
        "the shipped virtual spec has virtual origins"
    );
    let (at, _) = origins[origins.len() - 1];
    let end = at + src[at..].find(']').unwrap() + 1;
    let bad = format!("{}origin = [0.0, 0.0, -1e300]{}", &src[..at], &src[end..]);
    let lines = rejects(&bad, &["origin[2]", "-1e300 m is not a physical length"]);
    assert_eq!(lines.len(), 1, "{lines:?}");

    let bad = mutate(
        &plain_src(),
        "offset = [0.0, 0.0, 0.0]",
        "offset = [2e3, 0.0, 0.0]",
    );
    rejects(&bad, &["control_point.offset[0]", "not a physical length"]);

    let (at, _) = src
        .match_indices("inertia = ")
        .find(|(i, _)| src[..*i].contains("[[virtual_joints]]"))
        .unwrap();
    let end = at + src[at..].find('\n').unwrap();
    let bad = format!("{}inertia = 1e9{}", &src[..at], &src[end..]);
    rejects(&bad, &["inertia", "1000000000.0 is not a physical inertia"]);
}

/// Found by the spec fuzzer: a virtual axis `[1e300, 1e300, 1e300]` has an infinite plain
/// norm, and dividing by it gave the zero vector (and a non-finite pose). It is a fine direction:
/// it normalises to `[1, 1, 1] / sqrt(3)`.
#[test]
fn huge_virtual_axes_normalise_without_overflow() {
    let src = std::fs::read_to_string(robots().join("puma560.toml")).unwrap();
    let at = src.rfind("axis = [1.0, 0.0, 0.0]").unwrap();
    let bad = format!(
        "{}axis = [1e300, 1e300, 1e300]{}",
        &src[..at],
        &src[at + "axis = [1.0, 0.0, 0.0]".len()..]
    );
    let model = from_toml_str(&bad, "huge.toml")
        .expect("a huge axis is a direction")
        .model;
    let v = model.virtual_joints.last().unwrap();
    let want = 1.0 / 3f64.sqrt();
    for a in v.axis {
        assert!((a - want).abs() < 1e-15, "{:?}", v.axis);
    }
    let tiny = bad.replace("axis = [1e300, 1e300, 1e300]", "axis = [1e-300, 0.0, 0.0]");
    rejects(&tiny, &["axis", "zero axis"]);
}

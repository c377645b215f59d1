//! Hostile URDFs and options: each is one clear line naming the file and the element, never a
//! panic.

mod common;

use vjoint_urdf::{ImportError, ImportOptions, import};

const FILE: &str = "hostile.urdf";

/// A small valid arm: base -> l1 (j1, revolute) -> l2 (j2, prismatic) -> tip (fixed).
fn arm() -> String {
    r#"<robot name="hostile">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" velocity="0.5" effort="100"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/>
  </joint>
</robot>"#
        .to_string()
}

fn err(text: &str, opts: &ImportOptions) -> ImportError {
    match import(text, FILE, opts) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// The error is one line, names the file and contains every fragment.
fn check(e: &ImportError, fragments: &[&str]) {
    let line = e.to_string();
    eprintln!("{line}");
    assert!(!line.contains('\n'), "not one line: {line}");
    assert!(line.starts_with(FILE), "{line}");
    assert!(line.contains(": error: "), "{line}");
    for f in fragments {
        assert!(line.contains(f), "missing {f:?} in: {line}");
    }
    assert_eq!(e.file(), FILE);
}

fn bad(text: String, fragments: &[&str]) {
    check(&err(&text, &ImportOptions::default()), fragments);
}

#[test]
fn the_template_is_valid() {
    let imported = import(&arm(), FILE, &ImportOptions::default()).unwrap();
    assert_eq!(imported.robot.joints.len(), 2);
    assert_eq!(imported.robot.control_point.offset, [0.3, 0.0, 0.0]);
}

#[test]
fn malformed_files() {
    bad(
        "<robot name=\"x\"><link name=\"a\">".into(),
        &["not a readable URDF"],
    );
    bad("not xml at all".into(), &["not a readable URDF"]);
    bad("".into(), &["not a readable URDF"]);
    // A joint without its child element.
    bad(
        arm().replace("<child link=\"l2\"/>", ""),
        &["not a readable URDF"],
    );
    // A number that does not parse.
    bad(
        arm().replace("<mass value=\"0.5\"/>", "<mass value=\"heavy\"/>"),
        &[
            "not a readable URDF",
            "line 8: <mass value=\"heavy\"> is not a number",
        ],
    );
    bad(
        arm().replace("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"1 0\"/>"),
        &["not a readable URDF", "<axis xyz=\"1 0\"> is not 3 numbers"],
    );
    // An unknown joint type.
    bad(
        arm().replace("type=\"prismatic\"", "type=\"ball\""),
        &["not a readable URDF", "ball"],
    );
    bad("<robot name=\"empty\"/>".into(), &["no <link> elements"]);
}

#[test]
fn broken_trees() {
    bad(
        arm().replace("<parent link=\"l1\"/>", "<parent link=\"ghost\"/>"),
        &["joint \"j2\"", "parent link \"ghost\" is not defined"],
    );
    bad(
        arm().replace("<child link=\"tip\"/>", "<child link=\"nowhere\"/>"),
        &["joint \"tip_joint\"", "child link \"nowhere\""],
    );
    // A cycle: base -> l1 -> l2 -> base (no root left).
    bad(
        arm().replace(
            "<parent link=\"l2\"/><child link=\"tip\"/>",
            "<parent link=\"l2\"/><child link=\"base\"/>",
        ),
        &[
            "form a cycle",
            "\"j1\" -> \"j2\" -> \"tip_joint\" -> \"j1\"",
        ],
    );
    bad(
        arm().replace(
            "<parent link=\"l1\"/><child link=\"l2\"/>",
            "<parent link=\"l2\"/><child link=\"l2\"/>",
        ),
        &["joint \"j2\"", "cycle"],
    );
    // Two parents for one link.
    bad(
        arm().replace(
            "<parent link=\"l2\"/><child link=\"tip\"/>",
            "<parent link=\"l2\"/><child link=\"l1\"/>",
        ),
        &["joint \"tip_joint\"", "already hangs on joint \"j1\""],
    );
    bad(
        arm().replace(
            "<link name=\"tip\"/>",
            "<link name=\"tip\"/><link name=\"stray\"/>",
        ),
        &["2 separate trees", "\"stray\""],
    );
    bad(
        arm().replace(
            "<link name=\"tip\"/>",
            "<link name=\"tip\"/><link name=\"l1\"/>",
        ),
        &["link \"l1\"", "defined twice"],
    );
    bad(
        arm().replace("name=\"tip_joint\"", "name=\"j1\""),
        &["joint \"j1\"", "defined twice"],
    );
}

#[test]
fn bad_axes_and_origins() {
    bad(
        arm().replace("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>"),
        &["joint \"j2\"", "axis [0, 0, 0] is zero"],
    );
    bad(
        arm().replace("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"nan 0 1\"/>"),
        &["joint \"j2\"", "axis", "not finite"],
    );
    bad(
        arm().replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"inf 0 0\"/>"),
        &["joint \"j1\"", "not finite"],
    );
    bad(
        arm().replace(
            "<origin xyz=\"0.2 0 0\"/>",
            "<origin xyz=\"0.2 0 0\" rpy=\"0 nan 0\"/>",
        ),
        &["joint \"j2\"", "origin is not finite"],
    );
    bad(
        arm().replace("velocity=\"2\"", "velocity=\"-2\""),
        &["joint \"j1\"", "velocity is negative"],
    );
    bad(
        arm().replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\""),
        &["joint \"j1\"", "lower 1 is above upper -1"],
    );
    bad(
        arm().replace("effort=\"10\"", "effort=\"inf\""),
        &["joint \"j1\"", "limit is not finite"],
    );
}

#[test]
fn unphysical_links() {
    bad(
        arm().replace("<mass value=\"0.5\"/>", "<mass value=\"-0.5\"/>"),
        &["link \"l2\"", "negative"],
    );
    bad(
        arm().replace("<mass value=\"0.5\"/>", "<mass value=\"nan\"/>"),
        &["link \"l2\"", "not finite"],
    );
    bad(
        arm().replace("ixx=\"0.002\"", "ixx=\"-0.002\""),
        &["link \"l2\"", "not positive semi-definite"],
    );
    // Positive diagonal, but the products make it indefinite.
    bad(
        arm().replace("ixx=\"0.002\" ixy=\"0\"", "ixx=\"0.002\" ixy=\"0.01\""),
        &["link \"l2\"", "not positive semi-definite"],
    );
    bad(
        arm().replace("izz=\"0.004\"", "izz=\"0.04\""),
        &["link \"l2\"", "triangle inequality"],
    );
    bad(
        arm().replace("<origin xyz=\"0.1 0 0\"/>", "<origin xyz=\"0.1 inf 0\"/>"),
        &["link \"l2\"", "inertial origin is not finite"],
    );
}

#[test]
fn unsupported_joints_on_the_path() {
    for t in ["floating", "planar", "spherical"] {
        bad(
            arm().replace("type=\"prismatic\"", &format!("type=\"{t}\"")),
            &["joint \"j2\"", &format!("is a {t} joint on the path")],
        );
    }
    bad(
        arm().replace(
            "<limit lower=\"0\" upper=\"0.3\"",
            "<mimic joint=\"j1\" multiplier=\"2\"/><limit lower=\"0\" upper=\"0.3\"",
        ),
        &["joint \"j2\"", "mimics joint \"j1\""],
    );
    bad(
        arm().replace("name=\"j2\"", "name=\"base\""),
        &["joint \"base\"", "reserved"],
    );
}

#[test]
fn bad_options() {
    let opts = |base: Option<&str>, tip: Option<&str>, name: Option<&str>| ImportOptions {
        base: base.map(Into::into),
        tip: tip.map(Into::into),
        name: name.map(Into::into),
    };
    let branched = arm().replace(
        "<link name=\"tip\"/>",
        "<link name=\"tip\"/><link name=\"sensor\"/><joint name=\"s\" type=\"fixed\"><parent link=\"l1\"/><child link=\"sensor\"/></joint>",
    );
    check(
        &err(&branched, &ImportOptions::default()),
        &["--tip", "branches", "candidate tips: \"sensor\", \"tip\""],
    );
    // With the tip named, the sensor is welded to l1.
    let ok = import(&branched, FILE, &opts(None, Some("tip"), None)).unwrap();
    assert_eq!(ok.robot.joints[0].link.links, ["l1", "sensor"]);
    check(
        &err(&arm(), &opts(None, Some("hand"), None)),
        &["--tip", "no link named \"hand\""],
    );
    check(
        &err(&arm(), &opts(Some("socket"), None, None)),
        &["--base", "no link named \"socket\""],
    );
    check(
        &err(&arm(), &opts(Some("l2"), Some("l1"), None)),
        &["--tip", "\"l1\" is not below the base link \"l2\""],
    );
    check(
        &err(&arm(), &opts(None, None, Some("2arm"))),
        &["--name", "not a Rust identifier"],
    );
    check(
        &err(&arm(), &opts(None, None, Some("fn"))),
        &["--name", "not a Rust identifier"],
    );
}

#[test]
fn errors_carry_the_line_of_the_element() {
    let text = arm().replace("<mass value=\"0.5\"/>", "<mass value=\"-0.5\"/>");
    let e = err(&text, &ImportOptions::default());
    let line = text
        .lines()
        .position(|l| l.contains("<link name=\"l2\">"))
        .unwrap()
        + 1;
    assert!(
        e.to_string()
            .starts_with(&format!("{FILE}:{line}: error: link \"l2\"")),
        "{e}"
    );
}

/// Every prefix of the UR5 file (and a few corrupted copies) is an error or a spec, never a
/// panic, and every error is one line.
#[test]
fn truncated_and_corrupted_files_never_panic() {
    let text = common::data("ur5_robot.urdf");
    let opts = ImportOptions {
        tip: Some("tool0".into()),
        ..Default::default()
    };
    let mut cuts: Vec<usize> = (0..text.len()).step_by(97).collect();
    cuts.push(text.len());
    let mut errors = 0;
    for cut in cuts {
        let Some(prefix) = text.get(..cut) else {
            continue;
        };
        if let Err(e) = import(prefix, FILE, &opts) {
            errors += 1;
            assert!(!e.to_string().contains('\n'), "{e}");
        }
    }
    assert!(errors > 0);
    for (from, to) in [
        ("<", ""),
        ("\"", ""),
        ("link", "lnk"),
        ("joint", "jnt"),
        ("0.0", "x"),
        ("/>", ">"),
    ] {
        let corrupted = text.replacen(from, to, 3);
        if let Err(e) = import(&corrupted, FILE, &opts) {
            assert!(!e.to_string().contains('\n'), "{e}");
        }
    }
}

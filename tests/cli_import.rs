//! `vjoint import` end to end: the spec on stdout or in a file (the library's text exactly),
//! and exit 2 with one line for every bad file or option.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vjoint(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run vjoint")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str, content: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_import");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

const UR5: &str = "urdf/tests/data/ur5_robot.urdf";

#[test]
fn import_writes_the_spec_to_stdout_or_a_file() {
    let o = vjoint(&["import", UR5, "--tip", "tool0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(UR5).unwrap();
    let opts = vjoint_urdf::ImportOptions {
        tip: Some("tool0".into()),
        ..Default::default()
    };
    let want = vjoint_urdf::import(&text, UR5, &opts).unwrap().spec_toml;
    assert_eq!(String::from_utf8_lossy(&o.stdout), want);
    assert!(want.contains("placement = \"urdf\""));
    assert!(stderr(&o).contains("6 joints"), "{}", stderr(&o));

    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ur5_imported.toml");
    let o = vjoint(&[
        "import",
        UR5,
        "--tip",
        "tool0",
        "--name",
        "my_ur5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.contains("\nname = \"my_ur5\"\n"), "{written}");
}

#[test]
fn import_rejects_bad_input_with_exit_2_and_one_line() {
    let arm = |mass: &str, axis: &str, kind: &str| {
        format!(
            r#"<robot name="a"><link name="base"/>
<link name="l1"><inertial><mass value="{mass}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j1" type="{kind}"><parent link="base"/><child link="l1"/><axis xyz="{axis}"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"#
        )
    };
    let cycle = r#"<robot name="c"><link name="a"/><link name="b"/>
<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        (
            "negative_mass.urdf",
            arm("-1", "0 0 1", "revolute"),
            vec![],
            "link \"l1\"",
        ),
        (
            "zero_axis.urdf",
            arm("1", "0 0 0", "revolute"),
            vec![],
            "joint \"j1\"",
        ),
        (
            "nan_axis.urdf",
            arm("1", "0 nan 1", "revolute"),
            vec![],
            "joint \"j1\"",
        ),
        (
            "floating.urdf",
            arm("1", "0 0 1", "floating"),
            vec![],
            "floating",
        ),
        (
            "unknown_type.urdf",
            arm("1", "0 0 1", "hinge"),
            vec![],
            "hinge",
        ),
        ("cycle.urdf", cycle.to_string(), vec![], "cycle"),
        (
            "malformed.urdf",
            "<robot><link".to_string(),
            vec![],
            "not a readable URDF",
        ),
        (
            "unknown_tip.urdf",
            arm("1", "0 0 1", "revolute"),
            vec!["--tip", "hand"],
            "--tip",
        ),
        (
            "branching.urdf",
            std::fs::read_to_string(UR5).unwrap(),
            vec![],
            "candidate tips",
        ),
    ];
    for (name, content, extra, fragment) in cases {
        let p = scratch(name, &content);
        let mut args = vec!["import", p.to_str().unwrap()];
        args.extend(extra);
        let o = vjoint(&args);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{name}: {err}");
        assert!(lines[0].contains(": error: "), "{name}: {err}");
        assert!(lines[0].contains(name), "{name}: {err}");
        assert!(lines[0].contains(fragment), "{name}: {err}");
        assert!(o.stdout.is_empty(), "{name}");
    }
    let o = vjoint(&["import", "no/such/file.urdf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.urdf: error: cannot read"));
}

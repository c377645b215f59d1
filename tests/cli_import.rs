//! `vjoint import` end to end: the spec on stdout or in a file (the library's text exactly),
//! and exit 2 with one line for every bad file or option.

mod cli_support;
use cli_support::{scratch, stderr, vjoint};

use std::path::Path;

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

/// 4x4 homogeneous product.
fn mul4(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
}

/// URDF's `<origin xyz rpy>` then a turn by `q` about a frame axis (`axis` 0, 1, 2 = x, y, z).
fn urdf_step(xyz: [f64; 3], rpy: [f64; 3], axis: Option<usize>, q: f64) -> [[f64; 4]; 4] {
    let rot = |k: usize, t: f64| -> [[f64; 4]; 4] {
        let (s, c) = t.sin_cos();
        let mut m = [[0.0; 4]; 4];
        m[3][3] = 1.0;
        m[k][k] = 1.0;
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        m[i][i] = c;
        m[j][j] = c;
        m[i][j] = -s;
        m[j][i] = s;
        m
    };
    let mut t = mul4(&mul4(&rot(2, rpy[2]), &rot(1, rpy[1])), &rot(0, rpy[0]));
    for (k, x) in xyz.iter().enumerate() {
        t[k][3] = *x;
    }
    match axis {
        Some(k) => mul4(&t, &rot(k, q)),
        None => t,
    }
}

/// The done-when of issue 12 for the CLI: `vjoint import` on the UR5, then `vjoint check`
/// (placements printed) and `vjoint eval` (tool0's pose) give the URDF's own numbers: the pose
/// against the product of the URDF's joint origins written out here from the file.
#[test]
fn imported_ur5_checks_and_evaluates_to_the_urdfs_numbers() {
    let spec = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ur5_for_eval.toml");
    let o = vjoint(&[
        "import",
        UR5,
        "--tip",
        "tool0",
        "-o",
        spec.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = vjoint(&["check", spec.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("URDF-style placements"), "{out}");
    assert!(
        out.contains("xyz [0, 0.13585, 0] rpy [0, 1.57079632679, 0] axis [0, 1, 0]"),
        "{out}"
    );
    assert!(out.contains("rpy [-1.57079632679, 0, 0]"), "{out}");
    let q = [0.3, -1.1, 0.7, 2.0, -0.4, 1.3];
    let qs = q.map(|x| x.to_string()).join(",");
    let o = vjoint(&["eval", spec.to_str().unwrap(), "--q", &qs, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pose: Vec<f64> = v["pose"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect();
    // The file's pi/2, truncated to 11 decimals: the test uses the URDF's own number.
    #[allow(clippy::approx_constant)]
    let half_pi = 1.57079632679;
    let steps = [
        urdf_step([0.0, 0.0, 0.089159], [0.0; 3], Some(2), q[0]),
        urdf_step([0.0, 0.13585, 0.0], [0.0, half_pi, 0.0], Some(1), q[1]),
        urdf_step([0.0, -0.1197, 0.425], [0.0; 3], Some(1), q[2]),
        urdf_step([0.0, 0.0, 0.39225], [0.0, half_pi, 0.0], Some(1), q[3]),
        urdf_step([0.0, 0.093, 0.0], [0.0; 3], Some(2), q[4]),
        urdf_step([0.0, 0.0, 0.09465], [0.0; 3], Some(1), q[5]),
        urdf_step([0.0, 0.0823, 0.0], [-half_pi, 0.0, 0.0], None, 0.0),
    ];
    let mut t = urdf_step([0.0; 3], [0.0; 3], None, 0.0);
    for s in &steps {
        t = mul4(&t, s);
    }
    let want: Vec<f64> = t.iter().flatten().copied().collect();
    for (g, w) in pose.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-12, "pose {pose:?}\n vs URDF {want:?}");
    }
}

#[test]
fn check_aligns_the_chain_table_for_long_urdf_joint_names() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ur5_check.toml");
    let o = vjoint(&["import", UR5, "--tip", "tool0", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = vjoint(&["check", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let lines: Vec<&str> = text.lines().collect();
    let head = lines
        .iter()
        .position(|l| l.trim_start().starts_with("# "))
        .unwrap_or_else(|| panic!("no chain table header:\n{text}"));
    let column = |line: &str, word: &str| line.find(word);
    let (kind_at, role_at, details_at) = (
        column(lines[head], "kind").unwrap(),
        column(lines[head], "role").unwrap(),
        column(lines[head], "details").unwrap(),
    );
    let rows: Vec<&str> = lines[head + 1..]
        .iter()
        .take_while(|l| !l.trim_start().starts_with("control point"))
        .copied()
        .collect();
    assert_eq!(rows.len(), 6, "{text}");
    // The UR5's URDF names (shoulder_pan_joint, ...) are longer than the old fixed column.
    assert!(
        rows.iter().any(|r| r.contains("shoulder_pan_joint")),
        "{text}"
    );
    for row in rows {
        let fields: Vec<(usize, &str)> = row
            .match_indices(|c: char| c != ' ')
            .fold(Vec::new(), |mut acc: Vec<(usize, String)>, (i, c)| {
                match acc.last_mut() {
                    Some((start, word)) if *start + word.len() == i => word.push_str(c),
                    _ => acc.push((i, c.to_string())),
                }
                acc
            })
            .into_iter()
            .map(|(i, w)| (i, &row[i..i + w.len()]))
            .collect();
        // index, name, kind, role, then the details.
        assert_eq!(fields[2].0, kind_at, "kind column of {row:?}\n{text}");
        assert_eq!(fields[3].0, role_at, "role column of {row:?}\n{text}");
        assert_eq!(fields[4].0, details_at, "details column of {row:?}\n{text}");
        assert_eq!(fields[3].1, "real");
    }
}

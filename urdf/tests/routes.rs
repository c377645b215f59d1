//! The importer against independent routes: forward kinematics by a direct walk of the raw URDF
//! tree, the whole tree's mass, centre of mass and composite inertia computed from the URDF, and
//! (for the PUMA) the modified-DH forward kinematics of `puma560_plain.toml`'s table. Every
//! emitted spec is parsed back with the exact shape of a `placement = "urdf"` spec.
// The UR5 file's pi/2 and 2 pi are truncated to 11 decimals; the tests use its values.
#![allow(clippy::approx_constant)]

mod common;

use std::collections::HashMap;

use common::*;
use vjoint_urdf::{ImportOptions, Imported, JointKind, import};

/// Every arm the tests import: file, `--base`, `--tip`.
const ARMS: &[(&str, Option<&str>, Option<&str>)] = &[
    ("ur5_robot.urdf", None, Some("tool0")),
    ("ur5_robot.urdf", None, Some("ee_link")),
    ("ur5_robot.urdf", Some("base_link"), Some("wrist_3_link")),
    ("puma560.urdf", None, None),
    ("scara.urdf", None, None),
    ("arm_gripper.urdf", None, Some("tcp")),
    ("arm_gripper.urdf", Some("pedestal"), Some("finger_left")),
    ("skew6.urdf", None, None),
];

const CONFIGS: usize = 200;
const TOL: f64 = 1e-12;

fn run(file: &str, base: Option<&str>, tip: Option<&str>) -> (Imported, Urdf, String, String) {
    let text = data(file);
    let opts = ImportOptions {
        base: base.map(str::to_string),
        tip: tip.map(str::to_string),
        name: None,
    };
    let imported = import(&text, file, &opts).unwrap_or_else(|e| panic!("{e}"));
    let urdf = Urdf::new(&text);
    let base = base.map_or_else(|| urdf.root(), str::to_string);
    let tip = imported.robot.tip_link.clone();
    (imported, urdf, base, tip)
}

fn random_q(rng: &mut Rng, spec: &Spec) -> Vec<f64> {
    spec.joints
        .iter()
        .map(|j| {
            if j.kind == "prismatic" {
                rng.uniform(-0.3, 0.3)
            } else {
                rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
            }
        })
        .collect()
}

fn q_map(spec: &Spec, q: &[f64]) -> HashMap<String, f64> {
    spec.joints
        .iter()
        .zip(q)
        .map(|(j, &v)| (j.name.clone(), v))
        .collect()
}

/// (a) Every joint frame and the tip: chain walk over the emitted placements against a direct
/// walk of the URDF tree, at seeded random configurations.
#[test]
fn forward_kinematics_matches_a_direct_walk_of_the_urdf() {
    let mut rng = Rng(0x5eed_0001);
    for &(file, base, tip) in ARMS {
        let (imported, urdf, base, tip) = run(file, base, tip);
        let spec = parse_spec(&imported.spec_toml);
        let movable = urdf.movable(&base, &tip);
        assert_eq!(spec.joints.len(), movable.len(), "{file}");
        let mut worst = 0.0f64;
        for _ in 0..CONFIGS {
            let q = random_q(&mut rng, &spec);
            let qm = q_map(&spec, &q);
            let (frames, tip_pose) = chain_frames(&spec, &q);
            for (k, &j) in movable.iter().enumerate() {
                let child = &urdf.robot.joints[j].child.link;
                worst = worst.max(max_diff(&frames[k], &urdf.pose(&base, child, &qm)));
            }
            worst = worst.max(max_diff(&tip_pose, &urdf.pose(&base, &tip, &qm)));
        }
        eprintln!("{file} ({base} -> {tip}): worst frame difference {worst:.1e}");
        assert!(worst <= TOL, "{file}: {worst:e}");
    }
}

/// (b) Total mass, centre of mass and composite inertia about the base of every moving link
/// (off-path ones included, their joints at zero), from the URDF and from the imported chain.
#[test]
fn mass_com_and_composite_inertia_match_the_whole_tree() {
    let mut rng = Rng(0x5eed_0002);
    for &(file, base, tip) in ARMS {
        let (imported, urdf, base, tip) = run(file, base, tip);
        let spec = parse_spec(&imported.spec_toml);
        let movable = urdf.movable(&base, &tip);
        let first_child = urdf.robot.joints[movable[0]].child.link.clone();
        let moving = urdf.subtree(&first_child);
        let mut worst = [0.0f64; 3];
        for _ in 0..CONFIGS {
            let q = random_q(&mut rng, &spec);
            let qm = q_map(&spec, &q);
            let direct: Vec<_> = moving
                .iter()
                .map(|name| {
                    let link = urdf.robot.links.iter().find(|l| &l.name == name).unwrap();
                    let inl = &link.inertial;
                    let t = mul(
                        &urdf.pose(&base, name, &qm),
                        &origin(inl.origin.xyz.0, inl.origin.rpy.0),
                    );
                    let i = &inl.inertia;
                    let tensor = [
                        [i.ixx, i.ixy, i.ixz],
                        [i.ixy, i.iyy, i.iyz],
                        [i.ixz, i.iyz, i.izz],
                    ];
                    (inl.mass.value, apply(&t, [0.0; 3]), rotate(&t, &tensor))
                })
                .collect();
            let (frames, _) = chain_frames(&spec, &q);
            let chain: Vec<_> = spec
                .joints
                .iter()
                .zip(&frames)
                .map(|(j, t)| {
                    let i = &j.link.inertia;
                    let tensor = [[i.xx, i.xy, i.xz], [i.xy, i.yy, i.yz], [i.xz, i.yz, i.zz]];
                    (j.link.mass, apply(t, j.link.com), rotate(t, &tensor))
                })
                .collect();
            let (m1, c1, i1) = composite(&direct);
            let (m2, c2, i2) = composite(&chain);
            worst[0] = worst[0].max((m1 - m2).abs() / m1.max(1.0));
            for a in 0..3 {
                worst[1] = worst[1].max((c1[a] - c2[a]).abs());
                for b in 0..3 {
                    worst[2] = worst[2].max((i1[a][b] - i2[a][b]).abs() / m1.max(1.0));
                }
            }
        }
        eprintln!(
            "{file} ({base} -> {tip}): {} moving links; worst mass {:.1e}, com {:.1e} m, inertia {:.1e} (per kg)",
            moving.len(),
            worst[0],
            worst[1],
            worst[2]
        );
        assert!(worst.iter().all(|&w| w <= TOL), "{file}: {worst:?}");
    }
}

/// (c) The PUMA URDF, imported, against the modified-DH forward kinematics of the shipped
/// `puma560_plain.toml` table; and its link inertials are the table's, unchanged.
#[test]
fn puma_urdf_matches_the_dh_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../generated/robots/puma560_plain.toml"
    );
    let table: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let rows = table["joints"].as_array().unwrap();
    let get = |row: &toml::Value, key: &str| row.get(key).map_or(0.0, |v| v.as_float().unwrap());
    let dh: Vec<[f64; 4]> = rows
        .iter()
        .map(|r| [get(r, "a"), get(r, "alpha"), get(r, "d"), get(r, "theta")])
        .collect();
    let (imported, ..) = run("puma560.urdf", None, None);
    let spec = parse_spec(&imported.spec_toml);
    assert_eq!(spec.joints.len(), 6);
    let mut rng = Rng(0x5eed_0003);
    let mut worst = 0.0f64;
    for _ in 0..CONFIGS {
        let q = random_q(&mut rng, &spec);
        let (frames, tip) = chain_frames(&spec, &q);
        let mut t = identity();
        for (k, [a, alpha, d, theta]) in dh.iter().enumerate() {
            let step = mul(
                &mul(
                    &rotation([1.0, 0.0, 0.0], *alpha),
                    &translation([*a, 0.0, 0.0]),
                ),
                &mul(
                    &rotation([0.0, 0.0, 1.0], theta + q[k]),
                    &translation([0.0, 0.0, *d]),
                ),
            );
            t = mul(&t, &step);
            worst = worst.max(max_diff(&t, &frames[k]));
        }
        worst = worst.max(max_diff(&t, &tip));
    }
    eprintln!("puma560: worst difference to the DH chain {worst:.1e}");
    assert!(worst <= TOL, "{worst:e}");

    // Links 2..6: DH frame i is URDF link i, so the inertials come through unchanged.
    for (row, j) in rows.iter().zip(&spec.joints).skip(1) {
        let link = row["link"].as_table().unwrap();
        assert_eq!(j.link.mass, link["mass"].as_float().unwrap());
        let com: Vec<f64> = link["com"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect();
        assert_eq!(j.link.com.to_vec(), com, "{}", j.name);
        let inertia = link["inertia"].as_table().unwrap();
        let comp = |k: &str| inertia.get(k).map_or(0.0, |v| v.as_float().unwrap());
        let i = &j.link.inertia;
        assert_eq!(
            [i.xx, i.yy, i.zz, i.xy, i.xz, i.yz],
            [
                comp("xx"),
                comp("yy"),
                comp("zz"),
                comp("xy"),
                comp("xz"),
                comp("yz")
            ],
            "{}",
            j.name
        );
    }
    assert_eq!(spec.joints[0].link.inertia.zz, 0.35);
    let names: Vec<&str> = spec.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["q1", "q2", "q3", "q4", "q5", "q6"]);
    assert_eq!(spec.name, "puma_560");
    let cp = &spec.control_point;
    assert_eq!(
        (cp.frame.as_str(), cp.offset, cp.rpy),
        ("q6", [0.0; 3], [0.0; 3])
    );
}

/// Every emitted spec has the exact shape (unknown fields are errors in the parse above), and
/// its numbers are the structured form's, bit for bit; names, kinds, axes, limits come from the
/// URDF; rpy is in the canonical range.
#[test]
fn emitted_specs_round_trip_with_the_exact_shape() {
    for &(file, base, tip) in ARMS {
        let (imported, urdf, base, tip) = run(file, base, tip);
        let spec = parse_spec(&imported.spec_toml);
        let r = &imported.robot;
        assert_eq!(spec.placement, "urdf");
        assert_eq!(spec.gravity, [0.0, 0.0, -9.81]);
        assert_eq!(spec.name, r.name);
        assert!(
            spec.name.starts_with(|c: char| c.is_ascii_lowercase())
                && spec
                    .name
                    .chars()
                    .all(|c| c == '_' || c.is_ascii_lowercase() || c.is_ascii_digit()),
            "{}",
            spec.name
        );
        let movable = urdf.movable(&base, &tip);
        for ((sj, ij), &uj) in spec.joints.iter().zip(&r.joints).zip(&movable) {
            let u = &urdf.robot.joints[uj];
            assert_eq!(sj.name, u.name);
            assert_eq!(sj.name, ij.name);
            let (kind, want_kind) = match u.joint_type {
                urdf_rs::JointType::Prismatic => ("prismatic", JointKind::Prismatic),
                _ => ("revolute", JointKind::Revolute),
            };
            assert_eq!((sj.kind.as_str(), ij.kind), (kind, want_kind));
            assert_eq!(sj.origin.xyz, ij.origin.xyz);
            assert_eq!(sj.origin.rpy, ij.origin.rpy);
            assert!(sj.origin.rpy[1].abs() <= std::f64::consts::FRAC_PI_2 + 1e-15);
            assert!(
                sj.origin
                    .rpy
                    .iter()
                    .all(|a| a.abs() <= std::f64::consts::PI)
            );
            assert_eq!(sj.axis, ij.axis);
            let n: f64 = sj.axis.iter().map(|x| x * x).sum();
            assert!((n - 1.0).abs() < 1e-15, "{}: {:?}", sj.name, sj.axis);
            for (a, b) in sj.axis.iter().zip(unit(u.axis.xyz.0)) {
                assert!((a - b).abs() < 1e-16);
            }
            let (position, velocity, effort) = sj
                .limits
                .as_ref()
                .map_or((None, None, None), |l| (l.position, l.velocity, l.effort));
            let lim = &u.limit;
            if u.joint_type == urdf_rs::JointType::Continuous || lim.lower == lim.upper {
                assert_eq!(position, None, "{}", sj.name);
            } else {
                assert_eq!(position, Some([lim.lower, lim.upper]));
            }
            assert_eq!(velocity, (lim.velocity > 0.0).then_some(lim.velocity));
            assert_eq!(effort, (lim.effort > 0.0).then_some(lim.effort));
            assert_eq!(ij.limits.position, position);
            let i = &ij.link.inertia;
            let si = &sj.link.inertia;
            assert_eq!(sj.link.mass, ij.link.mass);
            assert_eq!(sj.link.com, ij.link.com);
            assert_eq!(
                [si.xx, si.yy, si.zz, si.xy, si.xz, si.yz],
                [i[0][0], i[1][1], i[2][2], i[0][1], i[0][2], i[1][2]]
            );
        }
        let cp = &spec.control_point;
        assert_eq!(cp.frame, r.control_point.frame);
        assert_eq!(cp.offset, r.control_point.offset);
        assert_eq!(cp.rpy, r.control_point.rpy);
        assert_eq!(
            cp.frame,
            spec.joints.last().map_or("base", |j| j.name.as_str())
        );
    }
}

/// The UR5 as imported, entry by entry: what the generator will see.
#[test]
fn ur5_imports_as_published() {
    let (imported, ..) = run("ur5_robot.urdf", None, Some("tool0"));
    let r = &imported.robot;
    assert_eq!(r.name, "ur5");
    assert_eq!(
        (r.base_link.as_str(), r.tip_link.as_str()),
        ("world", "tool0")
    );
    let names: Vec<&str> = r.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ]
    );
    let h = 1.57079632679;
    let origins: Vec<([f64; 3], [f64; 3])> = r
        .joints
        .iter()
        .map(|j| (j.origin.xyz, j.origin.rpy))
        .collect();
    assert_eq!(
        origins,
        [
            ([0.0, 0.0, 0.089159], [0.0; 3]),
            ([0.0, 0.13585, 0.0], [0.0, h, 0.0]),
            ([0.0, -0.1197, 0.425], [0.0; 3]),
            ([0.0, 0.0, 0.39225], [0.0, h, 0.0]),
            ([0.0, 0.093, 0.0], [0.0; 3]),
            ([0.0, 0.0, 0.09465], [0.0; 3]),
        ]
    );
    let axes: Vec<[f64; 3]> = r.joints.iter().map(|j| j.axis).collect();
    let (y, z) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    assert_eq!(axes, [z, y, y, y, z, y]);
    // The world -> base_link joint is the identity; it folds into the first origin.
    assert_eq!(r.joints[0].folded_joints, ["world_joint"]);
    // The published pi/2 has 11 decimals: its cosine, 4.9e-12, is above the 1e-12 snap, so
    // these two origins are general rotations to the importer (kept as written).
    assert!(h.cos() > 1e-12);
    assert_eq!(
        r.joints[0].limits.position,
        Some([-6.28318530718, 6.28318530718])
    );
    assert_eq!(r.joints[0].limits.velocity, Some(3.15));
    assert_eq!(r.joints[0].limits.effort, Some(150.0));
    // ee_link and tool0 (massless) ride on wrist_3_link.
    assert_eq!(r.joints[5].link.links, ["wrist_3_link", "ee_link", "tool0"]);
    assert_eq!(r.joints[5].link.mass, 0.1879);
    let cp = &r.control_point;
    assert_eq!(cp.frame, "wrist_3_joint");
    assert_eq!((cp.offset, cp.rpy), ([0.0, 0.0823, 0.0], [-h, 0.0, 0.0]));
    assert_eq!(cp.folded_joints, ["wrist_3_link-tool0_fixed_joint"]);
    for l in ["world", "base_link", "base"] {
        assert!(r.dropped_links.iter().any(|d| d == l), "{l}");
    }
}

/// Fixed joints fold, right angles stay exact, off-path links count, the tool frame composes.
#[test]
fn fixed_joints_fold_and_off_path_links_weld() {
    let (imported, ..) = run("arm_gripper.urdf", None, Some("tcp"));
    let r = &imported.robot;
    let h = std::f64::consts::FRAC_PI_2;
    let j: Vec<_> = r.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        j,
        [
            "turret_joint",
            "shoulder_joint",
            "elbow_joint",
            "wrist_joint"
        ]
    );
    // world -> pedestal (xyz 0.5 -0.2 0, yaw pi/2) then the turret's own (0 0 0.5).
    assert_eq!(r.joints[0].origin.xyz, [0.5, -0.2, 0.5]);
    assert_eq!(r.joints[0].origin.rpy, [0.0, 0.0, h]);
    assert_eq!(r.joints[0].folded_joints, ["pedestal_joint"]);
    // yaw -pi/2 then +pi/2: no rotation left, exactly.
    assert_eq!(r.joints[2].origin.xyz, [0.4, 0.0, 0.0]);
    assert_eq!(r.joints[2].origin.rpy, [0.0; 3]);
    // upper_arm_ext rides on the upper arm; the camera on the forearm; sensor, gripper and both
    // fingers (welded at zero, one a mimic) on the wrist.
    assert_eq!(r.joints[1].link.links, ["upper_arm", "upper_arm_ext"]);
    assert_eq!(r.joints[2].link.links, ["forearm", "camera_link"]);
    assert_eq!(
        r.joints[3].link.welded_joints,
        ["finger_left_joint", "finger_right_joint"]
    );
    assert!((r.joints[1].link.mass - 4.8).abs() < 1e-15);
    assert!((r.joints[2].link.mass - 2.35).abs() < 1e-15);
    assert!((r.joints[3].link.mass - 2.1).abs() < 1e-15);
    let cp = &r.control_point;
    assert_eq!(cp.frame, "wrist_joint");
    assert!(
        cp.offset
            .iter()
            .zip([0.0, 0.0, 0.21])
            .all(|(a, b)| (a - b).abs() < 1e-15),
        "{:?}",
        cp.offset
    );
    assert_eq!(cp.rpy, [0.0, 0.0, std::f64::consts::FRAC_PI_4]);
    assert_eq!(
        cp.folded_joints,
        ["ft_sensor_joint", "gripper_mount", "tcp_joint"]
    );
    assert!(r.dropped_links.iter().any(|d| d == "pedestal"));
}

/// Two fixed joints (a yaw, then pitch pi/2) fold into a3's origin at gimbal lock: the pitch is
/// exactly pi/2 and the yaw moves into roll (route (a) checks the transform).
#[test]
fn a_folded_origin_at_gimbal_lock_is_canonical() {
    let (imported, ..) = run("skew6.urdf", None, None);
    let a3 = &imported.robot.joints[2];
    assert_eq!(a3.name, "a3");
    assert_eq!(a3.folded_joints, ["plate_joint", "bracket_joint"]);
    assert_eq!(a3.origin.rpy[1], std::f64::consts::FRAC_PI_2);
    assert_eq!(a3.origin.rpy[2], 0.0);
    assert!(
        (a3.origin.rpy[0] - 0.6).abs() < 1e-15,
        "{:?}",
        a3.origin.rpy
    );
}

/// `--name` overrides; the default is the sanitised URDF name.
#[test]
fn names_are_sanitised_or_given() {
    assert_eq!(vjoint_urdf::sanitize_name("PUMA 560"), "puma_560");
    assert_eq!(vjoint_urdf::sanitize_name("6-axis"), "r_6_axis");
    assert_eq!(vjoint_urdf::sanitize_name(""), "robot");
    assert_eq!(vjoint_urdf::sanitize_name("Type"), "type_");
    let text = data("scara.urdf");
    let opts = ImportOptions {
        name: Some("my_scara".into()),
        ..Default::default()
    };
    let imported = import(&text, "scara.urdf", &opts).unwrap();
    assert_eq!(parse_spec(&imported.spec_toml).name, "my_scara");
    let default = import(&text, "scara.urdf", &ImportOptions::default()).unwrap();
    assert_eq!(default.robot.name, "scara_600");
}

//! Rank coverage of the virtual layout (`vjoint check`): the search finds the real arm's
//! singularities, the paper's layout covers them, and broken layouts are reported with what to
//! change.

use std::path::Path;
use std::process::Command;

use vjoint::coverage::{check_rank_coverage, smallest_singular, symmetric_eigen};

fn spec(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("generated/robots/{name}.toml")),
    )
    .unwrap()
}

fn model(src: &str) -> vjoint_model::Model {
    vjoint_model::from_toml_str(src, "test.toml").unwrap().model
}

/// Remove the `[[virtual_joints]]` table whose name is `name`.
fn drop_virtual(src: &str, name: &str) -> String {
    let tables: Vec<&str> = src.split("[[virtual_joints]]").collect();
    let mut out = tables[0].to_string();
    for t in &tables[1..] {
        if !t.trim_start().starts_with(&format!("name = \"{name}\"")) {
            out.push_str("[[virtual_joints]]");
            out.push_str(t);
        } else if let Some(rest) = t.find("[control_point]") {
            // The dropped table was the last one: keep what follows it.
            out.push_str(&t[rest..]);
        }
    }
    out
}

#[test]
fn jacobi_eigen_matches_a_known_spectrum() {
    // A = Q diag(1, 4, 9) Q^T with a rotation Q.
    let (c, s) = (0.6f64, 0.8f64);
    let q = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let d = [1.0, 4.0, 9.0];
    let a: Vec<Vec<f64>> = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| (0..3).map(|k| q[i][k] * d[k] * q[j][k]).sum())
                .collect()
        })
        .collect();
    let (values, _) = symmetric_eigen(&a);
    for (v, w) in values.iter().zip(d) {
        assert!((v - w).abs() < 1e-12, "{values:?}");
    }
    let (sigma, u) = smallest_singular(&[vec![3.0, 0.0], vec![0.0, 0.5]]);
    assert!((sigma - 0.5).abs() < 1e-15);
    assert!((u[1].abs() - 1.0).abs() < 1e-12);
}

#[test]
fn paper_layout_covers_every_singularity_found() {
    let r = check_rank_coverage(&model(&spec("puma560")), 12);
    assert!(r.singular.len() >= 3, "found {}", r.singular.len());
    assert!(r.uncovered.is_empty(), "{:?}", r.uncovered);
    assert!(r.useless_virtual.is_empty(), "{:?}", r.useless_virtual);
    assert!(r.duplicates.is_empty());
    for p in &r.singular {
        assert!(p.real_sigma < 1e-6 * r.scale);
        assert!(p.augmented_sigma > 0.1, "{p:?}");
    }
}

#[test]
fn wrist_joint_alone_leaves_the_position_singularities_uncovered() {
    let src = drop_virtual(
        &drop_virtual(&drop_virtual(&spec("puma560"), "v1"), "v2"),
        "v3",
    );
    let m = model(&src);
    assert_eq!(m.n_virtual(), 1, "only v4 left");
    let r = check_rank_coverage(&m, 12);
    assert!(
        !r.uncovered.is_empty(),
        "elbow/head singularities must be reported"
    );
    for p in &r.uncovered {
        // The lost direction of an uncovered point is a position direction.
        let lin: f64 = p.lost_direction[..3].iter().map(|x| x * x).sum();
        assert!(lin > 0.99, "{p:?}");
    }
}

#[test]
fn a_virtual_joint_on_a_real_axis_is_reported_as_a_duplicate() {
    // A virtual revolute about the base z axis through the origin: joint 1's axis.
    let src = spec("puma560").replacen(
        "[control_point]",
        "[[virtual_joints]]\nname = \"vz\"\nkind = \"revolute\"\nafter = \"base\"\naxis = [0.0, 0.0, 1.0]\ninertia = 1.0\nstiffness = 10.0\n\n[control_point]",
        1,
    );
    let r = check_rank_coverage(&model(&src), 8);
    assert!(
        r.duplicates.iter().any(|(v, q)| v == "vz" && q == "q1"),
        "{:?}",
        r.duplicates
    );
    assert!(r.useless_virtual.contains(&"vz".to_string()));
}

#[test]
fn check_prints_the_warning_with_what_to_change() {
    let src = drop_virtual(
        &drop_virtual(&drop_virtual(&spec("puma560"), "v1"), "v2"),
        "v3",
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("coverage");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("wrist_only.toml");
    std::fs::write(&p, src).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(["check", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "a coverage gap is a warning, not a rejection"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("do not restore rank"), "{err}");
    assert!(err.contains("add a virtual joint along it"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("NOT covered"), "{out}");
}

/// The shipped layouts of the modern arms (`vjoint suggest`'s output) restore rank at every
/// family of their real arm, by faer's SVD (not the analysis' Jacobi solver): at every
/// configuration found, and along each family away from them (sliding the joints its
/// condition does not involve, where the real arm stays singular).
#[test]
fn shipped_modern_layouts_cover_every_family_by_the_reference() {
    for (plain, augmented) in [("ur5e_plain", "ur5e"), ("panda_plain", "panda")] {
        let real = model(&spec(plain));
        let full = model(&spec(augmented));
        let a = vjoint::singular::analyse(&real, &vjoint::singular::SearchOptions::default());
        assert!(a.families.len() >= 3, "{plain}: {:?}", a.families);
        let sigma = |m: &vjoint_model::Model, q: &[f64]| {
            let qa = m.augment(q, 0.0);
            *vjoint_reference::task_jacobian(m, &qa)
                .singular_values()
                .unwrap()
                .last()
                .unwrap()
        };
        let mut worst = f64::INFINITY;
        for f in &a.families {
            let mut qs: Vec<Vec<f64>> = f.points.iter().map(|p| p.q.clone()).collect();
            let base = f.points[0].q.clone();
            for k in 0..4 {
                let mut q = base.clone();
                for (i, x) in q.iter_mut().enumerate() {
                    if !f.joints.contains(&i) {
                        *x += 0.7 * (k as f64 + 1.0) * (1.0 + i as f64 * 0.3);
                    }
                }
                qs.push(q);
            }
            for q in &qs {
                let s_real = sigma(&real, q);
                assert!(
                    s_real < 1e-6 * a.scale,
                    "{plain}: {}: real arm not singular ({s_real:e}) at {q:?}",
                    f.condition
                );
                let s = sigma(&full, q);
                worst = worst.min(s / a.scale);
                assert!(
                    s > 1e-2 * a.scale,
                    "{augmented}: {}: augmented sigma {s:e} at {q:?}",
                    f.condition
                );
            }
        }
        eprintln!(
            "{augmented}: smallest augmented singular value / scale at the families: {worst:.3e}"
        );
        // And `vjoint check` says so, family by family.
        let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
            .args([
                "check",
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join(format!("generated/robots/{augmented}.toml"))
                    .to_str()
                    .unwrap(),
            ])
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.contains("NOT covered"), "{out}");
        assert_eq!(out.matches("; covered").count(), a.families.len(), "{out}");
    }
}

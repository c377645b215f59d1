//! Singular families (`vjoint::singular`), their coverage (`vjoint check`) and the proposed
//! layout (`vjoint suggest`). Every verdict is checked against the faer reference's singular
//! values (an SVD, not the analysis' own Jacobi eigen-solver).

use std::path::Path;
use std::process::Command;

use vjoint::singular::{Analysis, Loss, SearchOptions, analyse};
use vjoint_model::Model;

fn path(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn load(rel: &str) -> Model {
    vjoint_model::load(path(rel)).unwrap().model
}

/// Singular values (descending) of the task Jacobian of `model` at real `q`, by faer's SVD.
fn reference_sigmas(model: &Model, q: &[f64]) -> Vec<f64> {
    let qa = model.augment(q, 0.0);
    vjoint_reference::task_jacobian(model, &qa)
        .singular_values()
        .unwrap()
}

fn reference_min(model: &Model, q: &[f64]) -> f64 {
    *reference_sigmas(model, q).last().unwrap()
}

/// Every point of every family is singular by the reference, and its lost direction and null
/// motion are what they say: `u^T J = 0`, `J v = 0` (square arms).
fn check_points(model: &Model, a: &Analysis, tol: f64) {
    let plain = model.without_virtual_joints();
    for f in &a.families {
        for p in &f.points {
            let s = reference_min(&plain, &p.q);
            assert!(
                s < tol * a.scale,
                "{}: sigma {s:e} at {:?}",
                f.condition,
                p.q
            );
            let j = vjoint_reference::to_rows(&vjoint_reference::task_jacobian(&plain, &p.q));
            for c in 0..plain.n_real() {
                let ut_j: f64 = (0..j.len()).map(|r| p.lost_direction[r] * j[r][c]).sum();
                assert!(
                    ut_j.abs() < tol * a.scale,
                    "{}: u^T J = {ut_j:e}",
                    f.condition
                );
            }
            if j.len() == plain.n_real() {
                for row in &j {
                    let jv: f64 = row.iter().zip(&p.null_motion).map(|(x, y)| x * y).sum();
                    assert!(jv.abs() < tol * a.scale, "{}: J v = {jv:e}", f.condition);
                }
            }
        }
    }
}

fn family<'a>(a: &'a Analysis, condition: &str) -> &'a vjoint::singular::Family {
    a.families
        .iter()
        .find(|f| f.condition.contains(condition))
        .unwrap_or_else(|| {
            let names: Vec<&str> = a.families.iter().map(|f| f.condition.as_str()).collect();
            panic!("no family with {condition:?}; found {names:?}")
        })
}

#[test]
fn puma560_has_its_three_families_named() {
    let m = load("generated/robots/puma560_plain.toml");
    let a = analyse(&m, &SearchOptions::default());
    assert_eq!(a.families.len(), 3, "{:?}", a.families);
    check_points(&m, &a, 1e-10);
    let wrist = family(&a, "s5 = 0");
    assert_eq!(wrist.joints, [4]);
    assert_eq!(wrist.loss, Loss::Orientation);
    assert_eq!(wrist.label, "wrist");
    let elbow = family(&a, "d4 c3 - a3 s3 = 0");
    assert_eq!(elbow.joints, [2]);
    assert_eq!(elbow.loss, Loss::Position);
    let head = family(
        &a,
        "the wrist centre (the control point) in the plane of the axes of q1 and q2",
    );
    assert_eq!(head.joints, [1, 2]);
    assert_eq!(head.loss, Loss::Position);
    // The published conditions hold at every point (an independent check of the names):
    // elbow d4 c3 - a3 s3 = 0 and head a2 c2 + d4 s23 + a3 c23 = 0 (modified DH, AKB numbers).
    let (a2, a3, d4) = (0.4318, -0.0203, 0.4331);
    for p in &elbow.points {
        assert!(
            (d4 * p.q[2].cos() - a3 * p.q[2].sin()).abs() < 1e-10,
            "{:?}",
            p.q
        );
    }
    for p in &head.points {
        let (q2, q3) = (p.q[1], p.q[2]);
        let r = a2 * q2.cos() + d4 * (q2 + q3).sin() + a3 * (q2 + q3).cos();
        assert!(r.abs() < 1e-10, "{r:e} at {:?}", p.q);
    }
    for p in &wrist.points {
        assert!(p.q[4].sin().abs() < 1e-9);
        // The lost rotation is about x4, and q4 against q6 does nothing.
        assert!(
            (p.null_motion[3] + p.null_motion[5]).abs() < 1e-6,
            "{:?}",
            p.null_motion
        );
    }
}

#[test]
fn ur5_has_its_three_families_named() {
    let m = load("tests/data/ur5.toml");
    let a = analyse(&m, &SearchOptions::default());
    assert_eq!(a.families.len(), 3, "{:?}", a.families);
    check_points(&m, &a, 1e-10);
    assert_eq!(family(&a, "s5 = 0").label, "wrist");
    assert_eq!(family(&a, "s3 = 0").joints, [2]);
    let shoulder = family(&a, "in the plane of the axes of q1 and q2");
    assert_eq!(shoulder.joints, [1, 2, 3]);
    // Published: a2 c2 + a3 c23 + d5 s234 = 0 (standard DH, UR5 numbers).
    let (a2, a3, d5) = (-0.425, -0.39225, 0.09465);
    for p in &shoulder.points {
        let (q2, q3, q4) = (p.q[1], p.q[2], p.q[3]);
        let r = a2 * q2.cos() + a3 * (q2 + q3).cos() + d5 * (q2 + q3 + q4).sin();
        assert!(r.abs() < 1e-10, "{r:e} at {:?}", p.q);
    }
}

#[test]
fn ur5e_has_its_three_families_named() {
    let m = load("generated/robots/ur5e_plain.toml");
    let a = analyse(&m, &SearchOptions::default());
    assert_eq!(a.families.len(), 3, "{:?}", a.families);
    check_points(&m, &a, 1e-10);
    let wrist = family(&a, "s5 = 0");
    assert_eq!(
        (wrist.label.as_str(), wrist.joints.as_slice()),
        ("wrist", &[4][..])
    );
    let elbow = family(&a, "s3 = 0");
    assert_eq!(
        (elbow.label.as_str(), elbow.joints.as_slice()),
        ("elbow", &[2][..])
    );
    let shoulder = family(&a, "in the plane of the axes of q1 and q2");
    assert_eq!(shoulder.label, "shoulder (head)");
    assert_eq!(shoulder.joints, [1, 2, 3]);
    // Published (UR family, standard DH): det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234), with
    // the UR5e's numbers from UR's DH table.
    let (a2, a3, d5) = (-0.425, -0.3922, 0.0997);
    for p in &shoulder.points {
        let (q2, q3, q4) = (p.q[1], p.q[2], p.q[3]);
        let r = a2 * q2.cos() + a3 * (q2 + q3).cos() + d5 * (q2 + q3 + q4).sin();
        assert!(r.abs() < 1e-10, "{r:e} at {:?}", p.q);
    }
    for p in &elbow.points {
        assert!(p.q[2].sin().abs() < 1e-9, "{:?}", p.q);
    }
    for p in &wrist.points {
        assert!(p.q[4].sin().abs() < 1e-9, "{:?}", p.q);
    }
}

/// The Panda with its 6-D task is redundant by one: its Jacobian loses rank only where two
/// conditions hold. Each family is checked against facts computed from Franka's DH lengths
/// alone, not from the analysis.
#[test]
fn panda_has_its_three_families_named() {
    let m = load("generated/robots/panda_plain.toml");
    let a = analyse(&m, &SearchOptions::default());
    assert_eq!(a.families.len(), 3, "{:?}", a.families);
    // Points that stalled just below the zero threshold are kept (1e-6 of the scale).
    check_points(&m, &a, 1e-6);
    for f in &a.families {
        assert_eq!(f.loss, Loss::Position, "{}", f.condition);
    }
    let sub = |x: [f64; 3], y: [f64; 3]| [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
    let norm = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    // Franka's modified DH lengths.
    let (d3, a4, a5, d5): (f64, f64, f64, f64) = (0.316, 0.0825, -0.0825, 0.384);

    // The stretched elbow: the shoulder centre S (axes 1, 2, 3 meet at frame 1's origin) and
    // the wrist centre W (axes 5 and 6 meet at frame 5's origin) at their largest distance,
    // sqrt(a4^2 + d3^2) + sqrt(a5^2 + d5^2), which q4 alone sets; and s5 = 0.
    let elbow = family(&a, "stretched at q4");
    assert_eq!(elbow.label, "elbow");
    assert_eq!(elbow.joints, [3, 4]);
    assert!(elbow.condition.contains("s5 = 0"), "{}", elbow.condition);
    let reach = (a4 * a4 + d3 * d3).sqrt() + (a5 * a5 + d5 * d5).sqrt();
    // In frame 3, S - E and W - E (E the origin of frame 4, on the axis of q4) antiparallel.
    let q4_stretched = wrap((-d3).atan2(-a4) + std::f64::consts::PI - d5.atan2(a5));
    assert!(
        elbow.condition.contains(&format!("q4 = {q4_stretched:.4}")),
        "{} (want q4 = {q4_stretched:.4})",
        elbow.condition
    );
    for p in &elbow.points {
        let k = vjoint_reference::kinematics::forward_kinematics(&m, &p.q);
        let (s, w) = (k.link_frames[0].translation, k.link_frames[4].translation);
        assert!((norm(sub(w, s)) - reach).abs() < 1e-6, "{:?}", p.q);
        assert!((p.q[3] - q4_stretched).abs() < 1e-3, "{:?}", p.q);
        assert!(p.q[4].sin().abs() < 1e-3, "{:?}", p.q);
        // The arm cannot reach further: the lost position is along the shoulder-wrist line.
        let sw = sub(w, s);
        let along: f64 = (0..3).map(|i| p.lost_axis[i] * sw[i]).sum::<f64>() / norm(sw);
        assert!((along.abs() - 1.0).abs() < 1e-6, "{:?}", p.lost_axis);
    }

    // The shoulder alignment: s2 = 0 puts the axes of q1 and q3 on one line (two columns of J
    // equal), leaving six distinct joints, singular on one more condition.
    let aligned = family(&a, "s2 = 0 (the axes of q1 and q3 aligned)");
    assert_eq!(aligned.label, "alignment");
    assert_eq!(aligned.joints, [1, 2, 3, 4, 5]);
    for p in &aligned.points {
        assert!(p.q[1].sin().abs() < 1e-3, "{:?}", p.q);
        let j = vjoint_reference::to_rows(&vjoint_reference::task_jacobian(&m, &p.q));
        let col = |c: usize| -> Vec<f64> { j.iter().map(|r| r[c]).collect() };
        let (c1, c3) = (col(0), col(2));
        let apart = |sign: f64| {
            c1.iter()
                .zip(&c3)
                .map(|(x, y)| (x - sign * y).abs())
                .fold(0.0, f64::max)
        };
        let diff = apart(1.0).min(apart(-1.0));
        assert!(diff < 1e-3, "columns 1 and 3 differ by {diff:e}");
    }

    // c5 = 0 with a condition on q4 and q6: the shoulder line.
    let line = family(&a, "c5 = 0");
    assert_eq!(line.label, "shoulder line");
    assert_eq!(line.joints, [3, 4, 5]);
    for p in &line.points {
        assert!(p.q[4].cos().abs() < 1e-3, "{:?}", p.q);
    }
    // There and at the stretched elbow, a force through the shoulder centre along the lost
    // direction does no work on any joint: its line meets the axes of q4..q7 (and those of
    // q1..q3 at the centre). Distances from the reference's axes.
    let cross = |x: [f64; 3], y: [f64; 3]| {
        [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ]
    };
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    for f in [line, elbow] {
        for p in &f.points {
            let k = vjoint_reference::kinematics::forward_kinematics(&m, &p.q);
            let s = k.link_frames[0].translation;
            for ax in &k.axes[3..] {
                let c = cross(p.lost_axis, ax.axis);
                let d = dot(sub(ax.point, s), c).abs() / dot(c, c).sqrt();
                // (Within 0.1 mm: a kept point that stalled at sigma 1e-6 lies 1.2e-5 m off;
                // off the family the distances are tenths of a metre.)
                assert!(d < 1e-4, "{}: {d:e} from an axis at {:?}", f.condition, p.q);
            }
        }
    }
    // Bounded work, said: starts that gave up are listed with their iterations.
    let st = &a.stats;
    assert_eq!(st.converged + st.gave_up.len(), st.starts);
    assert!(st.iterations <= st.starts * SearchOptions::default().max_iterations);
}

fn wrap(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

#[test]
fn planar_arm_has_its_stretched_family() {
    let m = load("generated/robots/planar2.toml");
    let a = analyse(&m, &SearchOptions::default());
    assert_eq!(a.families.len(), 1, "{:?}", a.families);
    check_points(&m, &a, 1e-10);
    let f = family(&a, "s2 = 0");
    assert_eq!(f.joints, [1]);
    assert_eq!(f.loss, Loss::Position);
    // The tip cannot move along the arm: the lost direction is along link 1 (= link 2).
    for p in &f.points {
        let along = [p.q[0].cos(), p.q[0].sin()];
        let d = along[0] * p.lost_direction[0] + along[1] * p.lost_direction[1];
        assert!((d.abs() - 1.0).abs() < 1e-9, "{:?}", p.lost_direction);
    }
}

#[test]
fn coverage_verdicts_hold_by_the_reference_at_every_family() {
    // The paper's layout: covered everywhere; the wrist joint alone: only the wrist.
    let full = load("generated/robots/puma560.toml");
    let r = vjoint::coverage::check_rank_coverage(&full, 24);
    assert_eq!(r.families.len(), 3);
    for fc in &r.families {
        assert!(fc.covered, "{}", fc.family.condition);
        for p in &fc.family.points {
            assert!(reference_min(&full, &p.q) > 0.1, "{}", fc.family.condition);
        }
    }
    let src = std::fs::read_to_string(path("generated/robots/puma560.toml")).unwrap();
    let wrist_only = vjoint::suggest::splice(
        &src,
        "[[virtual_joints]]\nname = \"v4\"\nkind = \"revolute\"\nafter = \"q4\"\naxis = [1.0, 0.0, 0.0]\ninertia = 1.0\nstiffness = 10000.0\n",
    );
    let m = vjoint_model::from_toml_str(&wrist_only, "wrist_only.toml")
        .unwrap()
        .model;
    assert_eq!(m.n_virtual(), 1);
    let r = vjoint::coverage::check_rank_coverage(&m, 24);
    for fc in &r.families {
        let want = fc.family.label == "wrist";
        assert_eq!(fc.covered, want, "{}", fc.family.condition);
        for p in &fc.family.points {
            let s = reference_min(&m, &p.q);
            assert_eq!(s > 1e-6 * r.scale, want, "{}: {s:e}", fc.family.condition);
        }
    }
}

/// A random standard-DH chain as TOML: `n` joints (`prismatic` of them prismatic, spread),
/// `nv` base prismatic / wrist revolute virtual joints, full task.
fn random_chain(seed: u64, n: usize, prismatic: usize, nv: usize) -> String {
    let mut x = seed | 1;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut s = format!("name = \"chain{n}\"\ndh = \"standard\"\n");
    for i in 0..n {
        let kind = if i % (n / prismatic.max(1)).max(1) == 1
            && i / (n / prismatic.max(1)).max(1) < prismatic
        {
            "prismatic"
        } else {
            "revolute"
        };
        let alpha = [
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
        ][(next() * 3.0) as usize % 3];
        s.push_str(&format!(
            "[[joints]]\nname = \"j{i}\"\nkind = \"{kind}\"\na = {:.3}\nalpha = {alpha}\nd = {:.3}\n[joints.link]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = {{ xx = 0.01, yy = 0.01, zz = 0.01 }}\n\n",
            0.4 * next() - 0.1,
            0.3 * next()
        ));
    }
    for k in 0..nv {
        let (kind, after) = if k < 3 {
            ("prismatic", "base".to_string())
        } else {
            ("revolute", format!("j{}", n - 1 - (k - 3) % n))
        };
        let axis = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]][k % 3];
        s.push_str(&format!(
            "[[virtual_joints]]\nname = \"v{k}\"\nkind = \"{kind}\"\nafter = \"{after}\"\naxis = [{:.1}, {:.1}, {:.1}]\ninertia = 10.0\nstiffness = 1000.0\n\n",
            axis[0], axis[1], axis[2]
        ));
    }
    s.push_str(&format!(
        "[control_point]\nframe = \"j{}\"\noffset = [0.0, 0.0, 0.1]\n",
        n - 1
    ));
    s
}

#[test]
fn the_search_is_bounded_on_long_chains() {
    for (n, prismatic, nv) in [(7, 2, 4), (12, 2, 6)] {
        for seed in [1u64, 2, 3] {
            let src = random_chain(seed * 7919 + n as u64, n, prismatic, nv);
            let m = vjoint_model::from_toml_str(&src, "chain.toml")
                .unwrap_or_else(|e| panic!("{e:?}\n{src}"))
                .model;
            let opts = SearchOptions::default();
            let r = vjoint::coverage::check_rank_coverage(&m, opts.starts);
            let st = &r.stats;
            assert_eq!(st.starts, opts.starts);
            assert!(st.iterations <= opts.starts * opts.max_iterations, "{st:?}");
            assert_eq!(st.converged + st.gave_up.len(), opts.starts, "{st:?}");
            for g in &st.gave_up {
                assert!(
                    g.iterations <= opts.max_iterations && g.sigma.is_finite(),
                    "{g:?}"
                );
            }
            // Work: per iteration one gradient (2n + 1 Jacobians) and at most 8 line-search
            // steps; per converged start its vectors and the dependency test (4n); plus the
            // naming scans (180 samples + 60 golden steps per minimum, each with a
            // dependency test) of each family.
            let per_start = opts.max_iterations * (2 * n + 1 + 8) + 2 * n + 2 + 4 * n + 2;
            let naming = r.families.len() * (180 + 20 * (120 + 4 * n + 1));
            let bound = 16 + opts.starts * per_start + naming;
            assert!(
                st.jacobian_evaluations <= bound,
                "{} > {bound}",
                st.jacobian_evaluations
            );
            // Points that stalled below zero count as singular: the threshold is 1e-6 scale.
            check_points(
                &m,
                &vjoint::singular::Analysis {
                    scale: r.scale,
                    zero: 1e-6 * r.scale,
                    families: r.families.iter().map(|f| f.family.clone()).collect(),
                    stats: st.clone(),
                },
                1e-6,
            );
        }
    }
}

fn suggest_and_verify(rel: &str, max_joints: usize) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("suggest");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(Path::new(rel).file_name().unwrap());
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args([
            "suggest",
            path(rel).to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("covers family"), "{stdout}");
    let m = load(out.to_str().unwrap());
    assert!(
        m.n_virtual() >= 1 && m.n_virtual() <= max_joints,
        "{}",
        m.n_virtual()
    );
    // Full rank, by faer's SVD, at every configuration of every family of the real arm.
    let a = analyse(&load(rel), &SearchOptions::default());
    assert!(!a.families.is_empty());
    for f in &a.families {
        for p in &f.points {
            let s = reference_min(&m, &p.q);
            assert!(
                s > 1e-3 * a.scale,
                "{rel}: {}: {s:e} at {:?}",
                f.condition,
                p.q
            );
        }
        // And at configurations of the family away from the ones found: slide the joints the
        // condition does not involve (the family's zero set is a cylinder along them).
        let base = &f.points[0].q;
        for k in 0..4 {
            let mut q = base.clone();
            for (i, x) in q.iter_mut().enumerate() {
                if !f.joints.contains(&i) {
                    *x += 0.7 * (k as f64 + 1.0) * (1.0 + i as f64 * 0.3);
                }
            }
            assert!(reference_min(&m.without_virtual_joints(), &q) < 1e-8 * a.scale);
            let s = reference_min(&m, &q);
            assert!(s > 1e-3 * a.scale, "{rel}: {}: {s:e} at {q:?}", f.condition);
        }
    }
    // `vjoint check` on the proposal says covered at every family.
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(["check", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stdout.contains("NOT covered"), "{stdout}");
    assert!(!stderr.contains("do not restore rank"), "{stderr}");
    assert_eq!(
        stdout.matches("; covered").count(),
        a.families.len(),
        "{stdout}"
    );
}

#[test]
fn suggest_covers_the_puma_with_at_most_the_papers_four() {
    suggest_and_verify("generated/robots/puma560_plain.toml", 4);
}

#[test]
fn suggest_covers_the_ur5_with_at_most_four() {
    suggest_and_verify("tests/data/ur5.toml", 4);
}

#[test]
fn suggest_covers_the_ur5e_with_at_most_four() {
    suggest_and_verify("generated/robots/ur5e_plain.toml", 4);
}

#[test]
fn suggest_covers_the_panda_with_at_most_three() {
    suggest_and_verify("generated/robots/panda_plain.toml", 3);
}

#[test]
fn suggest_covers_the_planar_arm_with_one() {
    suggest_and_verify("generated/robots/planar2.toml", 1);
}

#[test]
fn suggest_keeps_the_input_comments_and_replaces_old_virtual_joints() {
    let src = std::fs::read_to_string(path("generated/robots/puma560.toml")).unwrap();
    let out = vjoint::suggest::splice(&src, "# new\n");
    assert!(!out.contains("[[virtual_joints]]"), "{out}");
    assert!(out.contains("# PUMA 560, Armstrong, Khatib & Burdick"));
    assert!(
        out.contains("# The wrist centre: frames 4, 5 and 6 share their origin.\n[control_point]")
    );
    assert!(!out.contains("# v4: revolute about x of frame 4"));
    let at_new = out.find("# new").unwrap();
    assert!(at_new < out.find("[control_point]").unwrap());
}

#[test]
fn suggest_prints_the_spec_without_output_and_refuses_a_bad_spec() {
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args([
            "suggest",
            path("generated/robots/planar2.toml").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    let spec = out
        .split("--- augmented spec ---\n")
        .nth(1)
        .expect("the spec follows");
    let m = vjoint_model::from_toml_str(spec, "printed.toml")
        .unwrap()
        .model;
    assert_eq!(m.n_virtual(), 1);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("suggest");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\ndh = \"sideways\"\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(["suggest", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
}

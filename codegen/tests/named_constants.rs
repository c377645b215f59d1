//! The folded inertial constants the generator names: for every named constant of every
//! shipped spec and of seeded random chains, the spec quantities its label names, read here
//! straight from the model (mass, centre of mass, inertia about it, rotor inertia, the DH
//! lengths or URDF origin, gravity) and
//! combined by the label's polynomial, give its value; and the generated source declares each
//! one once, with that value, and writes no literal of it anywhere else. The regrouped
//! parameters the labels read (`XXR3`, ...) are checked against their expression over the
//! spec's parameters where they write one (their dynamics against the reference elsewhere).

use vjoint_codegen::expr::{DerivedKind, NamedConstant};
use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_model::Model;
use vjoint_test_support::Rng;
use vjoint_test_support::chain::{RandomOptions, random_model};

fn shipped(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../generated/robots")
        .join(format!("{name}.toml"));
    vjoint_model::load(&p).expect("shipped spec").model
}

/// The value of a spec parameter named as the labels name them, from the model itself:
/// `m{i}`, `rc{i}{x|y|z}`, `I{ab}{i}` (about the centre of mass), `Ir{i}` (rotor), `a{i}` and
/// `d{i}` (DH row), `o{i}{x|y|z}` (URDF origin), `g{x|y|z}`, and virtual joint `i`'s `Iv{i}`,
/// `v{i}a{x|y|z}` (axis), `v{i}o{x|y|z}` (origin).
fn parameter(model: &Model, name: &str) -> Option<f64> {
    let axis = |c: char| "xyz".find(c);
    if let Some(a) = name
        .strip_prefix('g')
        .and_then(|r| r.chars().next())
        .and_then(axis)
        && name.len() == 2
    {
        return Some(model.gravity[a]);
    }
    let split = |prefix: &str| -> Option<(usize, String)> {
        let rest = name.strip_prefix(prefix)?;
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let joint: usize = digits.parse().ok()?;
        Some((joint.checked_sub(1)?, rest[digits.len()..].to_owned()))
    };
    if let Some((j, tail)) = split("m")
        && tail.is_empty()
    {
        return Some(model.joints.get(j)?.link.mass);
    }
    if let Some((j, tail)) = split("Ir")
        && tail.is_empty()
    {
        return Some(model.joints.get(j)?.rotor_inertia);
    }
    if let Some((j, tail)) = split("a")
        && tail.is_empty()
    {
        return model.joints.get(j)?.placement.dh().map(|r| r.a);
    }
    if let Some((j, tail)) = split("d")
        && tail.is_empty()
    {
        return model.joints.get(j)?.placement.dh().map(|r| r.d);
    }
    if let Some((j, tail)) = split("o") {
        let a = axis(tail.chars().next()?)?;
        return model.joints.get(j)?.placement.urdf().map(|u| u.xyz[a]);
    }
    if let Some((j, tail)) = split("rc") {
        let a = axis(tail.chars().next()?)?;
        return Some(model.joints.get(j)?.link.com[a]);
    }
    // Virtual joint i (spec order): `Iv{i}` (inertia), `v{i}a{x|y|z}` (axis), `v{i}o{x|y|z}`
    // (origin).
    if let Some((v, tail)) = split("Iv")
        && tail.is_empty()
    {
        return Some(model.virtual_joints.get(v)?.inertia);
    }
    if let Some((v, tail)) = split("v") {
        let mut ch = tail.chars();
        let (what, a) = (ch.next()?, axis(ch.next()?)?);
        let vj = model.virtual_joints.get(v)?;
        return match (what, ch.next()) {
            ('a', None) => Some(vj.axis[a]),
            ('o', None) => Some(vj.origin[a]),
            _ => None,
        };
    }
    // I{ab}{i}: the axes come before the joint number.
    let rest = name.strip_prefix('I')?;
    let mut ch = rest.chars();
    let (a, b) = (axis(ch.next()?)?, axis(ch.next()?)?);
    let j: usize = rest[2..].parse().ok()?;
    Some(model.joints.get(j.checked_sub(1)?)?.link.inertia[a][b])
}

/// Occurrences of `token` in `src` as a whole token (not inside a longer number or name).
fn literal_count(src: &str, token: &str) -> usize {
    let part = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
    src.match_indices(token)
        .filter(|(i, _)| {
            let before = src[..*i].chars().next_back();
            let after = src[i + token.len()..].chars().next();
            !before.is_some_and(part) && !after.is_some_and(part)
        })
        .count()
}

/// Checks every named constant of `model`; returns how many there are.
fn check(model: &Model) -> usize {
    let k = Kernels::build(model);
    let outputs: Vec<_> = Kernel::ALL.iter().flat_map(|&kn| k.outputs(kn)).collect();
    let named: Vec<NamedConstant> = k.graph.constant_names(&outputs);
    let derived = k.graph.derived_parameters();
    for n in &named {
        if let Some(d) = &n.derived {
            // A derived parameter: its expression over the spec's parameters (and the
            // body-frame parameters, each checked here against its own), where it writes one,
            // gives its value.
            assert_eq!(d.value, n.value, "{}: {}", model.name, n.name);
            // (A reciprocal's expression is its pivot's, over any parameter.)
            let reciprocal = d.kind == DerivedKind::Reciprocal;
            let body = |p: &str| {
                derived
                    .get(p)
                    .filter(|d| reciprocal || d.kind == DerivedKind::Body)
                    .map(|d| d.value)
            };
            if let Some(e) = &d.expression {
                let want = e
                    .eval(&|p| parameter(model, p).or_else(|| body(p)))
                    .map(|v| if reciprocal { 1.0 / v } else { v })
                    .unwrap_or_else(|| {
                        panic!("{}: {} = {}: no spec value", model.name, n.name, e.render())
                    });
                let scale = e.parameters().count() as f64;
                assert!(
                    (want - n.value).abs() <= 1e-13 * scale * n.value.abs().max(1e-3),
                    "{}: {} = {} is {want} by the spec ({})",
                    model.name,
                    n.name,
                    n.value,
                    e.render()
                );
            }
            continue;
        }
        // Folds read the spec's parameters and the regrouped ones (their values as defined).
        let value = |p: &str| parameter(model, p).or_else(|| derived.get(p).map(|d| d.value));
        let want = n.label.eval(&value).unwrap_or_else(|| {
            panic!(
                "{}: {}: a parameter the spec has no value for",
                model.name,
                n.label.render()
            )
        });
        // The graph folded the same quantities in another order: rounding only.
        let scale = n.label.parameters().count() as f64;
        assert!(
            (want - n.value).abs() <= 1e-13 * scale * n.value.abs().max(1e-3),
            "{}: {} = {} is {want} by the spec",
            model.name,
            n.name,
            n.value
        );
        // A fold, or one parameter that a fold rounded to other digits (`d2 - (d2 + d3)`).
        let rounded = n.name.starts_with("FOLD_") && want.abs().to_bits() != n.value.to_bits();
        assert!(
            n.value > 0.0 && (n.label.is_fold() || rounded),
            "{}: {}",
            model.name,
            n.name
        );
    }
    let mut names: Vec<&str> = named.iter().map(|n| n.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), named.len(), "{}: names are unique", model.name);
    // The source: one item per named constant, its literal nowhere else.
    let src = vjoint_codegen::generate(model).expect("generates").source;
    for n in &named {
        let item = format!("pub const {}: f64 = {:?};", n.name, n.value);
        assert_eq!(src.matches(&item).count(), 1, "{}: {item}", model.name);
        let lit = format!("{:?}", n.value.abs());
        assert_eq!(
            literal_count(&src, &lit),
            1,
            "{}: the literal {lit} of {} is still written in the kernels",
            model.name,
            n.name
        );
        assert!(
            literal_count(&src, &n.name) > 1,
            "{}: {} is declared but never used",
            model.name,
            n.name
        );
    }
    named.len()
}

#[test]
fn named_constants_of_the_shipped_robots_are_what_their_labels_say() {
    // Every shipped spec (the folder, so a new robot is covered without editing this list).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("generated/robots")
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    assert!(names.len() >= 3, "{names:?}");
    let mut counts = Vec::new();
    for name in &names {
        counts.push((name.clone(), check(&shipped(name))));
    }
    eprintln!("named constants per robot: {counts:?}");
    // The plain PUMA's folds the issue quotes get names.
    let model = shipped("puma560_plain");
    let src = vjoint_codegen::generate(&model).expect("generates").source;
    assert!(src.contains("/// `MYR5 = -m6 * rc6z`\npub const MYR5: f64 = -0.0028799999999999997;"));
    assert!(src.contains("pub const M2_RC2Y: f64 = 0.10439999999999999;"));
}

#[test]
fn named_constants_of_random_chains_are_what_their_labels_say() {
    let mut rng = Rng::new(14);
    let mut total = 0;
    for _ in 0..12 {
        let model = random_model(&mut rng, &RandomOptions::default());
        total += check(&model);
    }
    assert!(total > 0, "random chains name some constants");
}

//! insta snapshots of the generated source of every shipped robot: any change to the output of
//! the generator shows up as a reviewed diff (`cargo insta review`). CI runs with
//! `INSTA_UPDATE=no`, so an unreviewed change fails.
//!
//! The source is generated exactly as `generated/build.rs` does (same spec path in the header,
//! same kernel path, the batch kernels for the robots of `vjoint_generated::BATCH_ROBOTS`), so
//! the snapshot is the file the build compiles.

use vjoint_codegen::{GenerateOptions, generate_with};

fn snapshot(robot: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("generated");
    let rel = format!("robots/{robot}.toml");
    let model = vjoint_model::load(dir.join(&rel)).unwrap().model;
    let opts = GenerateOptions {
        spec_name: rel,
        batch: has_batch(robot),
        ..GenerateOptions::default()
    };
    generate_with(&model, &opts).unwrap().source
}

/// Whether the shipped module of `robot` has the batch kernels.
fn has_batch(robot: &str) -> bool {
    vjoint_generated::BATCH_ROBOTS.contains(&robot)
}

#[test]
fn puma560_source() {
    insta::assert_snapshot!("puma560", snapshot("puma560"));
}

#[test]
fn puma560_plain_source() {
    insta::assert_snapshot!("puma560_plain", snapshot("puma560_plain"));
}

#[test]
fn planar2_source() {
    insta::assert_snapshot!("planar2", snapshot("planar2"));
}

#[test]
fn ur5e_source() {
    insta::assert_snapshot!("ur5e", snapshot("ur5e"));
}

#[test]
fn ur5e_plain_source() {
    insta::assert_snapshot!("ur5e_plain", snapshot("ur5e_plain"));
}

#[test]
fn panda_source() {
    insta::assert_snapshot!("panda", snapshot("panda"));
}

#[test]
fn panda_plain_source() {
    insta::assert_snapshot!("panda_plain", snapshot("panda_plain"));
}

/// The batch kernels of one arm on their own (`<kernel>_lanes` and `<kernel>_batch`, from the
/// first to the last): the part of the plain PUMA's source a change to the batch emitter moves.
/// (The virtual PUMA's are in its whole-source snapshot; the other arms have none.)
fn batch_section(src: &str) -> String {
    let lines: Vec<&str> = src.lines().collect();
    let first = lines
        .iter()
        .position(|l| l.starts_with("pub fn mass_matrix_lanes"))
        .expect("the batch kernels are emitted");
    let start = (0..first)
        .rev()
        .take_while(|&i| lines[i].starts_with("///") || lines[i].starts_with("#["))
        .last()
        .unwrap_or(first);
    let last = lines
        .iter()
        .position(|l| l.starts_with("pub fn operational_space_inertia_batch"))
        .expect("the last batch entry point");
    let end = (last..lines.len())
        .find(|&i| lines[i] == "}")
        .expect("its closing brace");
    lines[start..=end].join("\n")
}

#[test]
fn puma560_plain_batch_kernels() {
    insta::assert_snapshot!(
        "puma560_plain_batch",
        batch_section(&snapshot("puma560_plain"))
    );
}

/// Generation does not depend on the process: `vjoint generate`, run as a separate process
/// (its own hash seeds, allocation addresses and thread), writes byte for byte the source this
/// process generates. An iteration over a randomly seeded hash map, or anything keyed by an
/// address, would show up here; two generations in one process could not differ.
#[test]
fn another_process_generates_the_same_source() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("generated");
    for robot in vjoint_test_support::shipped::NAMES {
        let spec = format!("robots/{robot}.toml");
        let mut args = vec!["generate", &spec];
        if has_batch(robot) {
            args.push("--batch");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
            .current_dir(&dir)
            .args(&args)
            .output()
            .expect("vjoint runs");
        assert!(
            out.status.success(),
            "vjoint generate {robot}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs = String::from_utf8(out.stdout).expect("UTF-8 source");
        assert!(
            theirs == snapshot(robot),
            "{robot}: `vjoint generate` in another process wrote a different source"
        );
    }
}

/// The spec's text order carries no meaning beyond the order of the joints and of the virtual
/// joints: with the keys of every table shuffled, the optional tables moved to the front and
/// the virtual joints listed before the real ones, the generated source is the same.
#[test]
fn spec_text_order_does_not_change_the_source() {
    let mut rng = vjoint_test_support::Rng::new(11);
    for robot in vjoint_test_support::shipped::NAMES {
        let rel = format!("robots/{robot}.toml");
        let path = vjoint_test_support::shipped::path(robot);
        let text = std::fs::read_to_string(&path).expect("shipped spec");
        for round in 0..4 {
            let shuffled = reorder(&text, &mut rng);
            assert_ne!(shuffled, text, "{robot}: the reordering changed nothing");
            let model = vjoint_model::from_toml_str(&shuffled, &rel)
                .unwrap_or_else(|e| panic!("{robot} round {round}: {e}\n{shuffled}"))
                .model;
            let opts = GenerateOptions {
                spec_name: rel.clone(),
                batch: has_batch(robot),
                ..GenerateOptions::default()
            };
            assert!(
                generate_with(&model, &opts).expect("generates").source == snapshot(robot),
                "{robot} round {round}: the reordered spec generates a different source:\n{shuffled}"
            );
        }
    }
}

/// A spec's text with the same meaning: the top-level keys and the keys of every table in a
/// random order, `[control_point]` and `[task]` first, then the `[[virtual_joints]]`, then the
/// `[[joints]]` (each with its `[joints.link]`). Comment lines are dropped.
fn reorder(text: &str, rng: &mut vjoint_test_support::Rng) -> String {
    // Blocks: the top-level keys, then one block per table header (sub-tables join the block
    // of their array entry).
    let mut blocks: Vec<(String, Vec<String>)> = vec![(String::new(), Vec::new())];
    for line in text.lines() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if t.starts_with('[') && !t.starts_with("[joints.") {
            blocks.push((t.to_string(), Vec::new()));
        } else if t.starts_with("[joints.") {
            // A sub-table: a header of its own inside the current block.
            blocks.last_mut().unwrap().1.push(format!("\u{0}{t}"));
        } else {
            blocks.last_mut().unwrap().1.push(t.to_string());
        }
    }
    let shuffle = |rng: &mut vjoint_test_support::Rng, xs: &mut [String]| {
        for i in (1..xs.len()).rev() {
            xs.swap(i, rng.int(0, i));
        }
    };
    let mut out = String::new();
    let emit =
        |rng: &mut vjoint_test_support::Rng, out: &mut String, block: &(String, Vec<String>)| {
            if !block.0.is_empty() {
                out.push_str(&block.0);
                out.push('\n');
            }
            // Keys before and after a sub-table header are shuffled separately.
            let mut parts: Vec<Vec<String>> = vec![Vec::new()];
            for l in &block.1 {
                if let Some(h) = l.strip_prefix('\u{0}') {
                    parts.push(vec![h.to_string()]);
                } else {
                    parts.last_mut().unwrap().push(l.clone());
                }
            }
            for (k, mut part) in parts.into_iter().enumerate() {
                let first = usize::from(k > 0);
                shuffle(rng, &mut part[first..]);
                for l in part {
                    out.push_str(&l);
                    out.push('\n');
                }
            }
        };
    emit(rng, &mut out, &blocks[0]);
    for kind in [
        "[control_point]",
        "[task]",
        "[[virtual_joints]]",
        "[[joints]]",
    ] {
        for b in blocks[1..].iter().filter(|b| b.0 == kind) {
            emit(rng, &mut out, b);
        }
    }
    let kept: usize = blocks.iter().map(|b| b.1.len() + 1).sum();
    assert_eq!(out.lines().count() + 1, kept, "every line kept");
    out
}

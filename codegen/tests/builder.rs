//! The build-script API: files written only when their content changes, a changed virtual joint
//! changes the output, bad specs fail with the CLI's message, the index file.

use std::path::{Path, PathBuf};

use vjoint_codegen::configure;

fn shipped(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../generated/robots")
        .join(name);
    std::fs::read_to_string(p).unwrap()
}

/// A fresh scratch directory under the target dir (no tempfile dependency).
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("builder-{test}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn writes_only_when_content_changes_and_picks_up_a_changed_virtual_joint() {
    let dir = scratch("change");
    let spec = dir.join("planar2.toml");
    let out = dir.join("out");
    std::fs::write(&spec, shipped("planar2.toml")).unwrap();
    let builder = configure()
        .out_dir(&out)
        .emit_rerun_if_changed(false)
        .print_warnings(false);

    let first = builder.compile(&[&spec]).unwrap();
    assert_eq!(first.len(), 1);
    assert!(first[0].written, "first build writes the file");
    let file = out.join("planar2.rs");
    assert_eq!(first[0].file, file);
    let before = std::fs::read_to_string(&file).unwrap();
    assert!(before.contains("pub fn mass_matrix"));
    let mtime = std::fs::metadata(&file).unwrap().modified().unwrap();

    // Unchanged spec: the file is left alone (no needless recompilation downstream).
    let second = builder.compile(&[&spec]).unwrap();
    assert!(!second[0].written);
    assert_eq!(std::fs::metadata(&file).unwrap().modified().unwrap(), mtime);

    // Move the virtual joint: turn it to the y axis of link 2 and make it heavier.
    let src = std::fs::read_to_string(&spec).unwrap();
    let changed = src
        .replacen("axis = [1.0, 0.0, 0.0]", "axis = [0.0, 1.0, 0.0]", 1)
        .replacen("inertia = 2.0", "inertia = 3.0", 1);
    assert_ne!(src, changed);
    std::fs::write(&spec, changed).unwrap();
    let third = builder.compile(&[&spec]).unwrap();
    assert!(third[0].written, "a changed spec rewrites the kernels");
    let after = std::fs::read_to_string(&file).unwrap();
    assert_ne!(before, after);
    // The virtual joint's own inertia is the constant on its diagonal.
    assert!(after.contains("mass[2][2] = 3.0;"), "new inertia in M");
    assert!(before.contains("mass[2][2] = 2.0;"), "old inertia in M");
}

#[test]
fn bad_spec_fails_with_the_cli_message() {
    let dir = scratch("bad");
    let spec = dir.join("bad.toml");
    let src = shipped("planar2.toml").replacen("inertia = 2.0", "inertia = -2.0", 1);
    std::fs::write(&spec, &src).unwrap();
    let err = configure()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .compile(&[&spec])
        .unwrap_err();
    let direct = vjoint_model::load(&spec).unwrap_err().to_string();
    assert_eq!(err.to_string(), direct, "same text as vjoint check");
    assert!(
        err.to_string()
            .contains("virtual_joints[0].inertia: must be > 0")
    );
    // Debug (what a build script's `main() -> Result` prints) carries the message too.
    let debug = format!("{err:?}");
    assert!(debug.contains("virtual_joints[0].inertia"), "{debug}");
    assert!(
        !dir.join("out/planar2.rs").exists(),
        "nothing written on error"
    );
}

#[test]
fn every_spec_is_checked_and_names_must_be_unique() {
    let dir = scratch("dupes");
    let a = dir.join("a.toml");
    let b = dir.join("b.toml");
    std::fs::write(&a, shipped("planar2.toml")).unwrap();
    std::fs::write(&b, shipped("planar2.toml")).unwrap();
    let err = configure()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .print_warnings(false)
        .compile(&[&a, &b])
        .unwrap_err();
    assert!(err.to_string().contains("also defined by"), "{err}");
}

#[test]
fn index_file_exposes_one_module_per_robot() {
    let dir = scratch("index");
    let out = dir.join("out");
    let specs = [dir.join("planar2.toml"), dir.join("puma560.toml")];
    std::fs::write(&specs[0], shipped("planar2.toml")).unwrap();
    std::fs::write(&specs[1], shipped("puma560.toml")).unwrap();
    let outputs = configure()
        .out_dir(&out)
        .emit_rerun_if_changed(false)
        .print_warnings(false)
        .index_file("robots.rs")
        .compile(&specs)
        .unwrap();
    assert_eq!(outputs.len(), 2);
    let index = std::fs::read_to_string(out.join("robots.rs")).unwrap();
    for robot in ["planar2", "puma560"] {
        assert!(index.contains(&format!("pub mod {robot} {{")), "{index}");
        assert!(index.contains(&format!("{robot}.rs\");")), "{index}");
    }
}

#[test]
fn missing_out_dir_is_an_error_not_a_panic() {
    // Outside a build script OUT_DIR is not set (cargo test does not set it for this crate).
    if std::env::var_os("OUT_DIR").is_some() {
        return;
    }
    let dir = scratch("no-out-dir");
    let spec = dir.join("planar2.toml");
    std::fs::write(&spec, shipped("planar2.toml")).unwrap();
    let err = vjoint_codegen::compile(&spec).unwrap_err();
    assert!(err.to_string().contains("OUT_DIR"));
}

#[test]
fn generation_errors_are_reported_with_the_spec_not_panicked() {
    // A model whose name Rust refuses as a type name (validation may refuse it first; either
    // way generation must answer with an error naming the spec, never a panic).
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots/planar2.toml");
    let mut model = vjoint_model::load(&dir).unwrap().model;
    model.name = "Self".into();
    let opts = vjoint_codegen::GenerateOptions {
        spec_name: "robots/self.toml".into(),
        ..Default::default()
    };
    match vjoint_codegen::generate_with(&model, &opts) {
        Err(e @ vjoint_codegen::GenerateError::Unparsable { .. }) => {
            let text = e.to_string();
            assert!(text.starts_with("robots/self.toml: error:"), "{text}");
            assert!(text.contains("\"Self\""), "{text}");
            assert_eq!(text.lines().count(), 1, "{text}");
        }
        other => panic!("expected Unparsable, got {other:?}"),
    }

    // A kernel path that is not a Rust path: the builder reports it as the spec's error.
    let scratch_dir = scratch("kernel-path");
    let spec = scratch_dir.join("planar2.toml");
    std::fs::write(&spec, shipped("planar2.toml")).unwrap();
    let err = configure()
        .out_dir(scratch_dir.join("out"))
        .emit_rerun_if_changed(false)
        .print_warnings(false)
        .kernel_path("not a path!")
        .compile(&[&spec])
        .unwrap_err();
    assert!(
        err.message().contains("planar2.toml: error: kernel path"),
        "{}",
        err.message()
    );
    assert!(
        !scratch_dir.join("out/planar2.rs").exists(),
        "nothing written on error"
    );
}

#[test]
fn a_custom_kernel_path_is_used_everywhere() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots/planar2.toml");
    let model = vjoint_model::load(&dir).unwrap().model;
    let opts = vjoint_codegen::GenerateOptions {
        kernel_path: "crate::kernel".into(),
        ..Default::default()
    };
    let src = vjoint_codegen::generate_with(&model, &opts).unwrap().source;
    assert!(src.contains("impl crate::kernel::Robot<N_REAL, DOF, TASK_DIM> for Planar2"));
    assert!(src.contains("crate::kernel::KernelError::RankDeficient"));
    assert!(!src.contains("vjoint_kernel"), "no default path left");
    assert!(
        !src.contains("vjoint_runtime"),
        "generated code never names the runtime"
    );
}

#[test]
fn a_spec_path_with_a_line_break_or_a_comment_end_leaves_the_file_valid() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots/planar2.toml");
    let model = vjoint_model::load(&spec).unwrap().model;
    let path = "robots/a\nfn injected() {}\r\n*/ pub fn also() {} /*\u{2028}x.toml";
    let opts = vjoint_codegen::GenerateOptions {
        spec_name: path.into(),
        ..Default::default()
    };
    let src = vjoint_codegen::generate_with(&model, &opts).unwrap().source;
    // The whole file parses as Rust, and the path's pieces declare nothing.
    let file = syn::parse_file(&src).unwrap_or_else(|e| panic!("{e}\n{src}"));
    let fn_names: Vec<String> = file
        .items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Fn(f) => Some(f.sig.ident.to_string()),
            _ => None,
        })
        .collect();
    assert!(
        !fn_names.iter().any(|n| n == "injected" || n == "also"),
        "{fn_names:?}"
    );
    // The header names the path on its first line, escaped, and the header stays comments.
    let first = src.lines().next().unwrap();
    assert!(
        first.contains(r"robots/a\nfn injected() {}\r\n*\/ pub fn also() {} /*\u{2028}x.toml"),
        "{first}"
    );
    let header: Vec<&str> = src.lines().take_while(|l| !l.is_empty()).collect();
    assert!(header.iter().all(|l| l.starts_with("//")), "{header:?}");
}

#[test]
fn batch_kernels_only_for_the_robots_that_ask() {
    let dir = scratch("batch");
    let specs = [dir.join("planar2.toml"), dir.join("puma560_plain.toml")];
    std::fs::write(&specs[0], shipped("planar2.toml")).unwrap();
    std::fs::write(&specs[1], shipped("puma560_plain.toml")).unwrap();
    let build = |b: vjoint_codegen::Builder, out: &str| {
        let out = dir.join(out);
        b.out_dir(&out)
            .emit_rerun_if_changed(false)
            .print_warnings(false)
            .compile(&specs)
            .map(|_| {
                ["planar2", "puma560_plain"]
                    .map(|r| std::fs::read_to_string(out.join(format!("{r}.rs"))).unwrap())
            })
    };
    let has_batch = |src: &str| {
        src.contains("pub fn forward_dynamics_lanes(") && src.contains("pub fn mass_matrix_batch(")
    };
    let default = build(configure(), "default").unwrap();
    assert!(!has_batch(&default[0]) && !has_batch(&default[1]));
    let all = build(configure().batch(true), "all").unwrap();
    assert!(has_batch(&all[0]) && has_batch(&all[1]));
    let named = build(configure().batch_robots(&["puma560_plain"]), "named").unwrap();
    assert!(!has_batch(&named[0]) && has_batch(&named[1]));
    // Without batch kernels the module is the same as the batch one minus them.
    assert!(all[0].len() > default[0].len() && named[1] == all[1] && default[0] == named[0]);
    let err = build(configure().batch_robots(&["puma"]), "unknown").unwrap_err();
    assert!(
        err.message().contains("batch_robots")
            && err.message().contains("\"puma\"")
            && err.message().contains("planar2, puma560_plain"),
        "{err}"
    );
}

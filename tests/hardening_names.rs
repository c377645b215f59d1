//! Robot names that are Rust keywords, or that the generator would turn into a bad type name
//! (issue 11). The rule is `vjoint_model::ident`; here it meets its two independent judges:
//! `vjoint check` (exit 2, one line naming `name` and why) and rustc (every refused keyword
//! fails to name a module, every accepted weak keyword and edge-case name generates a crate
//! that compiles against `vjoint-kernel` and libm).

mod compile_support;

use std::path::PathBuf;
use std::process::Command;

use vjoint_model::ident::{GENERATED_ITEMS, KEYWORDS, KeywordKind, PRELUDE_TYPES, type_name};

fn planar_src() -> String {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/generated/robots/planar2.toml");
    std::fs::read_to_string(p).unwrap()
}

/// The planar arm renamed to `name`.
fn named(name: &str) -> String {
    let src = planar_src();
    assert_eq!(src.matches("name = \"planar2\"").count(), 1);
    src.replacen("name = \"planar2\"", &format!("name = {name:?}"), 1)
}

fn scratch(dir: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `vjoint check` on the planar arm named `name`: exit code and stderr.
fn check(name: &str) -> (Option<i32>, String) {
    let file = scratch("names").join(format!("{name}.toml"));
    std::fs::write(&file, named(name)).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .arg("check")
        .arg(&file)
        .output()
        .expect("run vjoint");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn vjoint_check_refuses_every_strict_and_reserved_keyword_with_one_line() {
    let mut refused = 0;
    for &(kw, kind, _) in KEYWORDS {
        let (code, err) = check(kw);
        if kind == KeywordKind::Weak {
            assert_eq!(code, Some(0), "{kw}: {err}");
            continue;
        }
        assert_eq!(code, Some(2), "{kw}: {err}");
        let lines: Vec<&str> = err.trim_end().lines().collect();
        assert_eq!(lines.len(), 1, "{kw}: one line: {err:?}");
        let expected = format!("error: name: \"{kw}\" is a {} Rust keyword", kind.as_str());
        assert!(lines[0].contains(&expected), "{kw}: {:?}", lines[0]);
        assert!(lines[0].contains(&format!("`pub mod {kw}` does not compile")));
        refused += 1;
    }
    assert_eq!(refused, 52);
    // Type names: `Self`, no identifier, a prelude name.
    for (name, why) in [
        ("self_", "gives the type name `Self`"),
        ("__", "gives the type name \"\""),
        ("result", "gives the type name `Result`"),
    ] {
        let (code, err) = check(name);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains(&format!("error: name: {name:?} {why}")),
            "{err}"
        );
    }
}

/// rustc, in the newest edition, on `pub mod <keyword> {}`.
fn rustc_accepts_module(name: &str) -> bool {
    let dir = scratch("rustc-keywords");
    let file = dir.join(format!("{name}.rs"));
    std::fs::write(&file, format!("pub mod {name} {{}}\n")).unwrap();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    Command::new(rustc)
        .args([
            "--edition",
            "2024",
            "--crate-type",
            "lib",
            "--emit",
            "metadata",
        ])
        .arg("--out-dir")
        .arg(&dir)
        .arg(&file)
        .output()
        .expect("run rustc")
        .status
        .success()
}

#[test]
fn rustc_agrees_with_the_keyword_list() {
    // A control: an ordinary name compiles, so a failure below is the keyword's.
    assert!(rustc_accepts_module("arm"));
    for &(kw, kind, _) in KEYWORDS {
        assert_eq!(
            rustc_accepts_module(kw),
            kind == KeywordKind::Weak,
            "{kw} ({})",
            kind.as_str()
        );
    }
}

/// Names that pass validation although they look risky: weak keywords, names of crates and
/// primitive types the generated code uses, capitalised derive names, non-ASCII and quoting
/// characters in joint names.
#[test]
fn accepted_edge_names_generate_code_that_compiles() {
    let names = [
        "union",
        "macro_rules",
        "raw",
        "safe",
        "auto",
        "debug",
        "robot",
        "core",
        "std",
        "libm",
        "vjoint_runtime",
        "vjoint_kernel",
        "f64",
        "usize",
        "dof",
        "info_",
        "_arm_2",
    ];
    let mut modules = Vec::new();
    for name in names {
        let mut src = named(name);
        if name == "robot" {
            // Joint names are string constants: quotes, backslashes and accents stay data.
            src = src.replacen("name = \"q1\"", r#"name = "épaule \"1\" \\ {}""#, 1);
        }
        let checked = vjoint_model::from_toml_str(&src, "edge.toml")
            .unwrap_or_else(|e| panic!("{name} must be accepted: {e}"));
        let source = vjoint_codegen::generate(&checked.model).unwrap().source;
        assert_unit_type_named(&source, name);
        modules.push((name.to_string(), source));
    }
    compile_support::compile_generated("vjoint_names_check", &modules)
        .unwrap_or_else(|e| panic!("the edge names do not compile:\n{e}"));
}

/// The unit type is named as the generator names it.
fn assert_unit_type_named(source: &str, name: &str) {
    let ty = type_name(name);
    assert!(
        source.contains(&format!("pub struct {ty};")),
        "{name}: no `{ty}`"
    );
}

/// The compile check can fail: a crate with a type error is reported as one.
#[test]
fn the_compile_check_reports_a_broken_module() {
    let modules = vec![("broken".to_string(), "pub const X: u8 = 256;\n".to_string())];
    let e = compile_support::compile_generated("vjoint_names_control", &modules).unwrap_err();
    assert!(
        e.contains("literal out of range") || e.contains("error"),
        "{e}"
    );
}

/// The capitalised names the generated module uses unqualified (outside attributes and after
/// no `::`), so that the reserved list in `vjoint_model::ident` is the generator's, not a guess.
fn unqualified_capitalised_names(source: &str) -> Vec<String> {
    let b = source.as_bytes();
    let (mut i, mut out) = (0, Vec::new());
    let mut attr_depth = 0usize; // inside `#[...]`: bracket depth
    while i < b.len() {
        let c = b[i];
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
        } else if b[i..].starts_with(b"#[") {
            attr_depth = 1;
            i += 2;
        } else if attr_depth > 0 && (c == b'[' || c == b']') {
            attr_depth = if c == b'[' {
                attr_depth + 1
            } else {
                attr_depth - 1
            };
            i += 1;
        } else if c.is_ascii_digit() {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.') {
                i += 1;
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            let qualified = source[..start].trim_end().ends_with("::");
            if attr_depth == 0 && b[start].is_ascii_uppercase() && !qualified {
                out.push(source[start..i].to_string());
            }
        } else {
            i += 1;
        }
    }
    out.sort();
    out.dedup();
    out
}

#[test]
fn every_capitalised_name_of_the_generated_module_is_reserved() {
    let root = env!("CARGO_MANIFEST_DIR");
    for spec in ["puma560", "puma560_plain", "planar2"] {
        let checked = vjoint_model::load(format!("{root}/generated/robots/{spec}.toml")).unwrap();
        for opts in [
            vjoint_codegen::GenerateOptions::default(),
            vjoint_codegen::GenerateOptions {
                kernel_path: "crate::kernel".into(),
                ..Default::default()
            },
        ] {
            let source = vjoint_codegen::generate_with(&checked.model, &opts)
                .unwrap()
                .source;
            let names = unqualified_capitalised_names(&source);
            // The walker sees the module's own items.
            assert!(names.iter().any(|n| n == "DOF"), "{names:?}");
            let own = type_name(spec);
            for n in &names {
                // The named folded constants (`M6_RC6Z`): always with a `_`, which no type name
                // (`type_name` drops them) has, so no robot name can clash with one.
                let folded = n.contains('_') && source.contains(&format!("pub const {n}: f64 = "));
                assert!(
                    *n == own
                        || folded
                        || vjoint_model::ident::is_regrouped_parameter_name(n)
                        || GENERATED_ITEMS.contains(&n.as_str())
                        || PRELUDE_TYPES.contains(&n.as_str()),
                    "{spec}: the generated code uses `{n}`, which vjoint_model::ident does not reserve"
                );
            }
        }
    }
}

#[test]
fn the_generator_and_the_validator_name_the_type_alike() {
    for name in [
        "puma560",
        "puma560_plain",
        "_a__b_",
        "x",
        "ur5e_arm",
        "a1_b2",
        "macro_rules",
    ] {
        assert_eq!(vjoint_codegen::generate::upper_camel(name), type_name(name));
    }
}

/// The refusals that are not keywords are needed: past validation (the model renamed by
/// hand), each of these names breaks the generator or the user's build, and so does a joint
/// name with a text-direction codepoint.
#[test]
fn refused_type_names_do_break_the_build() {
    let base = vjoint_model::from_toml_str(&planar_src(), "planar2.toml")
        .unwrap()
        .model;
    let renamed = |name: &str| {
        let mut m = base.clone();
        m.name = name.to_string();
        m
    };
    // `Self` is no type name: the generator cannot even format the code, and says so.
    let self_ = renamed("self_");
    match vjoint_codegen::generate(&self_) {
        Err(e @ vjoint_codegen::GenerateError::Unparsable { .. }) => {
            assert!(e.to_string().contains("\"self_\""), "{e}")
        }
        other => panic!("`pub struct Self;` was generated: {other:?}"),
    }
    // `dof` itself is fine (`Dof`); `dOF` is what validation refuses. (`KernelError` stays
    // reserved: generated code once defined its own, and the contract's error has that name.)
    for name in ["result", "ok", "dOF"] {
        let source = vjoint_codegen::generate(&renamed(name)).unwrap().source;
        let ty = type_name(name);
        let crate_name = format!("vjoint_clash_{}", name.to_ascii_lowercase());
        match compile_support::compile_generated(&crate_name, &[("m".into(), source)]) {
            Ok(()) => panic!("{name}: the clashing type name `{ty}` compiled"),
            Err(e) => assert!(e.contains(&ty), "{name}: fails for another reason:\n{e}"),
        }
    }
    // A joint name with a text-direction codepoint lands in the file's header comment.
    let mut bidi = base.clone();
    bidi.joints[0].name = "q\u{202E}1".into();
    let source = vjoint_codegen::generate(&bidi).unwrap().source;
    let e = compile_support::compile_generated("vjoint_clash_bidi", &[("m".into(), source)])
        .expect_err("a text-direction codepoint in a comment compiled");
    assert!(e.contains("changing visible direction of text"), "{e}");
}

//! Robot and joint names that would break the generated code (issue 11): every Rust keyword
//! but the weak ones, type names that are no identifier, `Self`, an item of the generated
//! module or of the prelude, and joint names that rustc refuses in comments. Each is refused
//! with exactly one line naming the field and saying why; the weak keywords are accepted
//! (`tests/hardening_names.rs` at the workspace root compiles them, and checks through rustc
//! that every refused keyword is one).

use vjoint_model::from_toml_str;
use vjoint_model::ident::{KEYWORDS, KeywordKind, type_name};

fn planar_src() -> String {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/robots/planar2.toml");
    std::fs::read_to_string(p).unwrap()
}

fn named(name: &str) -> String {
    let src = planar_src();
    assert_eq!(src.matches("name = \"planar2\"").count(), 1);
    src.replacen("name = \"planar2\"", &format!("name = {name:?}"), 1)
}

/// The one error line for robot `name`.
fn only_error(src: &str) -> String {
    let err = from_toml_str(src, "bad.toml").expect_err("must be rejected");
    assert_eq!(err.errors.len(), 1, "{err}");
    err.errors[0].to_string()
}

#[test]
fn strict_and_reserved_keywords_are_refused_with_one_line() {
    let mut refused = 0;
    for &(kw, kind, edition) in KEYWORDS {
        let src = named(kw);
        if kind == KeywordKind::Weak {
            let checked = from_toml_str(&src, "ok.toml").expect("weak keywords are accepted");
            assert_eq!(checked.model.name, kw);
            continue;
        }
        let since = if edition > 2015 {
            format!(" since edition {edition}")
        } else {
            String::new()
        };
        let expected = format!(
            "bad.toml: error: name: \"{kw}\" is a {} Rust keyword{since}: it names the generated module (`pub mod {kw}` does not compile); choose another name",
            kind.as_str()
        );
        assert_eq!(only_error(&src), expected);
        refused += 1;
    }
    // 35 strict of 2015, 3 of 2018; 12 reserved of 2015, `try` (2018), `gen` (2024).
    assert_eq!(refused, 52);
}

#[test]
fn names_whose_type_name_is_unusable_are_refused() {
    for (name, fragment) in [
        ("self_", "gives the type name `Self`, a Rust keyword"),
        ("_self", "gives the type name `Self`, a Rust keyword"),
        ("__", "gives the type name \"\", not a Rust identifier"),
        (
            "_1arm",
            "gives the type name \"1arm\", not a Rust identifier",
        ),
        (
            "kernel_error",
            "gives the type name `KernelError`, which the generated module already defines",
        ),
        (
            "dOF",
            "gives the type name `DOF`, which the generated module already defines",
        ),
        ("iNFO", "gives the type name `INFO`"),
        (
            "result",
            "gives the type name `Result`, a name of Rust's prelude",
        ),
        ("ok", "gives the type name `Ok`"),
        ("option", "gives the type name `Option`"),
    ] {
        let line = only_error(&named(name));
        let expected = format!("bad.toml: error: name: {name:?} {fragment}");
        assert!(line.starts_with(&expected), "{name}: {line}");
    }
}

#[test]
fn ordinary_names_keep_their_type_name() {
    for (name, ty) in [
        ("puma560", "Puma560"),
        ("puma560_plain", "Puma560Plain"),
        ("ur5e", "Ur5e"),
        ("robot", "Robot"),
        ("_arm_2", "Arm2"),
        ("a1", "A1"),
        ("debug", "Debug"),
    ] {
        let checked = from_toml_str(&named(name), "ok.toml").expect(name);
        assert_eq!(type_name(&checked.model.name), ty);
    }
    // Not identifiers at all: the message is the one it always was.
    assert_eq!(
        only_error(&named("2-link arm")),
        "bad.toml: error: name: \"2-link arm\" is not a Rust identifier (letters, digits, '_'; not starting with a digit): it names the generated module"
    );
}

#[test]
fn joint_names_with_text_direction_codepoints_are_refused() {
    let src = planar_src();
    // The diagnostic names the line of q1's `[[joints]]` table.
    let line = src.lines().position(|l| l == "[[joints]]").unwrap() + 1;
    for cp in ['\u{202A}', '\u{202E}', '\u{2066}', '\u{2069}'] {
        let bad = src.replacen("name = \"q1\"", &format!("name = \"q{cp}1\""), 1);
        let l = only_error(&bad);
        let expected = format!(
            "bad.toml:{line}: error: joints[0].name: {:?} contains the text-direction codepoint U+{:04X}, which rustc refuses",
            format!("q{cp}1"),
            cp as u32
        );
        assert!(l.starts_with(&expected), "{l}\n{expected}");
    }
    // Other non-ASCII letters stay fine in joint names (they are strings in the generated code).
    let ok = src.replacen("name = \"q1\"", "name = \"épaule\"", 1);
    assert!(from_toml_str(&ok, "ok.toml").is_ok());
}

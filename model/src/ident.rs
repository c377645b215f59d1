//! The one identifier rule of vjoint, shared by the validator and the generator.
//!
//! A spec's `name` becomes Rust identifiers in the generated code: the module (`pub mod
//! puma560`, in the builder's index file and in the user's `mod` item) and the unit type behind
//! the runtime's `Robot` trait ([`type_name`]: `puma560_plain` -> `Puma560Plain`). Validation
//! refuses every name that would not compile in either place ([`robot_name_problem`]), so that a
//! spec `vjoint check` accepts never breaks the user's build:
//!
//! - not a plain ASCII identifier ([`is_identifier`]);
//! - a Rust keyword of any edition ([`keyword_kind`]): strict (`loop`, `type`, `self`, `Self`,
//!   `crate`, `super`, ... and `async`, `await`, `dyn` since 2018) and reserved (`box`, `yield`,
//!   `try` since 2018, `gen` since 2024, ...). Raw identifiers (`r#loop`) are not emitted: they
//!   cannot spell `self`, `Self`, `super` or `crate`, and a robot named `r#type` reads badly in
//!   every place it appears, so one refusal covers all keywords. The weak keywords
//!   (`union`, `macro_rules`, `raw`, `safe`) name modules and types fine in every edition and
//!   are accepted (`tests/hardening_names.rs` compiles them);
//! - a name whose type name is not a usable identifier: empty or starting with a digit (`__`,
//!   `_1`), `Self` (`self_`), a name the generated module defines itself (`KernelError`, `DOF`,
//!   `INFO`, ...: see [`GENERATED_ITEMS`]) or a name of Rust's prelude (`Result`, `Ok`,
//!   `Option`, ...), which a `use robot::*` would shadow.
//!
//! Joint names never become identifiers (they are string constants and comments), but they do
//! land in comments of the generated file, where rustc denies the Unicode codepoints that change
//! the direction of text ([`is_text_direction_codepoint`]).

/// The kind of a Rust keyword; see [`keyword_kind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeywordKind {
    /// Always a keyword (in the given edition and later): `loop`, `type`, `self`, `dyn`, ...
    Strict,
    /// Reserved for future use (in the given edition and later): `box`, `yield`, `try`, `gen`.
    Reserved,
    /// A keyword only in some positions: `union`, `macro_rules`, `raw`, `safe`. These compile as
    /// module and type names.
    Weak,
}

impl KeywordKind {
    /// `"strict"`, `"reserved"` or `"weak"`.
    pub fn as_str(self) -> &'static str {
        match self {
            KeywordKind::Strict => "strict",
            KeywordKind::Reserved => "reserved",
            KeywordKind::Weak => "weak",
        }
    }
}

/// Every Rust keyword (the Reference's list, editions 2015 to 2024), with its kind and the
/// edition it became one in (`'static` is a lifetime, not an identifier, and left out).
pub const KEYWORDS: &[(&str, KeywordKind, u16)] = {
    use KeywordKind::{Reserved as R, Strict as S, Weak as W};
    &[
        ("as", S, 2015),
        ("break", S, 2015),
        ("const", S, 2015),
        ("continue", S, 2015),
        ("crate", S, 2015),
        ("else", S, 2015),
        ("enum", S, 2015),
        ("extern", S, 2015),
        ("false", S, 2015),
        ("fn", S, 2015),
        ("for", S, 2015),
        ("if", S, 2015),
        ("impl", S, 2015),
        ("in", S, 2015),
        ("let", S, 2015),
        ("loop", S, 2015),
        ("match", S, 2015),
        ("mod", S, 2015),
        ("move", S, 2015),
        ("mut", S, 2015),
        ("pub", S, 2015),
        ("ref", S, 2015),
        ("return", S, 2015),
        ("self", S, 2015),
        ("Self", S, 2015),
        ("static", S, 2015),
        ("struct", S, 2015),
        ("super", S, 2015),
        ("trait", S, 2015),
        ("true", S, 2015),
        ("type", S, 2015),
        ("unsafe", S, 2015),
        ("use", S, 2015),
        ("where", S, 2015),
        ("while", S, 2015),
        ("async", S, 2018),
        ("await", S, 2018),
        ("dyn", S, 2018),
        ("abstract", R, 2015),
        ("become", R, 2015),
        ("box", R, 2015),
        ("do", R, 2015),
        ("final", R, 2015),
        ("macro", R, 2015),
        ("override", R, 2015),
        ("priv", R, 2015),
        ("typeof", R, 2015),
        ("unsized", R, 2015),
        ("virtual", R, 2015),
        ("yield", R, 2015),
        ("try", R, 2018),
        ("gen", R, 2024),
        ("macro_rules", W, 2015),
        ("raw", W, 2015),
        ("safe", W, 2015),
        ("union", W, 2015),
    ]
};

/// The capitalised names the generated module defines or uses unqualified (its functions are
/// lower case and cannot collide with a type name; the runtime's `Robot`, `RobotInfo`, ... are
/// written as absolute paths): a robot's unit type must not be one of them. `tests/hardening_names.rs` walks the generated code and fails if the generator starts
/// using a capitalised name that is missing here.
pub const GENERATED_ITEMS: &[&str] = &[
    "NAME",
    "SPEC_FINGERPRINT",
    "N_REAL",
    "N_VIRTUAL",
    "DOF",
    "TASK_DIM",
    "JOINT_NAMES",
    "IS_VIRTUAL",
    "REAL_INDEX",
    "VIRTUAL_INDEX",
    "TASK_ROWS",
    "GRAVITY",
    "VIRTUAL_STIFFNESS",
    "VIRTUAL_DAMPING",
    "VIRTUAL_INERTIA",
    "VIRTUAL_STIFFNESS_BY_CHAIN",
    "VIRTUAL_DAMPING_BY_CHAIN",
    "VELOCITY_LIMIT",
    "EFFORT_LIMIT",
    "POSITION_LOWER",
    "POSITION_UPPER",
    "RELATIVE_PIVOT_TOLERANCE",
    "INFO",
    "KernelError",
    // Its variants (standalone kernels define the enum themselves): scoped to the enum, so no
    // clash, but listed so that the generated code's names are all accounted for.
    "NonFiniteInput",
    "NotPositiveDefinite",
    "RankDeficient",
    // The const parameter of the module's private `fill_lower<const K: usize>`.
    "K",
    // The batch kernels: the lane type and the lane count the module imports
    // (`use vjoint_kernel::lanes::{self, LANES, Lanes}`).
    "Lanes",
    "LANES",
    // The local type each public function's arguments travel in to its body
    // (`struct Args<'a>(...)`, `vjoint_kernel::dispatch::Body`), and that trait's associated
    // type.
    "Args",
    "Output",
];

/// The capitalised names of Rust's standard prelude (editions 2015 to 2024): a unit type of
/// that name would shadow it in the generated module and in every `use robot::*`.
pub const PRELUDE_TYPES: &[&str] = &[
    "AsMut",
    "AsRef",
    "AsyncFn",
    "AsyncFnMut",
    "AsyncFnOnce",
    "Box",
    "Clone",
    "Copy",
    "Default",
    "DoubleEndedIterator",
    "Drop",
    "Eq",
    "Err",
    "ExactSizeIterator",
    "Extend",
    "Fn",
    "FnMut",
    "FnOnce",
    "From",
    "FromIterator",
    "Future",
    "Into",
    "IntoFuture",
    "IntoIterator",
    "Iterator",
    "None",
    "Ok",
    "Option",
    "Ord",
    "PartialEq",
    "PartialOrd",
    "Result",
    "Send",
    "Sized",
    "Some",
    "String",
    "Sync",
    "ToOwned",
    "ToString",
    "TryFrom",
    "TryInto",
    "Unpin",
    "Vec",
];

/// Whether `s` is a plain (non-raw) ASCII Rust identifier: `[A-Za-z_][A-Za-z0-9_]*`, not `_`.
/// Keywords pass; see [`keyword_kind`].
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(ch) if ch == '_' || ch.is_ascii_alphabetic())
        && chars.all(|ch| ch == '_' || ch.is_ascii_alphanumeric())
        && s != "_"
}

/// If `s` is a Rust keyword of any edition: its kind and the edition it became one in.
pub fn keyword_kind(s: &str) -> Option<(KeywordKind, u16)> {
    KEYWORDS
        .iter()
        .find(|(k, _, _)| *k == s)
        .map(|&(_, kind, edition)| (kind, edition))
}

/// The unit type's name of robot `name` in the generated code: `puma560_plain` ->
/// `Puma560Plain` (each `_`-separated part capitalised, the underscores dropped).
pub fn type_name(name: &str) -> String {
    name.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// Why robot `name` cannot name the generated module and type, or `None` if it can. The text
/// follows the name: `"loop" is a strict Rust keyword: ...`.
pub fn robot_name_problem(name: &str) -> Option<String> {
    if !is_identifier(name) {
        return Some(
            "is not a Rust identifier (letters, digits, '_'; not starting with a digit): it names the generated module".into(),
        );
    }
    if let Some((kind, edition)) = keyword_kind(name)
        && kind != KeywordKind::Weak
    {
        let since = if edition > 2015 {
            format!(" since edition {edition}")
        } else {
            String::new()
        };
        return Some(format!(
            "is a {} Rust keyword{since}: it names the generated module (`pub mod {name}` does not compile); choose another name",
            kind.as_str()
        ));
    }
    let ty = type_name(name);
    let ty_ok = ty.starts_with(|c: char| c.is_ascii_alphabetic());
    if !ty_ok {
        return Some(format!(
            "gives the type name {ty:?}, not a Rust identifier (the first '_'-separated part must start with a letter): it names the generated unit type"
        ));
    }
    if ty == "Self" {
        return Some(
            "gives the type name `Self`, a Rust keyword: it names the generated unit type; choose another name".into(),
        );
    }
    if GENERATED_ITEMS.contains(&ty.as_str()) {
        return Some(format!(
            "gives the type name `{ty}`, which the generated module already defines or uses: choose another name"
        ));
    }
    if PRELUDE_TYPES.contains(&ty.as_str()) {
        return Some(format!(
            "gives the type name `{ty}`, a name of Rust's prelude the generated type would shadow: choose another name"
        ));
    }
    if is_regrouped_parameter_name(&ty) {
        return Some(format!(
            "gives the type name `{ty}`, the name of a regrouped inertial parameter the generated module may define as a constant (`MR1`, `XXR4`, `MXR2`, ...): choose another name"
        ));
    }
    if is_body_parameter_name(&ty) {
        return Some(format!(
            "gives the type name `{ty}`, the name of a body-frame inertial parameter the generated module may define as a constant (`MX4`, `XX4`, ...): choose another name"
        ));
    }
    None
}

/// Khalil's names of the regrouped inertial parameters the generated module defines as
/// constants, each followed by the joint's number (`MR1`, `XXR4`, `MXR2`; `XGR3`, `XXGR3` for a
/// regrouped link's centre of mass and the inertia about it).
pub const REGROUPED_PARAMETER_PREFIXES: [&str; 19] = [
    "MR", "MXR", "MYR", "MZR", "XXR", "XYR", "XZR", "YYR", "YZR", "ZZR", "XGR", "YGR", "ZGR",
    "XXGR", "XYGR", "XZGR", "YYGR", "YZGR", "ZZGR",
];

/// Whether `name` is a regrouped parameter's name: one of [`REGROUPED_PARAMETER_PREFIXES`]
/// followed by a joint number.
pub fn is_regrouped_parameter_name(name: &str) -> bool {
    REGROUPED_PARAMETER_PREFIXES.iter().any(|p| {
        name.strip_prefix(p)
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// Khalil's names of a link's first moments of mass and inertia about its body origin, which
/// the generated module defines as constants, each followed by the joint's number (`MX4`,
/// `XX4`), where the body frame the kernels use is not the one the spec gives the link in.
pub const BODY_PARAMETER_PREFIXES: [&str; 9] =
    ["MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ"];

/// Whether `name` is a body-frame parameter's name: one of [`BODY_PARAMETER_PREFIXES`]
/// followed by a joint number.
pub fn is_body_parameter_name(name: &str) -> bool {
    BODY_PARAMETER_PREFIXES.iter().any(|p| {
        name.strip_prefix(p)
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// The Unicode codepoints that change the visible direction of text, which rustc denies in
/// comments and literals (`text_direction_codepoint_in_comment`, CVE-2021-42574).
pub fn is_text_direction_codepoint(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regrouped_parameter_names_are_refused_as_robot_names() {
        for name in ["MR1", "XXR4", "mXR2", "XXGR_3", "XX4", "MZ_2"] {
            assert!(robot_name_problem(name).is_some(), "{name}");
        }
        for name in ["MR", "mr_arm", "Xxr4", "puma560"] {
            assert!(robot_name_problem(name).is_none(), "{name}");
        }
    }

    #[test]
    fn type_name_matches_the_documented_examples() {
        assert_eq!(type_name("puma560_plain"), "Puma560Plain");
        assert_eq!(type_name("planar2"), "Planar2");
        assert_eq!(type_name("_a__b_"), "AB");
        assert_eq!(type_name("__"), "");
    }

    #[test]
    fn keywords_are_refused_and_weak_ones_accepted() {
        for (k, kind, _) in KEYWORDS {
            assert!(is_identifier(k), "{k}");
            let p = robot_name_problem(k);
            assert_eq!(p.is_none(), *kind == KeywordKind::Weak, "{k}: {p:?}");
        }
        assert!(robot_name_problem("puma560").is_none());
        for bad in [
            "self_",
            "_self",
            "__",
            "_1",
            "result",
            "ok",
            "kernel_error",
            "dOF",
            "iNFO",
        ] {
            assert!(robot_name_problem(bad).is_some(), "{bad}");
        }
    }
}

//! The importer's error: one problem, one line, naming the file and the element.

use std::fmt;

/// Why a URDF could not be imported. Each variant prints as one line,
/// `FILE[:LINE]: error: ELEMENT: PROBLEM`, in the format of the spec validator's diagnostics.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ImportError {
    /// The text is not a readable URDF (bad XML, a missing required attribute, an unknown joint
    /// type, a number that does not parse): the parser's message, flattened to one line.
    Malformed {
        /// The file as the user named it.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A `<link>` is unusable (duplicate name, negative mass, non-physical inertia, ...).
    Link {
        /// The file as the user named it.
        file: String,
        /// 1-based line of the `<link>` element, where it could be found.
        line: Option<usize>,
        /// The link's name.
        link: String,
        /// What is wrong.
        problem: String,
    },
    /// A `<joint>` is unusable (missing parent or child, zero axis, unsupported type on the
    /// path, part of a cycle, ...).
    Joint {
        /// The file as the user named it.
        file: String,
        /// 1-based line of the `<joint>` element, where it could be found.
        line: Option<usize>,
        /// The joint's name.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// The links do not form one tree (several roots, or none).
    Tree {
        /// The file as the user named it.
        file: String,
        /// What is wrong.
        problem: String,
    },
    /// The file passes one of the importer's bounds (size, nesting depth, element count;
    /// see [`crate::MAX_URDF_BYTES`] and its siblings), found before parsing.
    Bound {
        /// The file as the user named it.
        file: String,
        /// 1-based line where the bound was passed (none for the file size).
        line: Option<usize>,
        /// What passed it: `file size`, or the element (`<x>`).
        what: String,
        /// The bound and why.
        problem: String,
    },
    /// An import option does not fit the file: an unknown `--base` or `--tip` link, a tip not
    /// below the base, a branching tree without `--tip`, a `--name` that is not an identifier.
    Option {
        /// The file as the user named it.
        file: String,
        /// The option, e.g. `--tip`.
        option: &'static str,
        /// What is wrong.
        problem: String,
    },
}

impl ImportError {
    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            ImportError::Malformed { file, .. }
            | ImportError::Link { file, .. }
            | ImportError::Joint { file, .. }
            | ImportError::Tree { file, .. }
            | ImportError::Bound { file, .. }
            | ImportError::Option { file, .. } => file,
        }
    }
}

/// Collapse any run of whitespace (newlines included) to one space: every message is one line.
pub(crate) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn at(file: &str, line: &Option<usize>) -> String {
    match line {
        Some(l) => format!("{file}:{l}"),
        None => file.to_string(),
    }
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Malformed { file, message } => {
                write!(
                    f,
                    "{file}: error: not a readable URDF: {}",
                    one_line(message)
                )
            }
            ImportError::Link {
                file,
                line,
                link,
                problem,
            } => write!(
                f,
                "{}: error: link {link:?}: {}",
                at(file, line),
                one_line(problem)
            ),
            ImportError::Joint {
                file,
                line,
                joint,
                problem,
            } => write!(
                f,
                "{}: error: joint {joint:?}: {}",
                at(file, line),
                one_line(problem)
            ),
            ImportError::Tree { file, problem } => {
                write!(f, "{file}: error: robot: {}", one_line(problem))
            }
            ImportError::Bound {
                file,
                line,
                what,
                problem,
            } => write!(
                f,
                "{}: error: {}: {}",
                at(file, line),
                one_line(what),
                one_line(problem)
            ),
            ImportError::Option {
                file,
                option,
                problem,
            } => write!(f, "{file}: error: {option}: {}", one_line(problem)),
        }
    }
}

impl std::error::Error for ImportError {}

/// Best-effort 1-based line of the `<tag ... name="NAME"` element in `text` (comments skipped).
pub(crate) fn find_line(text: &str, tag: &str, name: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let open = format!("<{tag}");
    let mut i = 0;
    while i < bytes.len() {
        if text[i..].starts_with("<!--") {
            i = text[i..].find("-->").map_or(bytes.len(), |e| i + e + 3);
            continue;
        }
        if text[i..].starts_with(&open)
            && bytes
                .get(i + open.len())
                .is_some_and(|b| b.is_ascii_whitespace())
        {
            let end = text[i..].find('>').map_or(bytes.len(), |e| i + e);
            if attribute(&text[i + open.len()..end], "name") == Some(name) {
                return Some(text[..i].matches('\n').count() + 1);
            }
            i = end;
            continue;
        }
        i += text[i..].chars().next().map_or(1, char::len_utf8);
    }
    None
}

/// The value of attribute `key` in the inside of a start tag.
fn attribute<'a>(inside: &'a str, key: &str) -> Option<&'a str> {
    let mut rest = inside;
    loop {
        rest = rest.trim_start();
        let eq = rest.find('=')?;
        let k = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let quote = after.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let close = after[1..].find(quote)?;
        let value = &after[1..1 + close];
        if k == key {
            return Some(value);
        }
        rest = &after[close + 2..];
    }
}

/// Numeric attributes of URDF elements: one number, or a vector of three (four for `rgba`).
const SCALARS: &[&str] = &[
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "multiplier",
    "offset",
    "damping",
    "friction",
    "radius",
    "length",
    "rising",
    "falling",
    "soft_lower_limit",
    "soft_upper_limit",
    "k_position",
    "k_velocity",
];
const VECTORS: &[(&str, usize)] = &[
    ("xyz", 3),
    ("rpy", 3),
    ("size", 3),
    ("scale", 3),
    ("rgba", 4),
];

/// The first numeric attribute that does not read as its number(s): `line: <tag attr="value">`.
/// The parser's float errors name no place; this finds the likely one.
pub(crate) fn find_bad_number(text: &str) -> Option<String> {
    let mut i = 0;
    while let Some(off) = text[i..].find('<') {
        let start = i + off;
        if text[start..].starts_with("<!--") {
            i = text[start..]
                .find("-->")
                .map_or(text.len(), |e| start + e + 3);
            continue;
        }
        let end = text[start..].find('>').map_or(text.len(), |e| start + e);
        let inside = &text[start + 1..end];
        let tag_end = inside
            .find(|c: char| c.is_whitespace() || c == '/')
            .unwrap_or(inside.len());
        let tag = &inside[..tag_end];
        let mut rest = &inside[tag_end..];
        while let Some(eq) = rest.find('=') {
            let key = rest[..eq].trim();
            let after = rest[eq + 1..].trim_start();
            let Some(quote) = after.chars().next().filter(|&q| q == '"' || q == '\'') else {
                break;
            };
            let Some(close) = after[1..].find(quote) else {
                break;
            };
            let value = &after[1..1 + close];
            let expected = if SCALARS.contains(&key) {
                Some(1)
            } else {
                VECTORS.iter().find(|(k, _)| *k == key).map(|&(_, n)| n)
            };
            if let Some(n) = expected {
                let parsed = value
                    .split_whitespace()
                    .filter(|s| s.parse::<f64>().is_ok())
                    .count();
                let words = value.split_whitespace().count();
                if parsed != n || (n == 1 && words != 1) {
                    let line = text[..start].matches('\n').count() + 1;
                    let what = if n == 1 {
                        "a number".to_string()
                    } else {
                        format!("{n} numbers")
                    };
                    return Some(format!(
                        "line {line}: <{tag} {key}={value:?}> is not {what}"
                    ));
                }
            }
            rest = &after[close + 2..];
        }
        i = end.max(start + 1);
    }
    None
}

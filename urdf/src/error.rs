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
                write!(f, "{file}: error: not a readable URDF: {}", one_line(message))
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

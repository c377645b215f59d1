//! The importer's bounds, checked before the work they protect.
//!
//! The XML parser under `urdf-rs` (serde over XML) recurses once per nesting level and slows
//! down faster than linearly with depth: 50 000 nested elements (350 kB) overflowed the stack,
//! 200 000 (1.2 MB) ran for minutes. So [`prescan`] walks the text once, without recursion or
//! allocation, before anything parses it, and refuses a file larger than [`MAX_URDF_BYTES`],
//! nested deeper than [`MAX_URDF_DEPTH`] or holding more than [`MAX_URDF_ELEMENTS`] elements.
//! [`check_chain_length`] then bounds the imported path to the joints a spec may have
//! ([`vjoint_model::MAX_JOINTS`]), before the inertias are merged and the spec written.

use crate::ImportError;

/// Largest URDF accepted (bytes). Real URDFs reference their meshes by file name instead of
/// inlining them: a 7-joint arm is 10-50 kB, a full humanoid with visuals, collisions and
/// Gazebo tags a few hundred kB. 8 MiB parses in well under a second.
pub const MAX_URDF_BYTES: usize = 8 << 20;

/// Deepest element nesting accepted (`<robot>` is depth 1). A URDF nests
/// `robot > link > visual > geometry > mesh` (5), Gazebo plugin blocks a few more; fewer than
/// 10 in practice, so 32 leaves room and keeps the parser's recursion trivially shallow.
pub const MAX_URDF_DEPTH: usize = 32;

/// Most elements accepted. A humanoid with visual and collision meshes, transmissions and
/// Gazebo tags has a few thousand; 100 000 parse in about 0.1 s. (A 20 000-joint chain, about
/// 160 000 elements, is refused here already.)
pub const MAX_URDF_ELEMENTS: usize = 100_000;

/// One pass over the text: size, nesting depth and element count within the bounds, each
/// error one line naming the file, the bound and the line where it was passed.
///
/// The scan knows just enough XML to count elements: comments, CDATA sections, processing
/// instructions and declarations (`<!DOCTYPE ...[...]>`) are skipped, quoted attribute values
/// may hold `>`, `<x/>` is an element that closes itself. Malformed XML is left to the parser;
/// the scan only stops early.
pub(crate) fn prescan(text: &str, file: &str) -> Result<(), ImportError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(ImportError::Bound {
            file: file.to_string(),
            line: None,
            what: "file size".into(),
            problem: format!(
                "{} bytes: a URDF may have at most {} MiB (real ones, meshes referenced by file name, stay well under 1 MB)",
                text.len(),
                MAX_URDF_BYTES >> 20
            ),
        });
    }
    let bytes = text.as_bytes();
    let mut lines = LineCounter::default();
    let (mut depth, mut elements, mut i) = (0usize, 0usize, 0usize);
    while let Some(off) = find_byte(&bytes[i..], b'<') {
        let start = i + off;
        let rest = &bytes[start..];
        let skip_to = |close: &[u8]| find(&rest[1..], close).map(|e| start + 1 + e + close.len());
        let next = if rest.starts_with(b"<!--") {
            skip_to(b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            skip_to(b"]]>")
        } else if rest.starts_with(b"<?") {
            skip_to(b"?>")
        } else if rest.starts_with(b"<!") {
            declaration_end(rest).map(|e| start + e)
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            find_byte(rest, b'>').map(|e| start + e + 1)
        } else {
            let Some(end) = tag_end(rest) else { break };
            elements += 1;
            let self_closing = end >= 2 && rest[end - 1] == b'/';
            let nested = depth + 1;
            let problem = if nested > MAX_URDF_DEPTH {
                Some(format!(
                    "nested {nested} elements deep: a URDF may nest at most {MAX_URDF_DEPTH} (real ones nest fewer than 10; the XML parser recurses, so deeper files are refused before parsing)"
                ))
            } else if elements > MAX_URDF_ELEMENTS {
                Some(format!(
                    "more than {MAX_URDF_ELEMENTS} elements: a URDF may have at most {MAX_URDF_ELEMENTS} (a humanoid with meshes has a few thousand)"
                ))
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(ImportError::Bound {
                    file: file.to_string(),
                    line: Some(lines.line_at(bytes, start)),
                    what: format!("<{}>", tag_name(&text[start + 1..start + end])),
                    problem,
                });
            }
            if !self_closing {
                depth = nested;
            }
            Some(start + end + 1)
        };
        match next {
            Some(n) => i = n,
            None => break,
        }
    }
    Ok(())
}

/// At most [`vjoint_model::MAX_JOINTS`] movable joints on the imported path: an error at the
/// first joint over the bound, with the count and what to do.
pub(crate) fn check_chain_length(
    robot: &urdf_rs::Robot,
    movable: &[usize],
    base: &str,
    tip: &str,
    joint_error: impl Fn(&str, String) -> ImportError,
) -> Result<(), ImportError> {
    let max = vjoint_model::MAX_JOINTS;
    match movable.get(max) {
        None => Ok(()),
        Some(&j) => Err(joint_error(
            &robot.joints[j].name,
            format!(
                "movable joint {} of {} on the path from {base:?} to {tip:?}: a spec has at most {max} joints (the generated kernels are fixed-size and grow faster than the square of the joint count); import a shorter path with --base/--tip",
                max + 1,
                movable.len()
            ),
        )),
    }
}

/// 1-based line numbers of increasing byte offsets, counting each byte once.
#[derive(Default)]
struct LineCounter {
    offset: usize,
    line: usize,
}

impl LineCounter {
    fn line_at(&mut self, bytes: &[u8], offset: usize) -> usize {
        let offset = offset.min(bytes.len());
        if offset >= self.offset {
            self.line += bytes[self.offset..offset]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.offset = offset;
        }
        self.line + 1
    }
}

fn find_byte(hay: &[u8], b: u8) -> Option<usize> {
    hay.iter().position(|&x| x == b)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// The offset of the `>` closing a start tag (`rest` starts at its `<`), quoted attribute
/// values skipped; `None` if the tag never closes.
fn tag_end(rest: &[u8]) -> Option<usize> {
    let mut quote = None;
    for (k, &b) in rest.iter().enumerate().skip(1) {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return Some(k),
            None => {}
        }
    }
    None
}

/// The offset just past a `<!...>` declaration (`<!DOCTYPE robot [ <!ENTITY ...> ]>`): the
/// first `>` outside brackets and quotes.
fn declaration_end(rest: &[u8]) -> Option<usize> {
    let (mut brackets, mut quote) = (0usize, None);
    for (k, &b) in rest.iter().enumerate().skip(2) {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None => match b {
                b'"' | b'\'' => quote = Some(b),
                b'[' => brackets += 1,
                b']' => brackets = brackets.saturating_sub(1),
                b'>' if brackets == 0 => return Some(k + 1),
                _ => {}
            },
        }
    }
    None
}

/// The element name of a start tag's inside (`link name="a"` -> `link`), at most 40
/// characters, for the message.
fn tag_name(inside: &str) -> String {
    let name = inside
        .split(|c: char| c.is_whitespace() || c == '/' || c == '>')
        .next()
        .unwrap_or("");
    let short: String = name.chars().take(40).collect();
    if short.len() < name.len() {
        format!("{short}...")
    } else {
        short
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(depth: usize) -> String {
        format!(
            "<robot name=\"n\">\n<link name=\"a\"/>\n{}{}</robot>",
            "<x>\n".repeat(depth),
            "</x>".repeat(depth)
        )
    }

    #[test]
    fn depth_bound_is_exact_and_names_the_line() {
        // `<robot>` is depth 1: MAX - 1 nested `<x>` fit, one more does not.
        assert!(prescan(&nested(MAX_URDF_DEPTH - 1), "f.urdf").is_ok());
        let e = prescan(&nested(MAX_URDF_DEPTH), "f.urdf").unwrap_err();
        // Line 1 `<robot>`, line 2 `<link>`, line k + 2 the k-th `<x>`.
        let expected = format!(
            "f.urdf:{}: error: <x>: nested 33 elements deep",
            MAX_URDF_DEPTH + 2
        );
        assert!(e.to_string().starts_with(&expected), "{e}");
    }

    #[test]
    fn comments_declarations_and_quoted_brackets_are_not_elements() {
        let text = "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [ <!ENTITY a \"<x>\"> ]>\n\
                    <robot name=\"a > b\"><!-- <x><x><x> --><![CDATA[<x><x>]]><link name='<x>'/></robot>";
        let mut deep = String::from(text);
        // If any of the skipped `<x>` counted, 30 more levels would pass the bound.
        deep.insert_str(
            deep.len() - "</robot>".len(),
            &"<y>".repeat(MAX_URDF_DEPTH - 2),
        );
        deep.insert_str(
            deep.len() - "</robot>".len(),
            &"</y>".repeat(MAX_URDF_DEPTH - 2),
        );
        assert!(prescan(&deep, "f.urdf").is_ok());
    }

    #[test]
    fn element_count_bound() {
        let flat = |n: usize| format!("<robot>{}</robot>", "<x/>".repeat(n));
        assert!(prescan(&flat(MAX_URDF_ELEMENTS - 1), "f.urdf").is_ok());
        let e = prescan(&flat(MAX_URDF_ELEMENTS), "f.urdf").unwrap_err();
        assert!(e.to_string().contains("more than 100000 elements"), "{e}");
    }
}

//! # vjoint-model
//!
//! The robot spec (TOML) and the validated [`Model`] that every other vjoint stage reads: the
//! generator (`vjoint-codegen`), the numeric reference (`vjoint-reference`) and the CLI.
//!
//! It depends on serde and toml only, so build scripts that use the generator and the runtime
//! stay light.
//!
//! ```
//! let src = r#"
//! name = "one"
//! dh = "standard"
//! [[joints]]
//! name = "q1"
//! kind = "revolute"
//! a = 1.0
//! [joints.link]
//! mass = 1.0
//! com = [-0.5, 0.0, 0.0]
//! [control_point]
//! frame = "q1"
//! [task]
//! rows = ["x", "y"]
//! "#;
//! let checked = vjoint_model::from_toml_str(src, "one.toml").unwrap();
//! assert_eq!(checked.model.dof(), 1);
//! assert_eq!(checked.model.task_dim(), 2);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod ident;
mod model;
pub mod spec;
mod validate;

pub use model::*;
pub use validate::{
    Checked, Diagnostic, MAX_JOINTS, MAX_SPEC_BYTES, Severity, SpecError, from_toml_str,
    symmetric_eigenvalues, unit_vector,
};

use std::path::Path;

/// Read, parse and validate a spec file.
///
/// A file that cannot be read is reported as a [`SpecError`] with one diagnostic too, so that
/// callers have one error path.
pub fn load(path: impl AsRef<Path>) -> Result<Checked, SpecError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let fail = |file: String, message: String| SpecError {
        errors: vec![Diagnostic {
            severity: Severity::Error,
            file,
            line: None,
            field: String::new(),
            message,
        }],
        warnings: Vec::new(),
    };
    match read_bounded(path, MAX_SPEC_BYTES) {
        Ok(Some(src)) => from_toml_str(&src, &file),
        Ok(None) => Err(fail(
            file,
            format!(
                "larger than {} MiB: a spec has at most {MAX_JOINTS} joints, about 15 kB of TOML, so larger files are refused unread",
                MAX_SPEC_BYTES >> 20
            ),
        )),
        Err(e) => Err(fail(file, format!("cannot read the spec: {e}"))),
    }
}

/// Read a UTF-8 text file of at most `max` bytes; `Ok(None)` if it holds more. Reads at most
/// `max + 1` bytes whatever the file is (a FIFO, `/dev/zero`), so the memory is bounded.
pub fn read_bounded(path: impl AsRef<Path>, max: u64) -> std::io::Result<Option<String>> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Ok(None);
    }
    String::from_utf8(bytes).map(Some).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text ({e})"),
        )
    })
}

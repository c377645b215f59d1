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
    Checked, Diagnostic, Severity, SpecError, from_toml_str, symmetric_eigenvalues, unit_vector,
};

use std::path::Path;

/// Read, parse and validate a spec file.
///
/// A file that cannot be read is reported as a [`SpecError`] with one diagnostic too, so that
/// callers have one error path.
pub fn load(path: impl AsRef<Path>) -> Result<Checked, SpecError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(src) => from_toml_str(&src, &file),
        Err(e) => Err(SpecError {
            errors: vec![Diagnostic {
                severity: Severity::Error,
                file,
                line: None,
                field: String::new(),
                message: format!("cannot read the spec: {e}"),
            }],
            warnings: Vec::new(),
        }),
    }
}

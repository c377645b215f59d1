//! The diagnostics collector: file name, byte offset -> line, errors and warnings in the order
//! the checks find them.

use super::{Diagnostic, MAX_LENGTH, Severity};

/// Maps byte offsets to 1-based line numbers.
pub(super) struct Lines {
    starts: Vec<usize>,
}

impl Lines {
    pub(super) fn new(src: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        Lines { starts }
    }
    fn line(&self, offset: usize) -> usize {
        match self.starts.binary_search(&offset) {
            Ok(i) => i + 1,
            Err(i) => i,
        }
    }
}

pub(super) struct Collector<'a> {
    pub(super) file: &'a str,
    pub(super) lines: Lines,
    pub(super) errors: Vec<Diagnostic>,
    pub(super) warnings: Vec<Diagnostic>,
}

impl Collector<'_> {
    fn push(&mut self, severity: Severity, span: Option<usize>, field: String, message: String) {
        let d = Diagnostic {
            severity,
            file: self.file.to_string(),
            line: span.map(|o| self.lines.line(o)),
            field,
            // One line per problem, whatever the spec's strings hold (a name with "\n").
            message: message
                .chars()
                .map(|ch| {
                    if ch.is_control() {
                        ch.escape_debug().to_string()
                    } else {
                        ch.to_string()
                    }
                })
                .collect(),
        };
        match severity {
            Severity::Error => self.errors.push(d),
            Severity::Warning => self.warnings.push(d),
        }
    }
    pub(super) fn error(
        &mut self,
        span: Option<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) {
        self.push(Severity::Error, span, field.into(), message.into());
    }
    pub(super) fn warn(
        &mut self,
        span: Option<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) {
        self.push(Severity::Warning, span, field.into(), message.into());
    }
    pub(super) fn finite(&mut self, span: Option<usize>, field: &str, values: &[f64]) -> bool {
        if values.iter().all(|v| v.is_finite()) {
            return true;
        }
        let shown: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
        let what = if values.len() == 1 {
            shown[0].clone()
        } else {
            format!("[{}]", shown.join(", "))
        };
        self.error(span, field, format!("must be finite, got {what}"));
        false
    }

    /// Finite and within [`MAX_LENGTH`] (m) component by component: a larger length is a units
    /// mistake, and its squares overflow in the kernels (a virtual origin of `-1e300` m made M
    /// non-finite). One line per offending component.
    pub(super) fn lengths(&mut self, span: Option<usize>, field: &str, values: &[f64]) -> bool {
        if !self.finite(span, field, values) {
            return false;
        }
        let mut ok = true;
        for (k, v) in values.iter().enumerate() {
            if v.abs() > MAX_LENGTH {
                let name = if values.len() == 1 {
                    field.to_string()
                } else {
                    format!("{field}[{k}]")
                };
                self.error(
                    span,
                    name,
                    format!(
                        "{v:?} m is not a physical length (over {MAX_LENGTH:e} m): check the units"
                    ),
                );
                ok = false;
            }
        }
        ok
    }
}

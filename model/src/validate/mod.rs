//! Spec -> model: every check that a hand-written robot file needs, reported one line per
//! problem with the file, the line (where TOML gives one) and the field.

//!
//! One check per table of the spec, each in its own file: [`top`] (name, placement form,
//! gravity), [`joints`] (`[[joints]]`: placement, limits, link), [`virtual_joints`],
//! [`control`] (`[control_point]` and `[task]`), then [`chain`] (the augmented chain and its
//! structural warnings). [`names`] holds what the tables share: one namespace of joint names
//! and the resolution of `after` / `frame`. The checks run in file order, so the diagnostics
//! come out in the order of the spec.

mod chain;
mod collect;
mod control;
mod joints;
mod names;
mod top;
mod virtual_joints;

use std::fmt;

use crate::model::*;
use crate::spec::*;

use collect::{Collector, Lines};

/// Severity of a [`Diagnostic`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The spec is rejected.
    Error,
    /// The spec is accepted, but something is probably not what the author meant.
    Warning,
}

/// One problem found in a spec: where, which field, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The file (or the name given to [`crate::from_toml_str`]).
    pub file: String,
    /// 1-based line, where TOML gives one.
    pub line: Option<usize>,
    /// Dotted field path such as `joints[2].link.mass` (empty for a syntax error).
    pub field: String,
    /// What is wrong, and where it helps, what to change.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": {sev}: ")?;
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        f.write_str(&self.message)
    }
}

/// A rejected spec: every error found (and the warnings, for context).
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    /// The errors, in file order; never empty.
    pub errors: Vec<Diagnostic>,
    /// Warnings found before the spec was rejected.
    pub warnings: Vec<Diagnostic>,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

/// A model that passed validation, with the warnings it raised.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The validated model.
    pub model: Model,
    /// Non-fatal findings (print them).
    pub warnings: Vec<Diagnostic>,
}

/// Largest link mass accepted (kg): beyond it the numbers are a units mistake, and squares of
/// them in the kernels overflow long before `f64::MAX`.
pub const MAX_MASS: f64 = 1e6;
/// Largest length accepted (m).
pub const MAX_LENGTH: f64 = 1e3;
/// Largest inertia component accepted (kg m^2).
pub const MAX_INERTIA: f64 = 1e6;
/// Largest gravity component accepted (m/s^2, a hundred times the Earth's).
pub const MAX_GRAVITY: f64 = 1e3;

/// Most joints a spec may have, real and virtual together (`joints` plus `virtual_joints`).
///
/// The generated kernels are fixed-size (`[f64; N]`, `[[f64; D]; D]` on the stack) and their
/// size grows as `D^2` to `D^3` (the mass matrix inverse has `D^2` outputs, each a sum over the
/// factor): at 32 joints the symbolic stage of `vjoint check` already takes about 3 s and the
/// generated source runs to megabytes, at 64 it would take minutes. Real arms have 6 or 7
/// joints, with virtual joints up to about 13; snake-like chains stay in the twenties.
pub const MAX_JOINTS: usize = 32;

/// Largest spec file read (bytes). A spec of [`MAX_JOINTS`] joints is about 15 kB of TOML
/// (well under 100 kB with comments), so a larger file cannot be a spec: it is refused unread
/// (no unbounded read of `/dev/zero`, no second spent parsing a 6 MB chain only to count its
/// joints).
pub const MAX_SPEC_BYTES: u64 = 1 << 20;

/// `v / |v|` for a finite direction; `None` for a zero or near-zero vector (`|v| < 1e-9`),
/// which names no direction. The plain norm where its square neither overflows nor underflows
/// (so a direction already written as a unit vector, `[0.0, 0.6, 0.8]`, comes back digit for
/// digit); otherwise scaled by its largest component first (`[1e300, 1e300, 1e300]` is a fine
/// direction, and its plain norm is infinite).
pub fn unit_vector(v: [f64; 3]) -> Option<[f64; 3]> {
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !big.is_finite() || big == 0.0 {
        return None;
    }
    let square = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let plain = square.is_finite() && square >= f64::MIN_POSITIVE;
    let (w, scale) = if plain {
        (v, 1.0)
    } else {
        (v.map(|x| x / big), big)
    };
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if n * scale < 1e-9 {
        return None;
    }
    Some(w.map(|x| x / n))
}

/// Parse and validate a spec given as text. `file` names it in the messages.
pub fn from_toml_str(src: &str, file: &str) -> Result<Checked, SpecError> {
    let mut c = Collector {
        file,
        lines: Lines::new(src),
        errors: Vec::new(),
        warnings: Vec::new(),
    };
    let spec: RobotSpec = match toml::from_str(src) {
        Ok(s) => s,
        Err(e) => {
            let span = e.span().map(|s| s.start);
            let message = e.message().trim().replace('\n', " ");
            c.error(span, "", message);
            return Err(SpecError {
                errors: c.errors,
                warnings: c.warnings,
            });
        }
    };
    // Before any per-joint check: a 20 000-joint spec is one line, not 20 000, and no heavy
    // work starts on it.
    if !chain::check_joint_count(&spec, &mut c) {
        return Err(SpecError {
            errors: c.errors,
            warnings: c.warnings,
        });
    }
    let model = build(&spec, &mut c);
    if c.errors.is_empty() {
        Ok(Checked {
            model,
            warnings: c.warnings,
        })
    } else {
        Err(SpecError {
            errors: c.errors,
            warnings: c.warnings,
        })
    }
}

fn kind(k: KindSpec) -> JointKind {
    match k {
        KindSpec::Revolute => JointKind::Revolute,
        KindSpec::Prismatic => JointKind::Prismatic,
    }
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form, Smith 1961).
pub fn symmetric_eigenvalues(m: &[[f64; 3]; 3]) -> [f64; 3] {
    let p1 = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    if p1 == 0.0 {
        let mut e = [m[0][0], m[1][1], m[2][2]];
        e.sort_by(f64::total_cmp);
        return e;
    }
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = |i: usize, j: usize| (m[i][j] - if i == j { q } else { 0.0 }) / p;
    let det_b = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1))
        - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

/// The model of a parsed spec, each table checked in file order; the model is only used if `c`
/// holds no error afterwards.
fn build(spec: &RobotSpec, c: &mut Collector<'_>) -> Model {
    let placement = top::check_top_level(spec, c);
    let mut names = names::Names::default();
    let joints = joints::check_joints(spec, placement, &mut names, c);
    let refs = names::JointRefs::new(spec);
    let virtual_joints = virtual_joints::check_virtual_joints(spec, &mut names, &refs, c);
    let control_point = control::check_control_point(spec, &refs, c);
    let task_rows = control::check_task(spec, c);
    let chain = chain::augmented_chain(&joints, &virtual_joints);
    chain::warn_unmoved_joints(spec, &joints, &virtual_joints, &control_point, c);
    Model {
        name: spec.name.clone(),
        placement: placement.unwrap_or(Placement::Dh(DhConvention::Modified)),
        gravity: spec.gravity,
        joints,
        virtual_joints,
        chain,
        control_point,
        task_rows,
    }
}

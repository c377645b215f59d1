//! Spec -> model: every check that a hand-written robot file needs, reported one line per
//! problem with the file, the line (where TOML gives one) and the field.

use std::collections::HashMap;
use std::fmt;

use crate::model::*;
use crate::spec::*;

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

/// Maps byte offsets to 1-based line numbers.
struct Lines {
    starts: Vec<usize>,
}

impl Lines {
    fn new(src: &str) -> Self {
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

struct Collector<'a> {
    file: &'a str,
    lines: Lines,
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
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
    fn error(&mut self, span: Option<usize>, field: impl Into<String>, message: impl Into<String>) {
        self.push(Severity::Error, span, field.into(), message.into());
    }
    fn warn(&mut self, span: Option<usize>, field: impl Into<String>, message: impl Into<String>) {
        self.push(Severity::Warning, span, field.into(), message.into());
    }
    fn finite(&mut self, span: Option<usize>, field: &str, values: &[f64]) -> bool {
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
    let model = build(&spec, &mut c);
    match model {
        Some(model) if c.errors.is_empty() => Ok(Checked {
            model,
            warnings: c.warnings,
        }),
        _ => Err(SpecError {
            errors: c.errors,
            warnings: c.warnings,
        }),
    }
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(ch) if ch == '_' || ch.is_ascii_alphabetic())
        && chars.all(|ch| ch == '_' || ch.is_ascii_alphanumeric())
        && s != "_"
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

fn build(spec: &RobotSpec, c: &mut Collector<'_>) -> Option<Model> {
    if !is_identifier(&spec.name) {
        c.error(
            None,
            "name",
            format!(
                "{:?} is not a Rust identifier (letters, digits, '_'; not starting with a digit): it names the generated module",
                spec.name
            ),
        );
    }
    let dh = match spec.dh {
        DhSpec::Modified => DhConvention::Modified,
        DhSpec::Standard => DhConvention::Standard,
    };
    if c.finite(None, "gravity", &spec.gravity)
        && spec.gravity.iter().any(|g| g.abs() > MAX_GRAVITY)
    {
        c.error(
            None,
            "gravity",
            format!(
                "{:?} m/s^2 is not a physical gravity (a component over {MAX_GRAVITY:e} m/s^2): check the units",
                spec.gravity
            ),
        );
    }

    if spec.joints.is_empty() {
        c.error(
            None,
            "joints",
            "the chain is empty: add at least one [[joints]] table",
        );
    }

    // Names are one namespace across real and virtual joints (and "base" is reserved).
    let mut names: HashMap<String, String> = HashMap::new();
    let mut check_name = |c: &mut Collector<'_>, span: usize, field: String, name: &str| {
        if name.is_empty() {
            c.error(Some(span), field, "empty name");
        } else if name.chars().any(char::is_control) {
            c.error(
                Some(span),
                field,
                format!("{name:?} contains a control character: use letters, digits and '_'"),
            );
        } else if name == "base" {
            c.error(
                Some(span),
                field,
                "\"base\" is reserved for the base frame; choose another name",
            );
        } else if let Some(first) = names.get(name) {
            c.error(
                Some(span),
                field,
                format!("duplicate name {name:?} (already used by {first})"),
            );
        } else {
            names.insert(
                name.to_string(),
                field.trim_end_matches(".name").to_string(),
            );
        }
    };

    let mut joints = Vec::with_capacity(spec.joints.len());
    for (i, sj) in spec.joints.iter().enumerate() {
        let span = sj.span().start;
        let j = sj.get_ref();
        let f = |s: &str| format!("joints[{i}].{s}");
        check_name(c, span, f("name"), &j.name);
        c.finite(Some(span), &f("a"), &[j.a]);
        c.finite(Some(span), &f("alpha"), &[j.alpha]);
        c.finite(Some(span), &f("d"), &[j.d]);
        c.finite(Some(span), &f("theta"), &[j.theta]);
        if c.finite(Some(span), &f("rotor_inertia"), &[j.rotor_inertia]) && j.rotor_inertia < 0.0 {
            c.error(
                Some(span),
                f("rotor_inertia"),
                format!("must be >= 0, got {}", j.rotor_inertia),
            );
        }
        let mut limits = Limits::default();
        if let Some(l) = &j.limits {
            if let Some(p) = l.position {
                if c.finite(Some(span), &f("limits.position"), &p) && p[0] >= p[1] {
                    c.error(
                        Some(span),
                        f("limits.position"),
                        format!("lower limit {} must be below upper limit {}", p[0], p[1]),
                    );
                }
                limits.position = Some(p);
            }
            for (name, v, slot) in [
                ("velocity", l.velocity, &mut limits.velocity),
                ("effort", l.effort, &mut limits.effort),
            ] {
                if let Some(v) = v {
                    let field = f(&format!("limits.{name}"));
                    if c.finite(Some(span), &field, &[v]) && v <= 0.0 {
                        c.error(Some(span), field, format!("must be > 0, got {v}"));
                    }
                    *slot = Some(v);
                }
            }
        }
        let link = &j.link;
        if c.finite(Some(span), &f("link.mass"), &[link.mass]) && link.mass < 0.0 {
            c.error(
                Some(span),
                f("link.mass"),
                format!("must be >= 0, got {}", link.mass),
            );
        }
        if link.mass > MAX_MASS {
            c.error(
                Some(span),
                f("link.mass"),
                format!(
                    "{} kg is not a physical link mass (over {MAX_MASS:e} kg): check the units",
                    link.mass
                ),
            );
        }
        c.finite(Some(span), &f("link.com"), &link.com);
        for (name, v) in [("a", j.a), ("d", j.d)]
            .into_iter()
            .chain(link.com.iter().map(|&x| ("link.com", x)))
        {
            if v.abs() > MAX_LENGTH {
                c.error(
                    Some(span),
                    f(name),
                    format!(
                        "{v} m is not a physical length (over {MAX_LENGTH:e} m): check the units"
                    ),
                );
            }
        }
        let t = link.inertia;
        let inertia = [[t.xx, t.xy, t.xz], [t.xy, t.yy, t.yz], [t.xz, t.yz, t.zz]];
        if c.finite(
            Some(span),
            &f("link.inertia"),
            &[t.xx, t.yy, t.zz, t.xy, t.xz, t.yz],
        ) {
            if [t.xx, t.yy, t.zz, t.xy, t.xz, t.yz]
                .iter()
                .any(|v| v.abs() > MAX_INERTIA)
            {
                c.error(
                    Some(span),
                    f("link.inertia"),
                    format!(
                        "a component over {MAX_INERTIA:e} kg m^2 is not physical: check the units"
                    ),
                );
            } else {
                check_inertia(c, span, &f("link.inertia"), &inertia);
            }
        }
        joints.push(Joint {
            name: j.name.clone(),
            kind: kind(j.kind),
            a: j.a,
            alpha: j.alpha,
            d: j.d,
            theta: j.theta,
            rotor_inertia: j.rotor_inertia,
            limits,
            link: Link {
                mass: link.mass,
                com: link.com,
                inertia,
            },
        });
    }

    let real_index: HashMap<&str, usize> = spec
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.get_ref().name.as_str(), i))
        .collect();
    let virtual_names: Vec<&str> = spec
        .virtual_joints
        .iter()
        .map(|v| v.get_ref().name.as_str())
        .collect();
    let resolve = |c: &mut Collector<'_>, span: usize, field: String, name: &str| {
        if name == "base" {
            Some(Attachment::Base)
        } else if let Some(&i) = real_index.get(name) {
            Some(Attachment::Joint(i))
        } else if virtual_names.contains(&name) {
            c.error(
                Some(span),
                field,
                format!(
                    "{name:?} is a virtual joint; name \"base\" or a real joint (virtual joints ride on real links)"
                ),
            );
            None
        } else {
            let known: Vec<&str> = spec
                .joints
                .iter()
                .map(|j| j.get_ref().name.as_str())
                .collect();
            c.error(
                Some(span),
                field,
                format!(
                    "names no joint: {name:?} (expected \"base\" or one of {})",
                    known.join(", ")
                ),
            );
            None
        }
    };

    let mut virtual_joints = Vec::with_capacity(spec.virtual_joints.len());
    for (i, sv) in spec.virtual_joints.iter().enumerate() {
        let span = sv.span().start;
        let v = sv.get_ref();
        let f = |s: &str| format!("virtual_joints[{i}].{s}");
        check_name(c, span, f("name"), &v.name);
        let after = resolve(c, span, f("after"), &v.after);
        let mut axis = v.axis;
        if c.finite(Some(span), &f("axis"), &v.axis) {
            let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            if norm < 1e-9 {
                c.error(
                    Some(span),
                    f("axis"),
                    format!(
                        "zero axis {:?}: give the direction of the virtual joint",
                        v.axis
                    ),
                );
            } else {
                axis = axis.map(|a| a / norm);
            }
        }
        c.finite(Some(span), &f("origin"), &v.origin);
        if c.finite(Some(span), &f("inertia"), &[v.inertia]) && v.inertia <= 0.0 {
            c.error(
                Some(span),
                f("inertia"),
                format!(
                    "must be > 0 (it is the virtual joint's own diagonal entry of M), got {}",
                    v.inertia
                ),
            );
        }
        if c.finite(Some(span), &f("stiffness"), &[v.stiffness]) && v.stiffness < 0.0 {
            c.error(
                Some(span),
                f("stiffness"),
                format!("must be >= 0, got {}", v.stiffness),
            );
        }
        let damping = match v.damping {
            Some(d) => {
                if c.finite(Some(span), &f("damping"), &[d]) && d < 0.0 {
                    c.error(Some(span), f("damping"), format!("must be >= 0, got {d}"));
                }
                d
            }
            None => 2.0 * (v.stiffness.max(0.0) * v.inertia.max(0.0)).sqrt(),
        };
        virtual_joints.push(VirtualJoint {
            name: v.name.clone(),
            kind: kind(v.kind),
            after: after.unwrap_or(Attachment::Base),
            axis,
            origin: v.origin,
            inertia: v.inertia,
            stiffness: v.stiffness,
            damping,
        });
    }

    let cp_span = spec.control_point.span().start;
    let cp = spec.control_point.get_ref();
    let frame = resolve(c, cp_span, "control_point.frame".into(), &cp.frame);
    c.finite(Some(cp_span), "control_point.offset", &cp.offset);
    let control_point = ControlPoint {
        frame: frame.unwrap_or(Attachment::Base),
        offset: cp.offset,
    };

    let mut task_rows = Vec::new();
    match &spec.task {
        None => task_rows.extend(TaskRow::ALL),
        Some(t) => {
            let span = t.span().start;
            if t.get_ref().rows.is_empty() {
                c.error(
                    Some(span),
                    "task.rows",
                    "no task rows: list some of x y z rx ry rz (or drop [task] for all six)",
                );
            }
            for (k, r) in t.get_ref().rows.iter().enumerate() {
                match TaskRow::parse(r) {
                    None => c.error(
                        Some(span),
                        format!("task.rows[{k}]"),
                        format!("unknown task row {r:?}: expected one of x y z rx ry rz"),
                    ),
                    Some(row) if task_rows.contains(&row) => c.error(
                        Some(span),
                        format!("task.rows[{k}]"),
                        format!("task row {r:?} is repeated"),
                    ),
                    Some(row) => task_rows.push(row),
                }
            }
        }
    }

    // The augmented chain: base virtual joints, then each real joint and its riders.
    let mut chain = Vec::new();
    for (i, v) in virtual_joints.iter().enumerate() {
        if v.after == Attachment::Base {
            chain.push(ChainJoint::Virtual(i));
        }
    }
    for r in 0..joints.len() {
        chain.push(ChainJoint::Real(r));
        for (i, v) in virtual_joints.iter().enumerate() {
            if v.after == Attachment::Joint(r) {
                chain.push(ChainJoint::Virtual(i));
            }
        }
    }

    // Structural warnings: joints that cannot move the control point.
    if let Attachment::Joint(k) = control_point.frame {
        if k + 1 < joints.len() {
            let later: Vec<&str> = joints[k + 1..].iter().map(|j| j.name.as_str()).collect();
            c.warn(
                Some(cp_span),
                "control_point.frame",
                format!(
                    "the control point rides on {}: joints after it ({}) do not move it and get zero Jacobian columns",
                    joints[k].name,
                    later.join(", ")
                ),
            );
        }
        for (i, v) in virtual_joints.iter().enumerate() {
            if let Attachment::Joint(a) = v.after
                && a > k
            {
                c.warn(
                        Some(spec.virtual_joints[i].span().start),
                        format!("virtual_joints[{i}].after"),
                        format!(
                            "{} rides on {}, beyond the control point's frame {}: its Jacobian column is zero",
                            v.name, joints[a].name, joints[k].name
                        ),
                    );
            }
        }
    } else if !joints.is_empty() {
        c.warn(
            Some(cp_span),
            "control_point.frame",
            "the control point is fixed in the base: only virtual joints on the base move it",
        );
    }

    Some(Model {
        name: spec.name.clone(),
        dh,
        gravity: spec.gravity,
        joints,
        virtual_joints,
        chain,
        control_point,
        task_rows,
    })
}

/// Positive semi-definiteness (error) and the triangle inequality of the principal moments
/// (warning: published models such as the PUMA's link 1 give only the inertia about the joint
/// axis, which breaks it without being wrong for the dynamics of that joint).
fn check_inertia(c: &mut Collector<'_>, span: usize, field: &str, inertia: &[[f64; 3]; 3]) {
    let e = symmetric_eigenvalues(inertia);
    let scale = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    if e[0] < -tol {
        c.error(
            Some(span),
            field,
            format!(
                "not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e}): a physical inertia has no negative moment",
                e[0], e[1], e[2]
            ),
        );
        return;
    }
    let tri_tol = 1e-9 * scale;
    if e[0] + e[1] < e[2] - tri_tol {
        c.warn(
            Some(span),
            field,
            format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality (no rigid body has them); fine if only the inertia about the joint axis is known",
                e[0], e[1], e[2]
            ),
        );
    }
}

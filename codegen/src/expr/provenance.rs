//! Where the graph's constants come from: a side table from constant values to the spec
//! quantities they fold (`m5 * rc5z`, `Iyy4 - Ixx4`), so that the emitted code can name them.
//!
//! A [`Label`] is a small polynomial over named spec parameters with exact numeric
//! coefficients. Labels are set where spec parameters enter the symbolic model
//! ([`Graph::label_constant`]) and combined by the constructors whenever they fold constants
//! (`c1 + c2`, `c1 * c2`, the Pythagorean rewrite's `k1 - k2`, ...), in real arithmetic, so
//! terms that cancel numerically cancel in the label too (a rounding residue of such a
//! cancellation is labelled zero). A label that grows past [`MAX_TERMS`] terms or a monomial
//! past [`MAX_DEGREE`] factors is dropped (the constant stays a bare literal); none of the
//! shipped specs' constants is (`codegen/tests/literals.rs`). Setting `VJOINT_TRACE_CONSTANTS`
//! prints where each constant that stays bare was made and which label it lost
//! ([`trace_enabled`]).
//!
//! The table is keyed by the constant's value (its absolute value's bits, the label carrying
//! the sign), not by node: a constant node is shared by every use of its value, and folding
//! computes values. So a label names *one* spec expression with that value; two parameters
//! with equal values share the first label recorded. Round numbers (`2`, `0.5`, integers and
//! halves up to 64: the algorithms' own factors) are never labelled and always fold as
//! numbers, so `2 * x` never reads as a mass that happens to be 2.
//!
//! [`Graph::constant_names`] picks the constants worth a name: those whose label folds more
//! than one parameter (a bare parameter is the spec's own digits and stays a literal), is
//! short and has only the algorithms' own coefficients (`2`, `0.5`); the generator emits them
//! as module-level `const` items documented by their label.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::{ExprId, Graph, Node};

/// Most terms a label keeps while folding (beyond it the label is dropped): the shipped
/// specs' longest named folds (the PUMA's `M[0][0]` constant, a sum of inertias over all its
/// links) have 34.
const MAX_TERMS: usize = 64;
/// Most factors of one monomial while folding.
const MAX_DEGREE: usize = 4;
/// Most terms of a label that names a constant.
const NAME_TERMS: usize = 3;
/// Longest rendered label that names a constant.
const NAME_LEN: usize = 32;

/// A polynomial over named spec parameters: a sum of `coefficient * product of parameters`,
/// terms in a canonical order, no zero coefficient. Labels are combined as the graph folds
/// constants; [`Graph::constant_names`] picks the ones that name a constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// `(sorted parameter names, repeated for powers; coefficient)`.
    terms: Vec<(Vec<String>, f64)>,
}

impl Label {
    /// The spec parameter `name` (e.g. `m5`, `rc5z`, `Iyy4`).
    pub fn parameter(name: &str) -> Label {
        Label {
            terms: vec![(vec![name.to_owned()], 1.0)],
        }
    }

    /// The number `c` (`0` is the empty sum).
    pub fn number(c: f64) -> Label {
        Label::from_terms(vec![(Vec::new(), c)]).expect("one term")
    }

    fn from_terms(terms: Vec<(Vec<String>, f64)>) -> Option<Label> {
        let mut acc: BTreeMap<Vec<String>, f64> = BTreeMap::new();
        for (mut m, c) in terms {
            if m.len() > MAX_DEGREE || !c.is_finite() {
                return None;
            }
            m.sort();
            *acc.entry(m).or_insert(0.0) += c;
        }
        let mut terms: Vec<(Vec<String>, f64)> =
            acc.into_iter().filter(|(_, c)| *c != 0.0).collect();
        if terms.len() > MAX_TERMS {
            return None;
        }
        // Positive terms first, then by degree, then by name.
        terms.sort_by(|(ma, ca), (mb, cb)| {
            (*ca < 0.0, ma.len(), ma).cmp(&(*cb < 0.0, mb.len(), mb))
        });
        Some(Label { terms })
    }

    /// `self + other`.
    pub fn add(&self, other: &Label) -> Option<Label> {
        Label::from_terms(self.terms.iter().chain(&other.terms).cloned().collect())
    }

    /// `self - other`.
    pub fn sub(&self, other: &Label) -> Option<Label> {
        self.add(&other.scale(-1.0))
    }

    /// `self * other`.
    pub fn mul(&self, other: &Label) -> Option<Label> {
        if self.terms.len() * other.terms.len() > 4 * MAX_TERMS {
            return None;
        }
        let mut terms = Vec::new();
        for (ma, ca) in &self.terms {
            for (mb, cb) in &other.terms {
                terms.push((ma.iter().chain(mb).cloned().collect(), ca * cb));
            }
        }
        Label::from_terms(terms)
    }

    /// `self / other`, only for a single term `other` (`k` or `k * a4 ...`) that divides every
    /// term of `self` (another quotient of parameters is no polynomial).
    pub fn div(&self, other: &Label) -> Option<Label> {
        let [(d, k)] = other.terms.as_slice() else {
            return None;
        };
        if d.is_empty() {
            return Some(self.scale(1.0 / k));
        }
        let mut terms = Vec::with_capacity(self.terms.len());
        for (m, c) in &self.terms {
            // `m` and `d` are sorted: remove `d`'s factors from `m`, all of them or fail.
            let mut rest = Vec::with_capacity(m.len());
            let mut want = d.iter().peekable();
            for a in m {
                if want.peek() == Some(&a) {
                    want.next();
                } else {
                    rest.push(a.clone());
                }
            }
            if want.next().is_some() {
                return None;
            }
            terms.push((rest, c / k));
        }
        Label::from_terms(terms)
    }

    /// `c * self`.
    pub fn scale(&self, c: f64) -> Label {
        Label {
            terms: self.terms.iter().map(|(m, k)| (m.clone(), k * c)).collect(),
        }
        .normalised()
    }

    fn normalised(self) -> Label {
        Label::from_terms(self.terms).unwrap_or(Label { terms: Vec::new() })
    }

    /// Whether the label is zero (the empty sum).
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Whether the label is a plain number (no parameter).
    pub fn is_number(&self) -> bool {
        self.terms.iter().all(|(m, _)| m.is_empty())
    }

    /// Whether the label folds more than one parameter occurrence or scales one: what makes a
    /// constant worth a name (a bare `m5` is the spec's own literal).
    pub fn is_fold(&self) -> bool {
        match self.terms.as_slice() {
            [(m, c)] => m.len() > 1 || (m.len() == 1 && c.abs() != 1.0),
            terms => terms.iter().any(|(m, _)| !m.is_empty()),
        }
    }

    /// Whether every coefficient is one the algorithms themselves write (`1`, `2`, `0.5`, ...:
    /// a multiple of 1/2 up to 4). A coefficient such as `1.25` is a fold whose value happened
    /// to be round (`m4 + m5 + m6` on the PUMA) and lost its parameters: such a label is true
    /// but would mislead, so it names nothing.
    pub fn has_plain_coefficients(&self) -> bool {
        self.terms
            .iter()
            .all(|(_, c)| c.abs() <= 4.0 && (2.0 * c).fract() == 0.0)
    }

    /// The parameters the label reads.
    pub fn parameters(&self) -> impl Iterator<Item = &str> {
        self.terms
            .iter()
            .flat_map(|(m, _)| m.iter().map(String::as_str))
    }

    /// The value of the polynomial with `value(name)` for each parameter, in `f64` (`None` if
    /// a parameter has no value).
    pub fn eval(&self, value: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
        let mut sum = 0.0;
        for (m, c) in &self.terms {
            let mut p = *c;
            for a in m {
                p *= value(a)?;
            }
            sum += p;
        }
        Some(sum)
    }

    /// The label as an expression: `m5 * rc5z`, `Iyy4 - Ixx4`, `Ixx4 + m4 * rc4z^2`.
    pub fn render(&self) -> String {
        let mut s = String::new();
        for (i, (m, c)) in self.terms.iter().enumerate() {
            let neg = *c < 0.0;
            match (i, neg) {
                (0, true) => s.push('-'),
                (0, false) => {}
                (_, true) => s.push_str(" - "),
                (_, false) => s.push_str(" + "),
            }
            let mut factors = Vec::new();
            if c.abs() != 1.0 || m.is_empty() {
                factors.push(format!("{:?}", c.abs()).trim_end_matches(".0").to_owned());
            }
            let mut k = 0;
            while k < m.len() {
                let power = m[k..].iter().take_while(|a| **a == m[k]).count();
                factors.push(if power == 1 {
                    m[k].clone()
                } else {
                    format!("{}^{power}", m[k])
                });
                k += power;
            }
            let _ = write!(s, "{}", factors.join(" * "));
        }
        if s.is_empty() { "0".to_owned() } else { s }
    }

    /// The Rust constant name of a label too long (or with coefficients too odd) to spell
    /// out: `FOLD_` and its first four parameters, `FOLD_A4_M5_M6_M7` for
    /// `a4^2 * m5 + a4^2 * m6 + a4^2 * m7`; its documentation writes the label out.
    pub fn fold_name(&self) -> String {
        let mut names: Vec<&str> = Vec::new();
        for p in self.parameters() {
            if !names.contains(&p) {
                names.push(p);
            }
        }
        let mut out = String::from("FOLD");
        for p in names.iter().take(4) {
            out.push('_');
            out.push_str(&p.to_uppercase());
        }
        if names.len() > 4 {
            out.push_str("_ETC");
        }
        out
    }

    /// The Rust constant name of the label: `M5_RC5Z`, `IYY4_MINUS_IXX4`, `IXX4_PLUS_M4_RC4Z_SQ`.
    /// It always holds a `_`, so it never equals a robot's type name (which has none).
    pub fn const_name(&self) -> String {
        let r = self.render();
        let mut out = String::new();
        for tok in r.split(' ') {
            let piece = match tok {
                "*" => "_".to_owned(),
                "+" => "_PLUS_".to_owned(),
                "-" => "_MINUS_".to_owned(),
                t => {
                    let t = t.strip_prefix('-').map_or_else(
                        || t.to_owned(),
                        |rest| {
                            out.push_str("MINUS_");
                            rest.to_owned()
                        },
                    );
                    t.replace("^2", "_SQ")
                        .replace("^3", "_CUBE")
                        .replace('^', "_POW")
                        .replace('.', "_")
                        .to_uppercase()
                }
            };
            out.push_str(&piece);
        }
        // Never a robot's type name (`vjoint_model::ident::type_name` drops every `_`), never
        // starting with a digit.
        if out.starts_with(|c: char| c.is_ascii_digit()) || !out.contains('_') {
            out.insert_str(0, "K_");
        }
        out
    }
}

/// Whether the debugging hook `VJOINT_TRACE_CONSTANTS` is set (read once): the graph then
/// records where each constant is first created without a label, and
/// [`Graph::constant_names`] prints, on standard error, the reachable constants that stay bare
/// (no label, or a label that names nothing) with that call stack, to find where a label is
/// lost.
pub(crate) fn trace_enabled() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("VJOINT_TRACE_CONSTANTS").is_some())
}

/// Whether `c` is a round number that folds as a number, never as a parameter: an integer or
/// a multiple of 1/64 up to 64 in magnitude.
pub(crate) fn is_round(c: f64) -> bool {
    let x = c.abs() * 64.0;
    c.abs() <= 64.0 && x == x.trunc()
}

/// A named constant of [`Graph::constant_names`].
#[derive(Clone, Debug, PartialEq)]
pub struct NamedConstant {
    /// The Rust name (`M5_RC5Z`, or a derived parameter's own: `XXR3`).
    pub name: String,
    /// The value: positive (constants in the graph's operands are positive), but a derived
    /// parameter keeps its own sign.
    pub value: f64,
    /// What it folds (a derived parameter: the parameter itself, `XXR3`).
    pub label: Label,
    /// For a derived parameter, its definition.
    pub derived: Option<Derived>,
}

/// The kinds of [`Derived`] parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DerivedKind {
    /// A regrouped inertial parameter (`XXR4`: part of a link's inertia moved into the link
    /// before it, Khalil & Kleinfinger 1987).
    Regrouped,
    /// A link's own parameter in the body frame the kernels use (`XX4`, `MX4`), where that is
    /// not the frame the spec gives the link in.
    Body,
    /// The reciprocal of a constant pivot (`INV_XXR5`): its expression is the pivot's, the
    /// value `1 / expression`.
    Reciprocal,
}

/// A parameter the generator derives from the spec's ([`Graph::define_parameter`]): a
/// regrouped inertial parameter, or a link's parameter in a body frame other than its spec's.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Which kind of parameter.
    pub kind: DerivedKind,
    /// Its value.
    pub value: f64,
    /// What it is and what it folds, in words, one clause a line (`link 5's inertia ZZ about
    /// its origin ...`).
    pub description: String,
    /// Its expression over the spec's parameters, where short enough to know.
    pub expression: Option<Label>,
}

/// Khalil's names of the first moments of mass in a body frame.
const MOMENT_NAMES: [&str; 3] = ["MX", "MY", "MZ"];
/// Khalil's names of the inertia entries about a body frame's origin.
const INERTIA_NAMES: [[&str; 3]; 3] = [["XX", "XY", "XZ"], ["XY", "YY", "YZ"], ["XZ", "YZ", "ZZ"]];
/// Longest expression a body-frame parameter's documentation writes out.
const EXPRESSION_LEN: usize = 72;

/// A link's body frame where it is not the frame its spec gives the link in (standard DH,
/// URDF axes other than `z`): `x_body = rot x_spec + pos`.
#[derive(Clone, Debug)]
pub struct BodyFrame {
    /// The rotation.
    pub rot: [[f64; 3]; 3],
    /// The offset.
    pub pos: [f64; 3],
    /// What the frame is, in words (`DH frame 4 before its TransX(a4) RotX(alpha4)`).
    pub words: String,
}

impl BodyFrame {
    /// The rotation's entries as labels: known where they are `0` or `+-1`.
    fn exact_rotation(&self) -> [[Lab; 3]; 3] {
        let entry = |x: f64| (x == 0.0 || x.abs() == 1.0).then(|| Label::number(x));
        self.rot.map(|row| row.map(entry))
    }

    /// The labels of a centre of mass and an inertia about it carried into the body frame:
    /// `rot c + pos`, `rot I rot^T`; unknown where the rotation has an entry other than `0`
    /// and `+-1` or an offset has no label.
    fn carry(&self, g: &Graph, c: &[Lab; 3], ic: &[[Lab; 3]; 3]) -> ([Lab; 3], [[Lab; 3]; 3]) {
        let k = self.exact_rotation();
        let pos: [Lab; 3] = self.pos.map(|x| g.label_of_value(x));
        let apply = |a: usize, v: &dyn Fn(usize) -> Lab| {
            (0..3).fold(lab::number(0.0), |acc, b| {
                lab::add(&acc, &lab::mul(&k[a][b], &v(b)))
            })
        };
        let cb = std::array::from_fn(|a| lab::add(&apply(a, &|b| c[b].clone()), &pos[a]));
        let ki: [[Lab; 3]; 3] =
            std::array::from_fn(|a| std::array::from_fn(|d| apply(a, &|b| ic[b][d].clone())));
        let ib = std::array::from_fn(|a| std::array::from_fn(|b| apply(b, &|d| ki[a][d].clone())));
        (cb, ib)
    }

    /// Define link `joint`'s body-frame parameter `{name}{joint}` of value `v`, with its
    /// expression over the spec's parameters where short.
    fn define(&self, g: &mut Graph, joint: usize, name: &str, quantity: &str, v: f64, l: Lab) {
        let description = format!("link {joint}'s {quantity},\nin {}", self.words);
        let expression = l.filter(|l| l.render().len() <= EXPRESSION_LEN);
        g.define_parameter(
            &format!("{name}{joint}"),
            v,
            DerivedKind::Body,
            description,
            expression,
        );
    }
}

/// The label of the spec parameter `name` of value `v`: an exact zero has no term.
fn spec_label(v: f64, name: String) -> Lab {
    if v == 0.0 {
        lab::number(0.0)
    } else {
        Some(Label::parameter(&name))
    }
}

/// Labels that may be unknown, and their arithmetic (unknown in, unknown out; a known zero
/// times anything is zero).
pub mod lab {
    use super::Label;

    /// A label or none (unknown).
    pub type Lab = Option<Label>;

    /// `a + b`.
    pub fn add(a: &Lab, b: &Lab) -> Lab {
        a.as_ref()?.add(b.as_ref()?)
    }

    /// `a - b`.
    pub fn sub(a: &Lab, b: &Lab) -> Lab {
        a.as_ref()?.sub(b.as_ref()?)
    }

    /// `a * b`: zero if either is a known zero.
    pub fn mul(a: &Lab, b: &Lab) -> Lab {
        let zero = |x: &Lab| x.as_ref().is_some_and(Label::is_zero);
        if zero(a) || zero(b) {
            return Some(Label::number(0.0));
        }
        a.as_ref()?.mul(b.as_ref()?)
    }

    /// The number `c`.
    pub fn number(c: f64) -> Lab {
        Some(Label::number(c))
    }
}
use lab::Lab;

impl Graph {
    /// Record where the constant `v` is created if it has no label yet and is not round
    /// ([`trace_enabled`]): the generator's frames of the call stack.
    pub(super) fn trace_origin(&mut self, v: f64) {
        self.trace_why(v, "");
    }

    /// [`Graph::trace_origin`], saying why the constant has no label (`why`).
    pub(super) fn trace_why(&mut self, v: f64, why: &str) {
        let key = v.abs().to_bits();
        if !v.is_finite() || is_round(v) || self.labels.contains_key(&key) {
            return;
        }
        if self.origins.contains_key(&key) {
            return;
        }
        let trace = std::backtrace::Backtrace::force_capture().to_string();
        let frames: Vec<&str> = trace
            .lines()
            .map(str::trim)
            .filter(|l| l.contains("vjoint") && !l.contains("trace_origin"))
            .filter(|l| !l.starts_with("at "))
            .take(12)
            .collect();
        let mut origin = why.to_owned();
        for f in frames {
            origin.push_str("\n    ");
            origin.push_str(f);
        }
        self.origins.insert(key, origin);
    }

    /// Print the reachable constant `c` (positive) that stays bare, with its label and where it
    /// was created ([`trace_enabled`]).
    fn trace_bare(&self, c: f64, label: Option<&Label>) {
        let origin = self
            .origins
            .get(&c.to_bits())
            .map_or("(not recorded)", String::as_str);
        let label = label.map_or_else(|| "no label".to_owned(), Label::render);
        eprintln!("bare constant {c:?} ({label}), created at {origin}");
    }

    /// Record that the constant `v` is the spec quantity `label` (the first label of a value
    /// wins; round numbers and zero are never labelled). Returns the constant's node.
    pub fn label_constant(&mut self, v: f64, label: Label) -> ExprId {
        self.record_label(v, Some(label));
        self.constant(v)
    }

    /// Record that `v` is the spec parameter `label` ([`Graph::record_label`]) and, for a
    /// single parameter, its value (so that a fold that rounds to another value of it is told
    /// apart, [`Graph::constant_names`]).
    fn record_parameter(&mut self, v: f64, label: Label) {
        if let [(m, c)] = label.terms.as_slice()
            && m.len() == 1
            && c.abs() == 1.0
            && v != 0.0
        {
            self.parameter_values.entry(m[0].clone()).or_insert(v.abs());
        }
        self.record_label(v, Some(label));
    }

    /// Whether [`Graph::record_label`] would keep a label for `v`: not zero, round or
    /// already labelled.
    pub(super) fn can_take_label(&self, v: f64) -> bool {
        v != 0.0 && v.is_finite() && !is_round(v) && !self.labels.contains_key(&v.abs().to_bits())
    }

    pub(super) fn record_label(&mut self, v: f64, label: Option<Label>) {
        let Some(label) = label else { return };
        // A number labels nothing, but zero does: a residue of rounding (`5.6e-17` where the
        // spec's quantities cancel in real arithmetic) keeps the folds it enters labelled.
        if v == 0.0 || !v.is_finite() || is_round(v) || (label.is_number() && !label.is_zero()) {
            return;
        }
        let (key, label) = if v < 0.0 {
            ((-v).to_bits(), label.scale(-1.0))
        } else {
            (v.to_bits(), label)
        };
        self.labels.entry(key).or_insert(label);
    }

    /// Label the spec's parameters of joint number `joint` (1-based, as in `q1`): its link's
    /// mass `m{joint}`, centre of mass `rc{joint}x` ..., inertia about the centre of mass
    /// `Ixx{joint}`, `Ixy{joint}` ..., its rotor inertia `Ir{joint}`, its placement's lengths
    /// (`a{joint}`, `d{joint}` of its DH row, or its URDF origin `o{joint}x` ...), and the constants the
    /// generator folds from them before they enter the graph (`BodyInertia::constant`): the
    /// first moments `m c` and the inertia about the link frame's origin,
    /// `I + m (|c|^2 1 - c c^T)`. `com` and `inertia` are the values in the frame the graph
    /// uses: the spec's own where `frame` is `None`; otherwise `frame` moved them there, their
    /// labels follow it (exactly where its rotation is a signed permutation), and the first
    /// moments and the inertia about the body origin are defined as body-frame parameters in
    /// Khalil's notation (`MX4`, `XX4`, [`Graph::define_parameter`]).
    pub fn label_link(
        &mut self,
        joint: usize,
        spec: &vjoint_model::Joint,
        frame: Option<&BodyFrame>,
        com: [f64; 3],
        inertia: &[[f64; 3]; 3],
    ) {
        let link = &spec.link;
        let p = |name: &str| Label::parameter(&format!("{name}{joint}"));
        self.record_parameter(link.mass, p("m"));
        self.record_parameter(spec.rotor_inertia, p("Ir"));
        // The placement's lengths: DH `a{joint}`, `d{joint}` (the row of this joint), or the
        // URDF origin `o{joint}x` ...
        match &spec.placement {
            vjoint_model::JointPlacement::Dh(row) => {
                self.record_parameter(row.a, p("a"));
                self.record_parameter(row.d, p("d"));
            }
            vjoint_model::JointPlacement::Urdf(u) => {
                for (v, a) in u.xyz.into_iter().zip(["x", "y", "z"]) {
                    self.record_parameter(v, Label::parameter(&format!("o{joint}{a}")));
                }
            }
        }
        const AXES: [&str; 3] = ["x", "y", "z"];
        let m = p("m");
        // The spec's own labels (zero entries are exact zeros: no term).
        let own = spec_label;
        let c: [Lab; 3] =
            std::array::from_fn(|a| own(link.com[a], format!("rc{joint}{}", AXES[a])));
        let ic: [[Lab; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let (a, b) = (a.min(b), a.max(b));
                own(
                    link.inertia[a][b],
                    format!("I{}{}{joint}", AXES[a], AXES[b]),
                )
            })
        });
        let (c, ic) = match frame {
            None => (c, ic),
            Some(f) => f.carry(self, &c, &ic),
        };
        // The labels of the values themselves: an exact zero has no term.
        let zero_or = |v: f64, l: &Lab| {
            if v == 0.0 {
                lab::number(0.0)
            } else {
                l.clone()
            }
        };
        let c: [Lab; 3] = std::array::from_fn(|a| zero_or(com[a], &c[a]));
        for a in 0..3 {
            if let Some(l) = &c[a] {
                self.record_parameter(com[a], l.clone());
            }
            let h = lab::mul(&Some(m.clone()), &c[a]);
            match frame {
                None => self.record_label(link.mass * com[a], h),
                Some(f) => {
                    let name = MOMENT_NAMES[a];
                    let quantity =
                        format!("first moment of mass `{name}` about its body origin (kg m)");
                    f.define(self, joint, name, &quantity, link.mass * com[a], h);
                }
            }
        }
        // As BodyInertia::constant folds them, in the same f64 operations.
        let c2 = com[0] * com[0] + com[1] * com[1] + com[2] * com[2];
        let c2_label = (0..3).fold(lab::number(0.0), |acc, k| {
            lab::add(&acc, &lab::mul(&c[k], &c[k]))
        });
        for a in 0..3 {
            for b in a..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                let ic_ab = zero_or(inertia[a][b], &ic[a][b]);
                if let Some(l) = &ic_ab {
                    self.record_parameter(inertia[a][b], l.clone());
                }
                let io = inertia[a][b] + link.mass * (c2 * delta - com[a] * com[b]);
                let io_label = lab::add(
                    &ic_ab,
                    &lab::mul(
                        &Some(m.clone()),
                        &lab::sub(
                            &lab::mul(&c2_label, &lab::number(delta)),
                            &lab::mul(&c[a], &c[b]),
                        ),
                    ),
                );
                match frame {
                    None => self.record_label(io, io_label),
                    Some(f) => {
                        let name = INERTIA_NAMES[a][b];
                        let quantity = format!("inertia `{name}` about its body origin (kg m^2)");
                        f.define(self, joint, name, &quantity, io, io_label);
                    }
                }
            }
        }
    }

    /// Label the spec's parameters of virtual joint number `number` (1-based, in spec order):
    /// its axis `v{number}ax` ..., its origin `v{number}ox` ... (spec frame of the link it
    /// rides on) and its inertia `Iv{number}`; and the values the kernels use: `axis` and
    /// `origin` in the body frame (`frame` moved them there where it is `Some`: their labels
    /// follow it exactly for signed-permutation rotations, else they are defined as body-frame
    /// parameters `V{number}AX` ..., [`Graph::define_parameter`]), and, for a revolute joint,
    /// the velocity `moment = origin x axis` of the body origin for a unit rate.
    #[allow(clippy::too_many_arguments)]
    pub fn label_virtual(
        &mut self,
        number: usize,
        spec: &vjoint_model::VirtualJoint,
        frame: Option<&BodyFrame>,
        axis: [f64; 3],
        origin: [f64; 3],
        moment: Option<[f64; 3]>,
    ) {
        const AXES: [&str; 3] = ["x", "y", "z"];
        self.record_parameter(spec.inertia, Label::parameter(&format!("Iv{number}")));
        let own = spec_label;
        let a: [Lab; 3] =
            std::array::from_fn(|k| own(spec.axis[k], format!("v{number}a{}", AXES[k])));
        let o: [Lab; 3] =
            std::array::from_fn(|k| own(spec.origin[k], format!("v{number}o{}", AXES[k])));
        for k in 0..3 {
            if let Some(l) = &a[k] {
                self.record_parameter(spec.axis[k], l.clone());
            }
            if let Some(l) = &o[k] {
                self.record_parameter(spec.origin[k], l.clone());
            }
        }
        let zero_or = |v: f64, l: Lab| if v == 0.0 { lab::number(0.0) } else { l };
        let (a, o) = match frame {
            None => (a, o),
            Some(f) => {
                let rot = f.exact_rotation();
                let turn = |v: &[Lab; 3], r: usize| {
                    (0..3).fold(lab::number(0.0), |acc, b| {
                        lab::add(&acc, &lab::mul(&rot[r][b], &v[b]))
                    })
                };
                let ab: [Lab; 3] = std::array::from_fn(|r| zero_or(axis[r], turn(&a, r)));
                let ob: [Lab; 3] = std::array::from_fn(|r| {
                    zero_or(
                        origin[r],
                        lab::add(&turn(&o, r), &self.label_of_value(f.pos[r])),
                    )
                });
                let mut define = |what: &str, letter: &str, v: [f64; 3], l: &[Lab; 3]| {
                    std::array::from_fn(|r| {
                        if l[r].is_some() || v[r] == 0.0 {
                            return l[r].clone();
                        }
                        let name = format!("V{number}{letter}{}", AXES[r].to_uppercase());
                        let description = format!(
                            "virtual joint {number}'s {what}, `{}` component,\nin {}",
                            AXES[r], f.words
                        );
                        self.define_parameter(&name, v[r], DerivedKind::Body, description, None);
                        self.label_of_value(v[r])
                    })
                };
                let ab = define("unit axis", "A", axis, &ab);
                let ob = define("point on the axis (m)", "O", origin, &ob);
                (ab, ob)
            }
        };
        for k in 0..3 {
            self.record_label(axis[k], a[k].clone());
            self.record_label(origin[k], o[k].clone());
        }
        if let Some(m) = moment {
            for (k, &v) in m.iter().enumerate() {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let l = lab::sub(&lab::mul(&o[i], &a[j]), &lab::mul(&o[j], &a[i]));
                self.record_label(v, zero_or(v, l));
            }
        }
    }

    /// Give the value `v` the label of `like` (the same quantity computed in another order),
    /// unless it has one: a regrouping's copy of a link's own parameters.
    pub fn label_like(&mut self, v: f64, like: f64) {
        if self.can_take_label(v) {
            let label = self.label_of_value(like);
            self.record_label(v, label);
        }
    }

    /// Label the spec's gravity vector `gx`, `gy`, `gz` (base frame).
    pub fn label_gravity(&mut self, gravity: [f64; 3]) {
        for (v, name) in gravity.into_iter().zip(["gx", "gy", "gz"]) {
            self.record_parameter(v, Label::parameter(name));
        }
    }

    /// From now on the emitter writes each of `named` by its name (`-NAME` for its negative)
    /// instead of its literal; the caller emits the `const` items.
    pub fn use_constant_names(&mut self, named: &[NamedConstant]) {
        for n in named {
            self.const_names
                .insert(n.value.abs().to_bits(), (n.name.clone(), n.value < 0.0));
        }
    }

    /// The name the emitter writes for the constant `c` (by its absolute value), if any, and
    /// whether `c` is the named constant's negative.
    pub fn constant_name(&self, c: f64) -> Option<(&str, bool)> {
        self.const_names
            .get(&c.abs().to_bits())
            .map(|(name, negative)| (name.as_str(), (c < 0.0) != *negative))
    }

    /// Define the derived parameter `name` (an identifier without `_`: `XXR3`) of value
    /// `value`: from now on `value` is labelled `name` (unless it is already a parameter's
    /// value, or zero, or round: then nothing is defined; a fold's label gives way), and
    /// [`Graph::constant_names`] names it.
    pub fn define_parameter(
        &mut self,
        name: &str,
        value: f64,
        kind: DerivedKind,
        description: String,
        expression: Option<Label>,
    ) {
        if value == 0.0
            || !value.is_finite()
            || is_round(value)
            || self
                .labels
                .get(&value.abs().to_bits())
                .is_some_and(|l| !l.is_fold())
            || self.derived.get(name).is_some_and(|d| d.value != value)
        {
            return;
        }
        // A fold's label the value had gives way: the parameter documents what it folds.
        self.labels.remove(&value.abs().to_bits());
        self.record_label(value, Some(Label::parameter(name)));
        self.derived.insert(
            name.to_owned(),
            Derived {
                kind,
                value,
                description,
                expression,
            },
        );
    }

    /// The constant `1 / c` (a constant pivot's reciprocal). Where `c` has a label, `1 / c` is
    /// defined as a parameter of its own, `INV_` and the pivot's name (`INV_XXR5`,
    /// `INV_IR6_PLUS_IZZ6`), documented by the pivot's expression, so that the folds it enters
    /// keep a label.
    pub fn reciprocal_constant(&mut self, c: f64) -> ExprId {
        let r = 1.0 / c;
        if self.can_take_label(r)
            && let Some(label) = self.label_of_value(c).filter(|l| !l.is_number())
        {
            let pivot = match label.terms.as_slice() {
                [(m, k)] if m.len() == 1 && k.abs() == 1.0 => m[0].to_uppercase(),
                _ if label.has_plain_coefficients()
                    && label.terms.len() <= NAME_TERMS
                    && label.render().len() <= NAME_LEN =>
                {
                    label.const_name()
                }
                _ => label.fold_name(),
            };
            let base = format!("INV_{pivot}");
            let name = (1..)
                .map(|i| {
                    if i == 1 {
                        base.clone()
                    } else {
                        format!("{base}_{i}")
                    }
                })
                .find(|n| self.derived.get(n).is_none_or(|d| d.value == r))
                .unwrap_or(base);
            let description = "a factorisation multiplies by it instead of dividing".to_owned();
            self.define_parameter(&name, r, DerivedKind::Reciprocal, description, Some(label));
        }
        self.constant(r)
    }

    /// The derived parameters ([`Graph::define_parameter`]), by name.
    pub fn derived_parameters(&self) -> &BTreeMap<String, Derived> {
        &self.derived
    }

    /// Whether the constant `c` (positive) has the label of one parameter, `d3` or `-XXR2`,
    /// but another value than that parameter's own: a fold that rounded (`d2 - (d2 + d3)`).
    fn is_rounded_parameter(&self, c: f64, label: &Label) -> bool {
        let [(m, k)] = label.terms.as_slice() else {
            return false;
        };
        if m.len() != 1 || k.abs() != 1.0 {
            return false;
        }
        let own = self
            .parameter_values
            .get(&m[0])
            .copied()
            .or_else(|| self.derived.get(&m[0]).map(|d| d.value.abs()));
        own.is_some_and(|o| o.to_bits() != c.to_bits())
    }

    /// The derived parameter `label` is, with its sign (`MXR3` or `-MXR3`).
    fn as_derived(&self, label: &Label) -> Option<(&str, f64)> {
        match label.terms.as_slice() {
            [(m, c)] if m.len() == 1 && c.abs() == 1.0 => self
                .derived
                .get_key_value(&m[0])
                .map(|(name, _)| (name.as_str(), *c)),
            _ => None,
        }
    }

    /// The label of the value `v`: the recorded one (sign applied), or the number itself if
    /// it is round.
    pub fn label_of_value(&self, v: f64) -> Option<Label> {
        if is_round(v) {
            return Some(Label::number(v));
        }
        let l = self.labels.get(&v.abs().to_bits())?;
        Some(if v < 0.0 { l.scale(-1.0) } else { l.clone() })
    }

    /// Whether the value `v` has a label ([`Graph::label_of_value`] is `Some`), without making
    /// it.
    pub fn has_label(&self, v: f64) -> bool {
        is_round(v) || self.labels.contains_key(&v.abs().to_bits())
    }

    /// Whether the value `v` is labelled as one parameter (a spec's, or a derived one's), its
    /// sign aside.
    pub fn is_parameter_value(&self, v: f64) -> bool {
        self.labels
            .get(&v.abs().to_bits())
            .is_some_and(|l| !l.is_fold() && !l.is_number())
    }

    /// The label of the constant node `e`, if it is a labelled constant.
    pub fn label(&self, e: ExprId) -> Option<Label> {
        self.label_of_value(self.as_const(e)?)
    }

    /// The constant `v` folded from constants, with the label `op` gives their labels.
    pub(super) fn fold(
        &mut self,
        x: f64,
        y: f64,
        v: f64,
        op: fn(&Label, &Label) -> Option<Label>,
    ) -> ExprId {
        // The first label of a value wins: a value that has one (or can have none) costs no
        // label arithmetic.
        if self.can_take_label(v) {
            let (lx, ly) = (self.label_of_value(x), self.label_of_value(y));
            let label = match (&lx, &ly) {
                (Some(a), Some(b)) => op(a, b),
                _ => None,
            };
            if label.is_none() && trace_enabled() {
                let show = |l: &Option<Label>| l.as_ref().map_or("no label".into(), Label::render);
                let mut why = format!("fold of {x:?} [{}] and {y:?} [{}]", show(&lx), show(&ly));
                for (w, l) in [(x, &lx), (y, &ly)] {
                    if l.is_none()
                        && let Some(o) = self.origins.get(&w.abs().to_bits())
                    {
                        let _ = write!(why, "\n  < {w:?}: {}", o.replace('\n', "\n  "));
                    }
                }
                self.trace_why(v, &why);
            }
            self.record_label(v, label);
        }
        self.constant(v)
    }

    /// The constants reachable from `outputs` that deserve a name: a label that folds spec
    /// parameters ([`Label::is_fold`]), by their (positive) value, in increasing value. A label
    /// with plain coefficients ([`Label::has_plain_coefficients`]) and short (at most three
    /// terms, 32 characters) spells the name ([`Label::const_name`]), another gets a
    /// [`Label::fold_name`]; names are unique (a repeated one gets `_2`, ...).
    /// First the derived parameters these labels read and those reachable themselves, by name,
    /// each with its own sign.
    pub fn constant_names(&self, outputs: &[ExprId]) -> Vec<NamedConstant> {
        let mut seen = vec![false; self.len()];
        let mut stack: Vec<ExprId> = outputs.to_vec();
        let mut consts = Vec::new();
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n.index()], true) {
                continue;
            }
            let node = self.node(n);
            if let Node::Const(c) = *node {
                consts.push(c.abs());
            }
            stack.extend(node.operands());
        }
        consts.sort_by(f64::total_cmp);
        consts.dedup();
        let mut taken: BTreeMap<String, usize> = BTreeMap::new();
        let mut folds = Vec::new();
        let mut derived: BTreeMap<&str, &Derived> = BTreeMap::new();
        let trace = trace_enabled();
        for c in consts {
            let Some(label) = self.labels.get(&c.to_bits()) else {
                if trace && !is_round(c) {
                    self.trace_bare(c, None);
                }
                continue;
            };
            let rounded = self.is_rounded_parameter(c, label);
            if let Some((name, _)) = self.as_derived(label) {
                derived.insert(name, &self.derived[name]);
                if !rounded {
                    continue;
                }
            }
            if !label.is_fold() && !rounded {
                if trace && !is_round(c) && label.terms.len() != 1 {
                    self.trace_bare(c, Some(label));
                }
                continue;
            }
            for p in label.parameters() {
                if let Some((name, d)) = self.derived.get_key_value(p) {
                    derived.insert(name, d);
                }
            }
            let short = !rounded
                && label.has_plain_coefficients()
                && label.terms.len() <= NAME_TERMS
                && label.render().len() <= NAME_LEN;
            let base = if short {
                label.const_name()
            } else {
                label.fold_name()
            };
            let count = taken.entry(base.clone()).or_insert(0);
            *count += 1;
            let name = if *count == 1 {
                base
            } else {
                format!("{base}_{count}")
            };
            folds.push(NamedConstant {
                name,
                value: c,
                label: label.clone(),
                derived: None,
            });
        }
        let mut named: Vec<NamedConstant> = derived
            .into_iter()
            .map(|(name, d)| NamedConstant {
                name: name.to_owned(),
                value: d.value,
                label: Label::parameter(name),
                derived: Some(d.clone()),
            })
            .collect();
        named.extend(folds);
        named
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_cancel_like_polynomials_and_render_readably() {
        let m = Label::parameter("m4");
        let z = Label::parameter("rc4z");
        let mzz = m.mul(&z).unwrap().mul(&z).unwrap();
        let ixx = Label::parameter("Ixx4").add(&mzz).unwrap();
        let iyy = Label::parameter("Iyy4").add(&mzz).unwrap();
        assert_eq!(ixx.render(), "Ixx4 + m4 * rc4z^2");
        let d = iyy.sub(&ixx).unwrap();
        assert_eq!(d.render(), "Iyy4 - Ixx4");
        assert_eq!(d.const_name(), "IYY4_MINUS_IXX4");
        assert_eq!(ixx.const_name(), "IXX4_PLUS_M4_RC4Z_SQ");
        let two = Label::number(2.0).mul(&m).unwrap();
        assert_eq!(two.render(), "2 * m4");
        assert!(two.is_fold() && !m.is_fold() && d.is_fold());
        assert_eq!(two.div(&Label::number(4.0)).unwrap().render(), "0.5 * m4");
        assert_eq!(two.div(&m).unwrap().render(), "2");
        assert_eq!(two.div(&z), None);
        assert_eq!(
            mzz.scale(3.0)
                .div(&m.mul(&z).unwrap().scale(-2.0))
                .unwrap()
                .render(),
            "-1.5 * rc4z"
        );
        let v = |p: &str| match p {
            "m4" => Some(0.82),
            "rc4z" => Some(-0.019),
            "Ixx4" => Some(1.8e-3),
            "Iyy4" => Some(1.3e-3),
            _ => None,
        };
        assert_eq!(d.eval(&v), Some(1.3e-3 - 1.8e-3));
        assert_eq!(Label::parameter("x").eval(&v), None);
    }

    #[test]
    fn folding_constructors_carry_labels_and_names_need_a_fold() {
        let mut g = Graph::new();
        let m = g.label_constant(0.34, Label::parameter("m5"));
        let c = g.label_constant(0.1, Label::parameter("rc5z"));
        let h = g.mul(m, c);
        assert_eq!(g.label(h).unwrap().render(), "m5 * rc5z");
        // A negative fold: the positive constant carries the negated label.
        let d = g.sub(c, m);
        assert_eq!(g.label(d).unwrap().render(), "rc5z - m5");
        let x = g.input("q[0]");
        let t = g.mul(d, x);
        // Round numbers stay numbers.
        let two = g.constant(2.0);
        let twice = g.mul(two, h);
        assert_eq!(g.label(twice).unwrap().render(), "2 * m5 * rc5z");
        let named = g.constant_names(&[t, twice, m]);
        let names: Vec<&str> = named.iter().map(|n| n.name.as_str()).collect();
        assert_eq!(names, ["K_2_M5_RC5Z", "M5_MINUS_RC5Z"]);
    }
}

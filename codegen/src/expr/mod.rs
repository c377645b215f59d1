//! The expression graph: a hash-consed DAG of scalar `f64` expressions.
//!
//! Symbolic algorithms (forward kinematics, Jacobians, composite rigid bodies, Newton-Euler) run
//! on a [`Graph`]: every arithmetic operation goes through a constructor ([`Graph::add`],
//! [`Graph::mul`], ...) that first simplifies locally and then *hash-conses* the result, so two
//! structurally equal subexpressions are always one node ([`ExprId`]). The graph can then be
//! evaluated numerically ([`Graph::eval`]), counted ([`Graph::op_count`]) and turned into Rust
//! source ([`Emitter`], [`format_source`]).
//!
//! ```
//! use quote::quote;
//! use vjoint_codegen::expr::{Emitter, Graph, format_source};
//!
//! let mut g = Graph::new();
//! let q1 = g.input("q[0]");
//! let s1 = g.sin(q1);
//! let c1 = g.cos(q1);
//! g.set_name(s1, "s1");
//! g.set_name(c1, "c1");
//! let ss = g.mul(s1, s1);
//! let cc = g.mul(c1, c1);
//! let one = g.add(ss, cc); // the Pythagorean identity folds this to 1
//! assert!(g.is_one(one));
//! let l = g.constant(0.4318);
//! let x = g.mul(l, c1);
//! let minus_y = {
//!     let y = g.mul(l, s1);
//!     g.neg(y)
//! };
//! assert_eq!(g.eval(&[x], &[0.0]), vec![0.4318]);
//! assert_eq!(g.op_count(&[x, minus_y]).to_string(), "2 arithmetic (0 add, 2 mul, 0 div), 2 sin/cos, 0 sqrt, 1 neg");
//!
//! let body = Emitter::new().emit_section(&g, "Position", &[(x, quote!(p[0])), (minus_y, quote!(p[1]))]);
//! let src = format_source(quote! { pub fn position(q: &[f64; 1], p: &mut [f64; 2]) { #body } })?;
//! assert_eq!(src, "\
//! pub fn position(q: &[f64; 1], p: &mut [f64; 2]) {
//!     // Position
//!     let (s1, c1) = libm::sincos(q[0]);
//!     p[0] = 0.4318 * c1;
//!     p[1] = -(0.4318 * s1);
//! }
//! ");
//! # Ok::<(), syn::Error>(())
//! ```
//!
//! # Canonical forms
//!
//! The constructors keep the graph in the following normal form, so that equal values built in
//! different ways meet in one node:
//!
//! * **Negation floats to the top.** No operand of `Add`, `Sub`, `Mul` or `Div` is ever a `Neg`
//!   node or a negative constant; a negative constant `c` behaves exactly like `Neg(|c|)`:
//!   * `a + (-b) = a - b`, `(-a) + b = b - a`, `(-a) + (-b) = -(a + b)`;
//!   * `a - (-b) = a + b`, `(-a) - b = -(a + b)`, `-(a - b) = b - a`, `--a = a`;
//!   * `(-a) * b = -(a * b)`, `(-a) * (-b) = a * b`, and the same for `/`;
//!   * `c * x` with `c < 0` is `-(|c| * x)`; `x + c` with `c < 0` is `x - |c|`.
//!
//!   Consequently a `Neg` node can only be an output of the graph or the argument of `sqrt`;
//!   every other negation has been absorbed into a subtraction (this is what makes "negations
//!   that fold into a subtraction are free" hold by construction).
//! * **Commutative operands are ordered**: in `Add` and `Mul` a constant comes first, otherwise
//!   the operand with the smaller [`ExprId`] comes first. So `a * b` and `b * a` are one node.
//! * **Constant factors merge**: `c1 * (c2 * x) = (c1 c2) * x`. Constant factors are positive
//!   (see above) and never `0` or `1`. A constant is *not* pulled out of a product of
//!   non-constants (`(c x) y` stays as is, it does not become `c (x y)`): measured on the PUMA 560
//!   kernels that rewrite costs more than it shares (mass matrix 350 against 327 operations,
//!   operational-space inertia 1450 against 1370; 10-joint forward kinematics and Jacobian 314
//!   against 308), because `c x` is typically a shared lever-arm term.
//! * **Like terms merge**: `c1 x + c2 x = (c1 + c2) x`, `c1 x - c2 x = (c1 - c2) x`,
//!   `x + x = 2 x` (with `c = 1` when a term has no constant factor).
//! * **A sum carries at most one constant, first**: `c1 + (c2 + x) = (c1 + c2) + x`, and the
//!   same through subtractions (`c1 + (x - c2) = (c1 - c2) + x`, `(c2 - x) - c1 = (c2 - c1) - x`,
//!   ...).
//! * **Division by a power of two** is multiplication by its (exact) reciprocal: `x / 2 = 0.5 x`.
//!
//! Local simplifications (all exact in the sense of real arithmetic; constant folding is exact
//! f64 arithmetic, never a "close to zero" test):
//!
//! * constant folding of every operation, including `sqrt`, `sin` and `cos` (through `libm`, the
//!   library the generated code calls);
//! * `x + 0`, `x - 0`, `0 - x = -x`, `x * 0 = 0`, `x * 1`, `x * -1 = -x`, `0 / x = 0`, `x / 1`,
//!   `x - x = 0` (note: `x * 0 = 0` and `0 / x = 0` ignore NaN/infinity, as symbolic algebra
//!   does);
//! * cancellation: `(x - y) + y = x`, `y + (x - y) = x`, `(x + y) - y = x`, `(x + y) - x = y`,
//!   `x - (x - y) = y`, `x - (x + y) = -y`, `(x - y) - x = -y`;
//! * parity: `sin(-x) = -sin(x)`, `cos(-x) = cos(x)`, and `sin(b - a)`/`cos(b - a)` reuse an
//!   existing `sin(a - b)`/`cos(a - b)`;
//! * the Pythagorean identity. A *square term* is `k * s * s` where `s` is `sin(x)` or `cos(x)`
//!   and `k` is a constant, any expression, or absent (`1`); it is recognised in the shapes
//!   `s * s`, `k * (s * s)` and `(k * s) * s`. Then
//!   * `k sin(x)^2 + k cos(x)^2 = k` (same `x`, same `k`);
//!   * with constants `k1 != k2`: `k1 sin(x)^2 + k2 cos(x)^2 = k2 + (k1 - k2) sin(x)^2`
//!     (saves two operations);
//!   * `k - k sin(x)^2 = k cos(x)^2` and `k - k cos(x)^2 = k sin(x)^2`, only when the other
//!     trigonometric node already exists (so it never adds a `sin`/`cos` evaluation);
//!   * the partner of a square term is also looked for one level down a sum:
//!     `(y + k s^2) + k c^2 = y + k` and `(k s^2 - y) + k c^2 = k - y`. Deeper sums are not
//!     searched by the constructors (the graph is binary).
//!
//! # Passes over finished outputs
//!
//! What local rules cannot see (terms that cancel across shared sums, sums equal up to sign or
//! up to their constant, common factors) the passes see, each rebuilding a set of outputs
//! through the constructors: [`Graph::cancel_sums`] (every sum in a linear normal form over
//! non-sum atoms, like terms and constants collected, existing sums reused),
//! [`Graph::factor_sums`] (`a b + a c = a (b + c)` where the products are used once) and
//! [`Graph::merge_inline_constants`] (one constant per written sum).
//!
//! The graph is append-only and every node's operands are older than the node, so node order is
//! a topological order.

mod count;
mod emit;
mod eval;
mod hash;
mod linear;
mod provenance;
#[cfg(test)]
mod tests;

use std::collections::HashMap;

pub use count::{Latency, OpCount};
pub use emit::{EmitOptions, Emitter, SECTION_MACRO, float_literal, format_source, section_marker};
pub(crate) use provenance::is_round;
pub use provenance::{BodyFrame, Derived, DerivedKind, Label, NamedConstant, lab};

use hash::FxHashMap;

/// The handle of a node in a [`Graph`]. Cheap to copy; only meaningful for the graph that
/// created it. Ids are dense and increase in creation order (operands are always older than the
/// node that uses them).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ExprId(u32);

impl ExprId {
    /// The position of the node in the graph's arena (`0..graph.len()`).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of the expression graph.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Node {
    /// A constant (never `-0.0`).
    Const(f64),
    /// The input with this index in [`Graph::inputs`].
    Input(u32),
    /// `a + b`.
    Add(ExprId, ExprId),
    /// `a - b`.
    Sub(ExprId, ExprId),
    /// `a * b`.
    Mul(ExprId, ExprId),
    /// `a / b`.
    Div(ExprId, ExprId),
    /// `-a`.
    Neg(ExprId),
    /// `sqrt(a)`.
    Sqrt(ExprId),
    /// `sin(a)`.
    Sin(ExprId),
    /// `cos(a)`.
    Cos(ExprId),
}

impl Node {
    /// The operands of the node, in order (none for constants and inputs).
    pub fn operands(&self) -> impl Iterator<Item = ExprId> + use<> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Input(_) => (None, None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                (Some(a), Some(b))
            }
            Node::Neg(a) | Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }
}

/// Hash key of a node: constants by their bits.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Const(u64),
    Input(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Sqrt(u32),
    Sin(u32),
    Cos(u32),
}

impl Key {
    fn of(node: &Node) -> Key {
        match *node {
            Node::Const(v) => Key::Const(v.to_bits()),
            Node::Input(i) => Key::Input(i),
            Node::Add(a, b) => Key::Add(a.0, b.0),
            Node::Sub(a, b) => Key::Sub(a.0, b.0),
            Node::Mul(a, b) => Key::Mul(a.0, b.0),
            Node::Div(a, b) => Key::Div(a.0, b.0),
            Node::Neg(a) => Key::Neg(a.0),
            Node::Sqrt(a) => Key::Sqrt(a.0),
            Node::Sin(a) => Key::Sin(a.0),
            Node::Cos(a) => Key::Cos(a.0),
        }
    }
}

/// How a sum holds its constant `c` and its other part `x`.
#[derive(Clone, Copy)]
enum ConstForm {
    /// `c + x`.
    Plus,
    /// `c - x`.
    Minus,
    /// `x - c`.
    Less,
}

/// The coefficient of a square term in the Pythagorean rules.
#[derive(Clone, Copy)]
enum Coef {
    Const(f64),
    Sym(ExprId),
}

impl Coef {
    fn same(self, other: Coef) -> bool {
        match (self, other) {
            (Coef::Const(a), Coef::Const(b)) => a.to_bits() == b.to_bits(),
            (Coef::Sym(a), Coef::Sym(b)) => a == b,
            _ => false,
        }
    }
}

/// `coef * trig(arg)^2`, where `trig` is `sin` if `is_sin`.
#[derive(Clone, Copy)]
struct SquareTerm {
    coef: Coef,
    arg: ExprId,
    trig: ExprId,
    is_sin: bool,
}

/// A hash-consed expression DAG in an arena. See the [module documentation](self) for the
/// simplifications and canonical forms its constructors apply.
#[derive(Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    table: FxHashMap<Key, ExprId>,
    inputs: Vec<String>,
    input_lookup: HashMap<String, ExprId>,
    names: FxHashMap<ExprId, String>,
    /// Provenance of constants, by the bits of their absolute value ([`provenance`]).
    labels: FxHashMap<u64, Label>,
    /// Names the emitter writes for constants, by the bits of their absolute value, and
    /// whether the named constant is negative ([`Graph::use_constant_names`]).
    const_names: FxHashMap<u64, (String, bool)>,
    /// Parameters the generator derives from the spec's (the regrouped inertial parameters),
    /// by name ([`Graph::define_parameter`]).
    derived: std::collections::BTreeMap<String, Derived>,
    /// The spec parameters' own values (absolute), by name (`Graph::label_link`).
    parameter_values: std::collections::BTreeMap<String, f64>,
    /// Where each constant was first created without a label, by the bits of its absolute
    /// value: filled only when `VJOINT_TRACE_CONSTANTS` is set ([`provenance::trace_enabled`]),
    /// reported by [`Graph::constant_names`] for the reachable ones that stay bare.
    origins: FxHashMap<u64, String>,
}

impl std::fmt::Debug for Graph {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Graph")
            .field("nodes", &self.nodes.len())
            .field("inputs", &self.inputs)
            .finish()
    }
}

/// Mask of the 52 explicit mantissa bits of an `f64`.
const MANTISSA: u64 = (1 << 52) - 1;

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes in the arena (reachable or not).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// The value of `e` if it is a constant.
    pub fn as_const(&self, e: ExprId) -> Option<f64> {
        match self.nodes[e.index()] {
            Node::Const(v) => Some(v),
            _ => None,
        }
    }

    /// Whether `e` is the constant `0`.
    pub fn is_zero(&self, e: ExprId) -> bool {
        self.as_const(e) == Some(0.0)
    }

    /// Whether `e` is the constant `1`.
    pub fn is_one(&self, e: ExprId) -> bool {
        self.as_const(e) == Some(1.0)
    }

    /// The names of the inputs, indexed by input number (creation order).
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }

    /// The input number of the input called `name`, if it exists.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        let e = self.input_lookup.get(name)?;
        match self.nodes[e.index()] {
            Node::Input(i) => Some(i as usize),
            _ => None,
        }
    }

    /// The name hint of `e` set by [`Graph::set_name`], if any.
    pub fn name(&self, e: ExprId) -> Option<&str> {
        self.names.get(&e).map(String::as_str)
    }

    /// Attach a name hint to `e`: the emitter binds it with `let <name> = ...;` (used for `s1`,
    /// `c1`, `s23`, ...). The latest hint wins. Hints on constants and inputs are ignored (those
    /// are always written inline). If two nodes of one emitted function carry the same hint,
    /// the later one gets a numeric suffix.
    ///
    /// # Panics
    /// If `name` is not a plain Rust identifier (`[A-Za-z_][A-Za-z0-9_]*`, not `_`).
    pub fn set_name(&mut self, e: ExprId, name: &str) {
        assert!(
            is_identifier(name),
            "name hint {name:?} is not a Rust identifier"
        );
        if matches!(self.nodes[e.index()], Node::Const(_) | Node::Input(_)) {
            return;
        }
        self.names.insert(e, name.to_owned());
    }

    fn lookup(&self, node: Node) -> Option<ExprId> {
        self.table.get(&Key::of(&node)).copied()
    }

    fn intern(&mut self, node: Node) -> ExprId {
        let key = Key::of(&node);
        if let Some(&e) = self.table.get(&key) {
            return e;
        }
        let id = u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes");
        let e = ExprId(id);
        self.nodes.push(node);
        self.table.insert(key, e);
        e
    }

    /// The constant `v`. `-0.0` is normalised to `0.0`; constants with equal bits are one node.
    pub fn constant(&mut self, v: f64) -> ExprId {
        let v = if v == 0.0 { 0.0 } else { v };
        if provenance::trace_enabled() {
            self.trace_origin(v);
        }
        self.intern(Node::Const(v))
    }

    /// The constant `0`.
    pub fn zero(&mut self) -> ExprId {
        self.constant(0.0)
    }

    /// The constant `1`.
    pub fn one(&mut self) -> ExprId {
        self.constant(1.0)
    }

    /// The named input leaf `name`. The name is a Rust expression that the emitter writes
    /// verbatim (e.g. `"q[0]"`, `"qd[3]"`, `"self.m"`): it must parse as a primary expression
    /// (path, index, field access, call), since it is never parenthesised. The same name gives
    /// the same id; inputs are numbered in creation order (see [`Graph::eval`]).
    pub fn input(&mut self, name: &str) -> ExprId {
        if let Some(&e) = self.input_lookup.get(name) {
            return e;
        }
        let index = u32::try_from(self.inputs.len()).expect("too many inputs");
        let e = self.intern(Node::Input(index));
        self.inputs.push(name.to_owned());
        self.input_lookup.insert(name.to_owned(), e);
        e
    }

    /// If `e` is a negation or a negative constant, its absolute value.
    fn neg_part(&mut self, e: ExprId) -> Option<ExprId> {
        match self.nodes[e.index()] {
            Node::Neg(x) => Some(x),
            Node::Const(c) if c < 0.0 => Some(self.constant(-c)),
            _ => None,
        }
    }

    /// `e = c * x` with constant `c` (`c = 1` when `e` has no constant factor).
    fn coef(&self, e: ExprId) -> (f64, ExprId) {
        if let Node::Mul(a, x) = self.nodes[e.index()]
            && let Some(c) = self.as_const(a)
        {
            return (c, x);
        }
        (1.0, e)
    }

    /// `e` as a constant and a non-constant part.
    fn const_part(&self, e: ExprId) -> Option<(ConstForm, f64, ExprId)> {
        match self.nodes[e.index()] {
            Node::Add(p, x) => Some((ConstForm::Plus, self.as_const(p)?, x)),
            Node::Sub(p, q) => match (self.as_const(p), self.as_const(q)) {
                (Some(c), _) => Some((ConstForm::Minus, c, q)),
                (_, Some(c)) => Some((ConstForm::Less, c, p)),
                _ => None,
            },
            _ => None,
        }
    }

    /// Canonical order of commutative operands: constants first, then by id.
    fn ordered(&self, a: ExprId, b: ExprId) -> (ExprId, ExprId) {
        let ka = (self.as_const(a).is_none(), a);
        let kb = (self.as_const(b).is_none(), b);
        if ka <= kb { (a, b) } else { (b, a) }
    }

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.fold(x, y, x + y, Label::add);
        }
        if self.is_zero(a) {
            return b;
        }
        if self.is_zero(b) {
            return a;
        }
        match (self.neg_part(a), self.neg_part(b)) {
            (Some(x), Some(y)) => {
                let s = self.add(x, y);
                return self.neg(s);
            }
            (Some(x), None) => return self.sub(b, x),
            (None, Some(y)) => return self.sub(a, y),
            (None, None) => {}
        }
        if a == b {
            let two = self.constant(2.0);
            return self.mul(two, a);
        }
        let (ca, xa) = self.coef(a);
        let (cb, xb) = self.coef(b);
        if xa == xb {
            let c = self.fold(ca, cb, ca + cb, Label::add);
            return self.mul(c, xa);
        }
        if let Node::Sub(p, q) = self.nodes[b.index()]
            && q == a
        {
            return p;
        }
        if let Node::Sub(p, q) = self.nodes[a.index()]
            && q == b
        {
            return p;
        }
        if let Some(r) = self.pythagoras_sum(a, b) {
            return r;
        }
        let (a, b) = self.ordered(a, b);
        if let Some(c) = self.as_const(a)
            && let Some((form, c2, x)) = self.const_part(b)
        {
            return match form {
                // c + (c2 + x)
                ConstForm::Plus => {
                    let k = self.fold(c, c2, c + c2, Label::add);
                    self.add(k, x)
                }
                // c + (c2 - x)
                ConstForm::Minus => {
                    let k = self.fold(c, c2, c + c2, Label::add);
                    self.sub(k, x)
                }
                // c + (x - c2)
                ConstForm::Less => {
                    let k = self.fold(c, c2, c - c2, Label::sub);
                    self.add(k, x)
                }
            };
        }
        self.intern(Node::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.fold(x, y, x - y, Label::sub);
        }
        if self.is_zero(b) {
            return a;
        }
        if a == b {
            return self.zero();
        }
        if self.is_zero(a) {
            return self.neg(b);
        }
        if let Some(y) = self.neg_part(b) {
            return self.add(a, y);
        }
        if let Some(x) = self.neg_part(a) {
            let s = self.add(x, b);
            return self.neg(s);
        }
        let (ca, xa) = self.coef(a);
        let (cb, xb) = self.coef(b);
        if xa == xb {
            let c = self.fold(ca, cb, ca - cb, Label::sub);
            return self.mul(c, xa);
        }
        match self.nodes[a.index()] {
            Node::Add(p, q) if q == b => return p,
            Node::Add(p, q) if p == b => return q,
            Node::Sub(p, q) if p == b => return self.neg(q),
            _ => {}
        }
        match self.nodes[b.index()] {
            Node::Sub(p, q) if p == a => return q,
            Node::Add(p, q) if p == a => return self.neg(q),
            Node::Add(p, q) if q == a => return self.neg(p),
            _ => {}
        }
        if let Some(r) = self.pythagoras_difference(a, b) {
            return r;
        }
        if let Some(c) = self.as_const(a)
            && let Some((form, c2, x)) = self.const_part(b)
        {
            return match form {
                // c - (c2 + x)
                ConstForm::Plus => {
                    let k = self.fold(c, c2, c - c2, Label::sub);
                    self.sub(k, x)
                }
                // c - (c2 - x)
                ConstForm::Minus => {
                    let k = self.fold(c, c2, c - c2, Label::sub);
                    self.add(k, x)
                }
                // c - (x - c2)
                ConstForm::Less => {
                    let k = self.fold(c, c2, c + c2, Label::add);
                    self.sub(k, x)
                }
            };
        }
        if let Some(c) = self.as_const(b)
            && let Some((form, c2, x)) = self.const_part(a)
        {
            return match form {
                // (c2 + x) - c
                ConstForm::Plus => {
                    let k = self.fold(c2, c, c2 - c, Label::sub);
                    self.add(k, x)
                }
                // (c2 - x) - c
                ConstForm::Minus => {
                    let k = self.fold(c2, c, c2 - c, Label::sub);
                    self.sub(k, x)
                }
                // (x - c2) - c
                ConstForm::Less => {
                    let k = self.fold(c2, c, c2 + c, Label::add);
                    self.sub(x, k)
                }
            };
        }
        self.intern(Node::Sub(a, b))
    }

    /// `a * b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.fold(x, y, x * y, Label::mul);
        }
        if self.is_zero(a) || self.is_zero(b) {
            return self.zero();
        }
        if self.is_one(a) {
            return b;
        }
        if self.is_one(b) {
            return a;
        }
        match (self.neg_part(a), self.neg_part(b)) {
            (Some(x), Some(y)) => return self.mul(x, y),
            (Some(x), None) => {
                let m = self.mul(x, b);
                return self.neg(m);
            }
            (None, Some(y)) => {
                let m = self.mul(a, y);
                return self.neg(m);
            }
            (None, None) => {}
        }
        let (a, b) = self.ordered(a, b);
        if let Some(c) = self.as_const(a) {
            if let Node::Mul(p, q) = self.nodes[b.index()]
                && let Some(c2) = self.as_const(p)
            {
                let k = self.fold(c, c2, c * c2, Label::mul);
                return self.mul(k, q);
            }
            return self.intern(Node::Mul(a, b));
        }
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.fold(x, y, x / y, Label::div);
        }
        if self.is_zero(a) {
            return self.zero();
        }
        if self.is_one(b) {
            return a;
        }
        match (self.neg_part(a), self.neg_part(b)) {
            (Some(x), Some(y)) => return self.div(x, y),
            (Some(x), None) => {
                let d = self.div(x, b);
                return self.neg(d);
            }
            (None, Some(y)) => {
                let d = self.div(a, y);
                return self.neg(d);
            }
            (None, None) => {}
        }
        if let Some(c) = self.as_const(b) {
            let r = 1.0 / c;
            if c.is_normal() && r.is_normal() && c.to_bits() & MANTISSA == 0 {
                let k = self.constant(r);
                return self.mul(k, a);
            }
        }
        self.intern(Node::Div(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        match self.nodes[a.index()] {
            Node::Const(c) => self.constant(-c),
            Node::Neg(x) => x,
            Node::Sub(p, q) => self.sub(q, p),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `sqrt(a)`.
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        if let Some(c) = self.as_const(a) {
            return self.constant(libm::sqrt(c));
        }
        self.intern(Node::Sqrt(a))
    }

    /// If `a = p - q` and `f(q - p)` already exists, that node.
    fn flipped_trig(&self, a: ExprId, f: fn(ExprId) -> Node) -> Option<ExprId> {
        if let Node::Sub(p, q) = self.nodes[a.index()] {
            let flipped = self.lookup(Node::Sub(q, p))?;
            return self.lookup(f(flipped));
        }
        None
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        match self.nodes[a.index()] {
            Node::Const(c) => return self.constant(libm::sin(c)),
            Node::Neg(x) => {
                let s = self.sin(x);
                return self.neg(s);
            }
            _ => {}
        }
        if let Some(s) = self.flipped_trig(a, Node::Sin) {
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        match self.nodes[a.index()] {
            Node::Const(c) => return self.constant(libm::cos(c)),
            Node::Neg(x) => return self.cos(x),
            _ => {}
        }
        if let Some(c) = self.flipped_trig(a, Node::Cos) {
            return c;
        }
        self.intern(Node::Cos(a))
    }

    /// The sum of `terms`, added left to right (`0` for no term).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        let mut acc = self.zero();
        for &t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// `sum_i a[i] * b[i]`, accumulated left to right.
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn dot(&mut self, a: &[ExprId], b: &[ExprId]) -> ExprId {
        assert_eq!(a.len(), b.len(), "dot of slices of different lengths");
        let mut acc = self.zero();
        for (&x, &y) in a.iter().zip(b) {
            let p = self.mul(x, y);
            acc = self.add(acc, p);
        }
        acc
    }

    // ---- Pythagorean identity -----------------------------------------------------------------

    /// `(arg, is_sin)` if `e` is `sin(arg)` or `cos(arg)`.
    fn trig(&self, e: ExprId) -> Option<(ExprId, bool)> {
        match self.nodes[e.index()] {
            Node::Sin(x) => Some((x, true)),
            Node::Cos(x) => Some((x, false)),
            _ => None,
        }
    }

    /// `Some(trig node)` if `e` is `s * s` with `s` a sin or cos.
    fn trig_square(&self, e: ExprId) -> Option<ExprId> {
        match self.nodes[e.index()] {
            Node::Mul(p, q) if p == q && self.trig(p).is_some() => Some(p),
            _ => None,
        }
    }

    fn coef_of(&self, k: ExprId) -> Coef {
        match self.as_const(k) {
            Some(c) => Coef::Const(c),
            None => Coef::Sym(k),
        }
    }

    /// Recognise `s * s`, `k * (s * s)` and `(k * s) * s` (operands in either order).
    fn square_term(&self, t: ExprId) -> Option<SquareTerm> {
        let term = |trig: ExprId, coef: Coef| {
            let (arg, is_sin) = self.trig(trig).expect("trig node");
            SquareTerm {
                coef,
                arg,
                trig,
                is_sin,
            }
        };
        if let Some(s) = self.trig_square(t) {
            return Some(term(s, Coef::Const(1.0)));
        }
        let Node::Mul(p, q) = self.nodes[t.index()] else {
            return None;
        };
        for (k, m) in [(p, q), (q, p)] {
            if let Some(s) = self.trig_square(m) {
                return Some(term(s, self.coef_of(k)));
            }
        }
        for (x, s) in [(p, q), (q, p)] {
            if self.trig(s).is_some()
                && let Node::Mul(k1, k2) = self.nodes[x.index()]
            {
                if k2 == s {
                    return Some(term(s, self.coef_of(k1)));
                }
                if k1 == s {
                    return Some(term(s, self.coef_of(k2)));
                }
            }
        }
        None
    }

    /// `a + b` by the Pythagorean identity, if `a` and `b` are matching square terms.
    fn pythagoras_pair(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
        let ta = self.square_term(a)?;
        let tb = self.square_term(b)?;
        if ta.arg != tb.arg || ta.is_sin == tb.is_sin {
            return None;
        }
        let (ts, tc) = if ta.is_sin { (ta, tb) } else { (tb, ta) };
        if ts.coef.same(tc.coef) {
            return Some(match ts.coef {
                Coef::Const(k) => self.constant(k),
                Coef::Sym(k) => k,
            });
        }
        if let (Coef::Const(ks), Coef::Const(kc)) = (ts.coef, tc.coef) {
            // ks s^2 + kc c^2 = kc + (ks - kc) s^2
            let s2 = self.mul(ts.trig, ts.trig);
            let d = self.fold(ks, kc, ks - kc, Label::sub);
            let t = self.mul(d, s2);
            let k = self.constant(kc);
            return Some(self.add(k, t));
        }
        None
    }

    /// `a + b` by the Pythagorean identity, looking one level into `a` and `b`.
    fn pythagoras_sum(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
        if let Some(r) = self.pythagoras_pair(a, b) {
            return Some(r);
        }
        for (sum, t) in [(a, b), (b, a)] {
            if self.square_term(t).is_none() {
                continue;
            }
            match self.nodes[sum.index()] {
                Node::Add(p, q) => {
                    if let Some(r) = self.pythagoras_pair(p, t) {
                        return Some(self.add(q, r));
                    }
                    if let Some(r) = self.pythagoras_pair(q, t) {
                        return Some(self.add(p, r));
                    }
                }
                Node::Sub(p, q) => {
                    if let Some(r) = self.pythagoras_pair(p, t) {
                        return Some(self.sub(r, q));
                    }
                }
                _ => {}
            }
        }
        None
    }

    /// `k - k s^2 = k c^2` (and with sin and cos swapped) when the other trig node exists.
    fn pythagoras_difference(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
        let tb = self.square_term(b)?;
        let matches = match (tb.coef, self.as_const(a)) {
            (Coef::Const(k), Some(c)) => k.to_bits() == c.to_bits(),
            (Coef::Sym(k), None) => k == a,
            _ => false,
        };
        if !matches {
            return None;
        }
        let other = if tb.is_sin {
            self.lookup(Node::Cos(tb.arg))?
        } else {
            self.lookup(Node::Sin(tb.arg))?
        };
        let sq = self.mul(other, other);
        Some(self.mul(a, sq))
    }
}

/// Whether `s` can be bound with `let s = ...;`: a plain (non-raw) Rust identifier other than
/// `_` and no strict or reserved keyword, by the project's one rule
/// ([`vjoint_model::ident::is_identifier`], [`vjoint_model::ident::keyword_kind`]).
fn is_identifier(s: &str) -> bool {
    use vjoint_model::ident::{KeywordKind, is_identifier, keyword_kind};
    is_identifier(s) && keyword_kind(s).is_none_or(|(kind, _)| kind == KeywordKind::Weak)
}

/// `(sin(angle), cos(angle))` for a constant angle, exact at right angles.
///
/// If `angle` is within `1e-12` (absolute) of a multiple `k pi/2`, the exact values `0` and `±1`
/// of that multiple are returned (so `alpha = -pi/2` in a DH table gives `(-1, 0)`, not
/// `(-1, 6.1e-17)`); otherwise the `libm` values of `angle` itself. Use it when building the
/// constant DH rotations, so that right angles become signed permutations with no arithmetic.
pub fn sin_cos_of_const_angle(angle: f64) -> (f64, f64) {
    let quarter = std::f64::consts::FRAC_PI_2;
    let k = (angle / quarter).round();
    if angle.is_finite() && (angle - k * quarter).abs() <= 1e-12 {
        // rem_euclid of an integral f64 is exact.
        return match k.rem_euclid(4.0) as u8 {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        };
    }
    (libm::sin(angle), libm::cos(angle))
}

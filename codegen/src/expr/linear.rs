//! The linear pass: sums that cancel across shared nodes.
//!
//! The constructors of [`Graph`] simplify locally, so they cannot see that
//! `t2 + (t12 - c)` with `t12 = c - t2` is zero: `t12` is a shared node, and the cancellation is
//! one level further down than any local rule looks. [`Graph::cancel_sums`] rebuilds a set of
//! outputs with every sum in a *linear normal form*:
//!
//! * a sum is flattened into a linear combination `c0 + sum_i c_i x_i` with constant
//!   coefficients over *atoms* `x_i` (nodes that are not sums, differences, negations or
//!   constant multiples of a sum), looking through every sum below it, shared or not;
//! * like terms are collected and constants merged (so `x - x` and `c - c` vanish, also when
//!   they meet only through shared sums). A coefficient or constant that cancels to rounding
//!   noise (within `16 eps` of the largest contribution, the spec's constants having reached
//!   it by different floating-point routes) is zero;
//! * `k1 s^2 + k2 c^2` over one angle is `k2 + (k1 - k2) s^2` (Pythagoras on the flattened sum);
//! * the shared sums already built below it are used again where the combination contains one
//!   of them exactly (times a constant), largest first, so flattening never duplicates the work
//!   of a shared sum it does not cancel into;
//! * terms with the same coefficient magnitude `k != 1` share one multiplication:
//!   `k a - k b = k (a - b)`.
//!
//! Products, quotients and the functions are rebuilt through the ordinary constructors (their
//! constant factors fold there). The pass is exact in real arithmetic; in floating point it
//! changes the order of additions, which the equivalence tests bound (relative `1e-10`).

use std::collections::BTreeMap;
use std::rc::Rc;

use super::hash::FxHashMap;
use super::provenance::is_round;
use super::{ExprId, Graph, Label, Node};

/// A coefficient, the largest magnitude that contributed to it (for the cancellation test),
/// and how its label (the spec quantities it folds, [`super::provenance`]) is made from the
/// labels of the constants it came from: the constants the passes merge keep their provenance.
#[derive(Clone, Debug)]
struct Coef {
    value: f64,
    scale: f64,
    recipe: Option<Rc<Recipe>>,
}

/// Most label operations a [`Recipe`] holds (beyond it the label is unknown): a bound on the
/// label arithmetic a coefficient can cost when its constant is made.
const MAX_RECIPE: u32 = 128;

/// How a coefficient's label is made: built in constant time per operation of the passes,
/// turned into a label ([`Recipe::label`], the same operations on the labels) only when a
/// constant is created for a value that has none yet ([`Graph::labelled_constant`]).
#[derive(Debug)]
enum Recipe {
    /// A round number (its own label, made only when asked for).
    Number(f64),
    /// A graph constant that has a label (looked up when asked for: the first label of a
    /// value is never replaced).
    Constant(f64),
    /// `(size, a, b)`: `a + b`.
    Sum(u32, Rc<Recipe>, Rc<Recipe>),
    /// `(size, a, b)`: `a * b`.
    Product(u32, Rc<Recipe>, Rc<Recipe>),
    /// `(size, a)`: `-a`.
    Negated(u32, Rc<Recipe>),
    /// `(size, a, b)`: `a / b` (a label only where `b`'s is a number, [`Label::div`]).
    Quotient(u32, Rc<Recipe>, Rc<Recipe>),
}

impl Recipe {
    fn size(&self) -> u32 {
        match self {
            Recipe::Number(_) | Recipe::Constant(_) => 1,
            Recipe::Sum(n, ..)
            | Recipe::Product(n, ..)
            | Recipe::Quotient(n, ..)
            | Recipe::Negated(n, _) => *n,
        }
    }

    /// The label, if every operation keeps one.
    fn label(&self, g: &Graph) -> Option<Label> {
        match self {
            Recipe::Number(v) => Some(Label::number(*v)),
            Recipe::Constant(v) => g.label_of_value(*v),
            Recipe::Sum(_, a, b) => a.label(g)?.add(&b.label(g)?),
            Recipe::Product(_, a, b) => a.label(g)?.mul(&b.label(g)?),
            Recipe::Quotient(_, a, b) => a.label(g)?.div(&b.label(g)?),
            Recipe::Negated(_, a) => Some(a.label(g)?.scale(-1.0)),
        }
    }

    /// The constants without a label the recipe reads (for `VJOINT_TRACE_CONSTANTS`).
    fn unlabelled(&self, g: &Graph, out: &mut Vec<f64>) {
        match self {
            Recipe::Number(_) => {}
            Recipe::Constant(v) => {
                if !g.has_label(*v) {
                    out.push(*v);
                }
            }
            Recipe::Sum(_, a, b) | Recipe::Product(_, a, b) | Recipe::Quotient(_, a, b) => {
                a.unlabelled(g, out);
                b.unlabelled(g, out);
            }
            Recipe::Negated(_, a) => a.unlabelled(g, out),
        }
    }

    /// Which operation of the recipe loses the label (for `VJOINT_TRACE_CONSTANTS`).
    fn failure(&self, g: &Graph) -> Option<String> {
        let (a, b, op) = match self {
            Recipe::Number(_) | Recipe::Constant(_) => return None,
            Recipe::Negated(_, a) => return a.failure(g),
            Recipe::Sum(_, a, b) => (a, b, "+"),
            Recipe::Product(_, a, b) => (a, b, "*"),
            Recipe::Quotient(_, a, b) => (a, b, "/"),
        };
        if let Some(f) = a.failure(g).or_else(|| b.failure(g)) {
            return Some(f);
        }
        let (la, lb) = (a.label(g)?, b.label(g)?);
        if self.label(g).is_some() {
            return None;
        }
        Some(format!("({}) {op} ({}) dropped", la.render(), lb.render()))
    }

    fn negated(a: &Option<Rc<Recipe>>) -> Option<Rc<Recipe>> {
        let a = a.as_ref()?;
        (a.size() < MAX_RECIPE).then(|| Rc::new(Recipe::Negated(a.size() + 1, a.clone())))
    }

    /// `a + b` (`sum`) or `a * b`, while small.
    fn combine(a: &Option<Rc<Recipe>>, b: &Option<Rc<Recipe>>, sum: bool) -> Option<Rc<Recipe>> {
        let (a, b) = a.as_ref().zip(b.as_ref())?;
        let n = a.size() + b.size() + 1;
        (n <= MAX_RECIPE).then(|| {
            Rc::new(if sum {
                Recipe::Sum(n, a.clone(), b.clone())
            } else {
                Recipe::Product(n, a.clone(), b.clone())
            })
        })
    }
}

impl Coef {
    /// `a / b`, its recipe the quotient's (while small).
    fn quotient(a: &Coef, b: &Coef) -> Coef {
        let value = a.value / b.value;
        let recipe = if b.value == 1.0 {
            a.recipe.clone()
        } else if b.value == -1.0 {
            Recipe::negated(&a.recipe)
        } else {
            a.recipe.as_ref().zip(b.recipe.as_ref()).and_then(|(x, y)| {
                let n = x.size() + y.size() + 1;
                (n <= MAX_RECIPE).then(|| Rc::new(Recipe::Quotient(n, x.clone(), y.clone())))
            })
        };
        Coef {
            value,
            scale: value.abs(),
            recipe,
        }
    }

    /// The number `value` (labelled if round).
    fn number(value: f64) -> Coef {
        Coef {
            value,
            scale: value.abs(),
            recipe: is_round(value).then(|| Rc::new(Recipe::Number(value))),
        }
    }

    /// The graph's constant `value`, with its label.
    fn of(value: f64) -> Coef {
        Coef {
            value,
            scale: value.abs(),
            recipe: Some(Rc::new(if is_round(value) {
                Recipe::Number(value)
            } else {
                Recipe::Constant(value)
            })),
        }
    }

    fn plus(&self, other: &Coef) -> Coef {
        let recipe = if other.value == 0.0 {
            self.recipe.clone()
        } else if self.value == 0.0 {
            other.recipe.clone()
        } else {
            Recipe::combine(&self.recipe, &other.recipe, true)
        };
        Coef {
            value: self.value + other.value,
            scale: self.scale.max(other.scale),
            recipe,
        }
    }

    fn times(&self, k: &Coef) -> Coef {
        let recipe = if k.value == 1.0 {
            self.recipe.clone()
        } else if k.value == -1.0 {
            Recipe::negated(&self.recipe)
        } else {
            Recipe::combine(&self.recipe, &k.recipe, false)
        };
        Coef {
            value: self.value * k.value,
            scale: self.scale * k.value.abs(),
            recipe,
        }
    }

    /// Zero, or rounding noise of a cancellation.
    fn vanishes(&self) -> bool {
        self.value.abs() <= 16.0 * f64::EPSILON * self.scale
    }
}

/// `constant + sum terms[x] * x`.
#[derive(Clone, Debug)]
struct Form {
    constant: Coef,
    terms: BTreeMap<ExprId, Coef>,
}

impl Form {
    fn constant(c: Coef) -> Form {
        Form {
            constant: c,
            terms: BTreeMap::new(),
        }
    }

    fn atom(x: ExprId, k: Coef) -> Form {
        let mut terms = BTreeMap::new();
        terms.insert(x, k);
        Form {
            constant: Coef::number(0.0),
            terms,
        }
    }

    /// `self + k * other`.
    fn add_scaled(&mut self, other: &Form, k: &Coef) {
        self.constant = self.constant.plus(&other.constant.times(k));
        for (&x, c) in &other.terms {
            let c = c.times(k);
            match self.terms.get_mut(&x) {
                Some(e) => *e = e.plus(&c),
                None => {
                    self.terms.insert(x, c);
                }
            }
        }
    }

    /// Drop the coefficients (and the constant) that cancelled.
    fn clean(&mut self) {
        self.terms.retain(|_, c| !c.vanishes());
        if self.constant.vanishes() {
            self.constant = Coef::number(0.0);
        }
    }
}

/// Terms of one coefficient magnitude: magnitude, open to more members, (atom, negative), the
/// recipe of the magnitude's label.
type Group = (f64, bool, Vec<(ExprId, bool)>, Option<Rc<Recipe>>);

/// State of one run of the pass.
struct Pass {
    /// Linear form of a (rebuilt) node, memoised.
    forms: FxHashMap<ExprId, Form>,
    /// The sums built so far by their form up to sign (see [`form_key`]).
    built: FxHashMap<FormKey, (ExprId, bool)>,
    /// The same by their terms alone (the constant left out): node, sign, constant.
    by_terms: FxHashMap<Vec<(u32, u64)>, (ExprId, bool, Coef)>,
}

/// A form's exact terms and constant, signed so that the first term is positive.
type FormKey = (Vec<(u32, u64)>, u64);

/// The key of `f` and whether it was negated to make it.
fn form_key(f: &Form) -> Option<(FormKey, bool)> {
    let (_, first) = f.terms.iter().next()?;
    let flip = first.value < 0.0;
    let sign = if flip { -1.0 } else { 1.0 };
    let terms = f
        .terms
        .iter()
        .map(|(x, c)| (x.0, (sign * c.value).to_bits()))
        .collect();
    let k = sign * f.constant.value;
    let k = if k == 0.0 { 0.0 } else { k };
    Some(((terms, k.to_bits()), flip))
}

impl Graph {
    /// Rebuild `outputs` with every sum in linear normal form (see the [`expr`](super)
    /// module documentation): cancellations across shared sums removed, like terms and
    /// constants collected, common constant factors pulled out. Returns the new output ids, in order; names set with
    /// [`Graph::set_name`] carry over to the rebuilt nodes. The graph is append-only: the old
    /// nodes stay (unreachable from the new outputs unless shared).
    pub fn cancel_sums(&mut self, outputs: &[ExprId]) -> Vec<ExprId> {
        let mut pass = Pass {
            forms: FxHashMap::default(),
            built: FxHashMap::default(),
            by_terms: FxHashMap::default(),
        };
        self.rebuild(outputs, true, |g, old, map| {
            let (a, b, k) = match g.nodes[old.index()] {
                Node::Sub(a, b) => (a, b, -1.0),
                Node::Add(a, b) => (a, b, 1.0),
                _ => unreachable!("rebuild passes sums only"),
            };
            let (a, b) = (map[a.index()], map[b.index()]);
            let mut f = g.form(&mut pass, a);
            let fb = g.form(&mut pass, b);
            f.add_scaled(&fb, &Coef::number(k));
            f.clean();
            g.build(&mut pass, f, &[a, b])
        })
    }

    /// The one rebuild walk of the passes here: every node reachable from `outputs`, operands
    /// first (index order), rebuilt through the constructors on its rebuilt operands (products
    /// and quotients `oriented` if asked, see [`Graph::oriented`]), each sum (`Add`, `Sub`) by
    /// `sum(graph, old node, old -> new map so far)`. Names set with [`Graph::set_name`] carry
    /// over to the rebuilt nodes. Returns the new output ids, in order.
    fn rebuild(
        &mut self,
        outputs: &[ExprId],
        oriented: bool,
        mut sum: impl FnMut(&mut Graph, ExprId, &[ExprId]) -> ExprId,
    ) -> Vec<ExprId> {
        let seen = self.reachable(outputs);
        let mut map: Vec<ExprId> = (0..seen.len() as u32).map(ExprId).collect();
        for (i, _) in seen.iter().enumerate().filter(|(_, s)| **s) {
            let old = ExprId(i as u32);
            let m = |e: ExprId| map[e.index()];
            let new = match self.nodes[i] {
                Node::Const(_) | Node::Input(_) => old,
                Node::Mul(a, b) if oriented => self.oriented(m(a), m(b), Graph::mul),
                Node::Div(a, b) if oriented => self.oriented(m(a), m(b), Graph::div),
                Node::Mul(a, b) => self.mul(m(a), m(b)),
                Node::Div(a, b) => self.div(m(a), m(b)),
                Node::Sqrt(a) => self.sqrt(m(a)),
                Node::Sin(a) => self.sin(m(a)),
                Node::Cos(a) => self.cos(m(a)),
                Node::Neg(a) => self.neg(m(a)),
                Node::Add(..) | Node::Sub(..) => sum(self, old, &map),
            };
            if let Some(name) = self.names.get(&old).cloned()
                && !self.names.contains_key(&new)
                && !matches!(self.nodes[new.index()], Node::Const(_) | Node::Input(_))
            {
                self.names.insert(new, name);
            }
            map[i] = new;
        }
        outputs.iter().map(|o| map[o.index()]).collect()
    }

    /// How often each node is used by the nodes reachable from `outputs` (an output counts
    /// twice: it is never written inline).
    fn use_counts(&self, outputs: &[ExprId]) -> Vec<u32> {
        let seen = self.reachable(outputs);
        let mut uses = vec![0u32; seen.len()];
        for &o in outputs {
            uses[o.index()] += 2;
        }
        for (i, _) in seen.iter().enumerate().filter(|(_, s)| **s) {
            for op in self.nodes[i].operands() {
                uses[op.index()] += 1;
            }
        }
        uses
    }

    /// `e` or, if `e = p - q` and the older `q - p` exists, that one and `true` (negated).
    fn orient(&self, e: ExprId) -> (ExprId, bool) {
        if let Node::Sub(p, q) = self.nodes[e.index()]
            && let Some(f) = self.lookup(Node::Sub(q, p))
            && f < e
        {
            return (f, true);
        }
        (e, false)
    }

    /// `op(a, b)` with each difference operand in its older orientation (`c (b - a)` is
    /// `-(c (a - b))` where `a - b` exists), so the two orientations share one node.
    fn oriented(
        &mut self,
        a: ExprId,
        b: ExprId,
        op: fn(&mut Graph, ExprId, ExprId) -> ExprId,
    ) -> ExprId {
        let (a, na) = self.orient(a);
        let (b, nb) = self.orient(b);
        let r = op(self, a, b);
        if na != nb { self.neg(r) } else { r }
    }

    /// Whether `e` is a sum (its form looks through it).
    fn is_sum(&self, e: ExprId) -> bool {
        match self.nodes[e.index()] {
            Node::Add(..) | Node::Sub(..) | Node::Neg(_) => true,
            Node::Mul(c, x) => self.as_const(c).is_some() && self.is_sum(x),
            _ => false,
        }
    }

    /// The linear form of a rebuilt node.
    fn form(&self, pass: &mut Pass, e: ExprId) -> Form {
        if let Some(f) = pass.forms.get(&e) {
            return f.clone();
        }
        let f = match self.nodes[e.index()] {
            Node::Const(c) => Form::constant(Coef::of(c)),
            Node::Add(a, b) | Node::Sub(a, b) => {
                let k = if matches!(self.nodes[e.index()], Node::Add(..)) {
                    1.0
                } else {
                    -1.0
                };
                let mut f = self.form(pass, a);
                let fb = self.form(pass, b);
                f.add_scaled(&fb, &Coef::number(k));
                f.clean();
                f
            }
            Node::Neg(a) => {
                let mut f = Form::constant(Coef::number(0.0));
                let fa = self.form(pass, a);
                f.add_scaled(&fa, &Coef::number(-1.0));
                f
            }
            Node::Mul(c, x) if self.as_const(c).is_some() => {
                let k = Coef::of(self.as_const(c).unwrap_or(1.0));
                if self.is_sum(x) {
                    let mut f = Form::constant(Coef::number(0.0));
                    let fx = self.form(pass, x);
                    f.add_scaled(&fx, &k);
                    f
                } else {
                    Form::atom(x, k)
                }
            }
            _ => Form::atom(e, Coef::number(1.0)),
        };
        pass.forms.insert(e, f.clone());
        f
    }

    /// The sums below `roots` through sums only (the candidates for reuse), largest first.
    fn sums_below(&self, pass: &mut Pass, roots: &[ExprId]) -> Vec<(ExprId, Form)> {
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut found: Vec<ExprId> = Vec::new();
        let mut visited = std::collections::HashSet::new();
        while let Some(e) = stack.pop() {
            if !visited.insert(e) || !self.is_sum(e) {
                continue;
            }
            match self.nodes[e.index()] {
                Node::Add(a, b) | Node::Sub(a, b) => {
                    found.push(e);
                    stack.push(a);
                    stack.push(b);
                }
                Node::Neg(a) => stack.push(a),
                Node::Mul(_, x) => stack.push(x),
                _ => {}
            }
        }
        let mut out: Vec<(ExprId, Form)> = found
            .into_iter()
            .map(|s| (s, self.form(pass, s)))
            .filter(|(_, f)| !f.terms.is_empty())
            .collect();
        out.sort_by(|(a, fa), (b, fb)| fb.terms.len().cmp(&fa.terms.len()).then(b.cmp(a)));
        out
    }

    /// Build the node of a linear form, reusing the sums below `roots`.
    fn build(&mut self, pass: &mut Pass, f: Form, roots: &[ExprId]) -> ExprId {
        let key = form_key(&f);
        if let Some((key, flip)) = &key
            && let Some(&(e, e_flip)) = pass.built.get(key)
        {
            return if *flip == e_flip { e } else { self.neg(e) };
        }
        // The same terms with another constant: `c + S`, where that sum `S` is used anyway.
        if let Some(((terms, _), flip)) = &key
            && f.terms.len() >= 2
            && let Some((e, e_flip, k)) = pass.by_terms.get(terms).cloned()
        {
            let sign = if *flip { -1.0 } else { 1.0 };
            let e_sign = if e_flip { -1.0 } else { 1.0 };
            // f = c + sign * T, e = k + e_sign * T  =>  f = (c - sign e_sign k) + sign e_sign e
            let rel = sign * e_sign;
            let c = f.constant.plus(&k.times(&Coef::number(-rel)));
            let kc = self.labelled_constant(c.value, &c.recipe);
            let r = if rel > 0.0 {
                self.add(kc, e)
            } else {
                self.sub(kc, e)
            };
            if let Some((key, flip)) = key {
                pass.built.entry(key).or_insert((r, flip));
            }
            return r;
        }
        let e = self.build_new(pass, f.clone(), roots);
        if let Some((key, flip)) = key {
            if f.terms.len() >= 2 && self.is_sum(e) {
                pass.by_terms
                    .entry(key.0.clone())
                    .or_insert((e, flip, f.constant.clone()));
            }
            pass.built.entry(key).or_insert((e, flip));
        }
        e
    }

    fn build_new(&mut self, pass: &mut Pass, mut f: Form, roots: &[ExprId]) -> ExprId {
        // Reuse existing sums contained exactly (up to a constant factor) in the form.
        for (s, fs) in self.sums_below(pass, roots) {
            if f.terms.len() < fs.terms.len() {
                continue;
            }
            let mut iter = fs.terms.iter();
            let Some((&x0, c0)) = iter.next() else {
                continue;
            };
            let Some(d0) = f.terms.get(&x0) else {
                continue;
            };
            let k = Coef::quotient(d0, c0);
            let fits = fs.terms.iter().all(|(x, c)| {
                f.terms.get(x).is_some_and(|d| {
                    (d.value - k.value * c.value).abs() <= 4.0 * f64::EPSILON * d.value.abs()
                })
            });
            if !fits {
                continue;
            }
            let minus_k = Coef::number(-k.value);
            let constant_cancels =
                f.constant.plus(&fs.constant.times(&minus_k)).vanishes() && !fs.constant.vanishes();
            if fs.terms.len() < 2 && !constant_cancels {
                continue;
            }
            // Two constants in one sum (the reused one's and ours) unless they cancel.
            if !fs.constant.vanishes() && !constant_cancels && !f.constant.vanishes() {
                continue;
            }
            for x in fs.terms.keys() {
                f.terms.remove(x);
            }
            f.constant = f.constant.plus(&fs.constant.times(&minus_k));
            if f.constant.vanishes() {
                f.constant = Coef::number(0.0);
            }
            f.terms.insert(s, k);
        }
        self.pythagoras_form(&mut f);
        self.emit_form(&f)
    }

    /// `k1 s^2 + k2 c^2 = k2 + (k1 - k2) s^2` on the atoms of a form.
    fn pythagoras_form(&mut self, f: &mut Form) {
        let squares: Vec<(ExprId, ExprId, bool)> = f
            .terms
            .keys()
            .filter_map(|&x| {
                let s = self.trig_square(x)?;
                let (arg, is_sin) = self.trig(s)?;
                Some((x, arg, is_sin))
            })
            .collect();
        for &(xs, arg, is_sin) in &squares {
            if !is_sin {
                continue;
            }
            let Some(&(xc, _, _)) = squares.iter().find(|&&(_, a, sin)| a == arg && !sin) else {
                continue;
            };
            let (Some(ks), Some(kc)) = (f.terms.get(&xs).cloned(), f.terms.get(&xc).cloned())
            else {
                continue;
            };
            f.terms.remove(&xc);
            f.constant = f.constant.plus(&kc);
            let rest = ks.plus(&kc.times(&Coef::number(-1.0)));
            if rest.vanishes() {
                f.terms.remove(&xs);
            } else {
                f.terms.insert(xs, rest);
            }
            if f.constant.vanishes() {
                f.constant = Coef::number(0.0);
            }
        }
    }

    /// The graph node of a form: the constant first, then the terms in node order, terms of one
    /// coefficient magnitude `k != 1` summed first and multiplied once.
    fn emit_form(&mut self, f: &Form) -> ExprId {
        // Group by coefficient magnitude (bits), in order of first appearance.
        let mut groups: Vec<Group> = Vec::new();
        for (&x, c) in &f.terms {
            let mag = c.value.abs();
            let negative = c.value < 0.0;
            // An existing product `k x` is used as it is (grouping would add a multiplication).
            let existing = self
                .lookup(Node::Const(mag))
                .and_then(|k| self.lookup(Node::Mul(k, x)));
            // The label of the magnitude.
            let label = if negative {
                Recipe::negated(&c.recipe)
            } else {
                c.recipe.clone()
            };
            if mag != 1.0 && existing.is_some() {
                groups.push((mag, false, vec![(x, negative)], label));
                continue;
            }
            match groups
                .iter_mut()
                .find(|(m, open, _, _)| *open && m.to_bits() == mag.to_bits())
            {
                Some((_, _, v, _)) => v.push((x, negative)),
                None => groups.push((mag, true, vec![(x, negative)], label)),
            }
        }
        let signed = |label: &Option<Rc<Recipe>>, negative: bool| {
            if negative {
                Recipe::negated(label)
            } else {
                label.clone()
            }
        };
        let mut pieces: Vec<(ExprId, ExprId)> = Vec::new(); // (order key, node)
        for (mag, _, members, label) in groups {
            if mag == 1.0 || members.len() == 1 {
                for (x, negative) in members {
                    let k = self.labelled_constant(
                        if negative { -mag } else { mag },
                        &signed(&label, negative),
                    );
                    let t = self.mul(k, x);
                    pieces.push((x, t));
                }
            } else {
                // Sign convention: the group's sum starts positive if any member is.
                let flip = members.iter().all(|&(_, n)| n);
                let mut acc: Option<ExprId> = None;
                for &(x, negative) in &members {
                    let negative = negative != flip;
                    acc = Some(match acc {
                        None if negative => self.neg(x),
                        None => x,
                        Some(a) if negative => self.sub(a, x),
                        Some(a) => self.add(a, x),
                    });
                }
                let k =
                    self.labelled_constant(if flip { -mag } else { mag }, &signed(&label, flip));
                let sum = acc.unwrap_or(members[0].0);
                let t = self.mul(k, sum);
                pieces.push((members[0].0, t));
            }
        }
        pieces.sort_by_key(|&(key, _)| key);
        let mut acc = self.labelled_constant(f.constant.value, &f.constant.recipe);
        for (_, t) in pieces {
            acc = self.add(acc, t);
        }
        acc
    }
}

/// One term of a sum as the factoring sees it: `coef * factors[0] * factors[1] * ...`, and the
/// (rebuilt) node that computes it unfactored.
#[derive(Clone, Debug)]
struct Term {
    coef: Coef,
    factors: Vec<ExprId>,
    node: ExprId,
}

impl Graph {
    /// Pull common factors out of sums where it pays: `a b + a c = a (b + c)` when the products
    /// are used only by that sum (so the multiplications really disappear), the factor shared
    /// by the most terms first, recursively. Returns the new output ids, in order; names carry
    /// over.
    pub fn factor_sums(&mut self, outputs: &[ExprId]) -> Vec<ExprId> {
        let uses = self.use_counts(outputs);
        self.rebuild(outputs, true, |g, old, map| {
            let mut terms = Vec::new();
            let mut constant = Coef::number(0.0);
            g.inline_terms(old, 1.0, &uses, map, true, &mut terms, &mut constant);
            let worth = {
                let mut counts: FxHashMap<ExprId, u32> = FxHashMap::default();
                for t in terms.iter().filter(|t| t.factors.len() >= 2) {
                    for &f in &dedup(&t.factors) {
                        *counts.entry(f).or_default() += 1;
                    }
                }
                counts.values().any(|&c| c >= 2)
            };
            if worth {
                let body = g.factor_terms(terms);
                let k = g.labelled_constant(constant.value, &constant.recipe);
                g.add(k, body)
            } else {
                g.rebuilt_sum(old, map)
            }
        })
    }

    /// The sum `old` on its rebuilt operands, as it was (`a + b` or `a - b`).
    fn rebuilt_sum(&mut self, old: ExprId, map: &[ExprId]) -> ExprId {
        match self.nodes[old.index()] {
            Node::Add(a, b) => self.add(map[a.index()], map[b.index()]),
            Node::Sub(a, b) => self.sub(map[a.index()], map[b.index()]),
            _ => unreachable!("rebuild passes sums only"),
        }
    }

    /// The terms of the sum `e` as the emitter writes it inline (through the sums and products
    /// used once), with their factors (rebuilt ids).
    #[allow(clippy::too_many_arguments)]
    fn inline_terms(
        &self,
        e: ExprId,
        k: f64,
        uses: &[u32],
        map: &[ExprId],
        root: bool,
        terms: &mut Vec<Term>,
        constant: &mut Coef,
    ) {
        let inline = root || uses[e.index()] == 1;
        match self.nodes[e.index()] {
            Node::Const(c) => *constant = constant.plus(&Coef::number(k).times(&Coef::of(c))),
            Node::Add(a, b) if inline => {
                self.inline_terms(a, k, uses, map, false, terms, constant);
                self.inline_terms(b, k, uses, map, false, terms, constant);
            }
            Node::Sub(a, b) if inline => {
                self.inline_terms(a, k, uses, map, false, terms, constant);
                self.inline_terms(b, -k, uses, map, false, terms, constant);
            }
            Node::Neg(a) if inline => self.inline_terms(a, -k, uses, map, false, terms, constant),
            _ => {
                let mut coef = Coef::number(k);
                let mut factors = Vec::new();
                if uses[e.index()] == 1 {
                    self.product_factors(e, uses, map, true, &mut coef, &mut factors);
                } else {
                    factors.push(map[e.index()]);
                }
                // `node` computes `k * e`'s `e`; the sign and constant are in `coef`.
                terms.push(Term {
                    coef,
                    factors,
                    node: map[e.index()],
                });
            }
        }
    }

    /// The factors of a product used once (through the products used once below it).
    fn product_factors(
        &self,
        e: ExprId,
        uses: &[u32],
        map: &[ExprId],
        root: bool,
        coef: &mut Coef,
        factors: &mut Vec<ExprId>,
    ) {
        match self.nodes[e.index()] {
            Node::Const(c) => *coef = coef.times(&Coef::of(c)),
            Node::Mul(a, b) if root || uses[e.index()] == 1 => {
                self.product_factors(a, uses, map, false, coef, factors);
                self.product_factors(b, uses, map, false, coef, factors);
            }
            _ => factors.push(map[e.index()]),
        }
    }

    /// The sum of `terms`, common factors pulled out greedily.
    fn factor_terms(&mut self, terms: Vec<Term>) -> ExprId {
        let mut counts: BTreeMap<ExprId, u32> = BTreeMap::new();
        for t in terms.iter().filter(|t| t.factors.len() >= 2) {
            for f in dedup(&t.factors) {
                *counts.entry(f).or_default() += 1;
            }
        }
        let best = counts
            .iter()
            .filter(|(_, c)| **c >= 2)
            .max_by(|(fa, ca), (fb, cb)| ca.cmp(cb).then(fb.cmp(fa)))
            .map(|(f, _)| *f);
        let Some(f) = best else {
            // Nothing to share: the terms as they were, in order.
            let mut acc = self.zero();
            for t in terms {
                let node = if t.factors.len() == 1 && t.factors[0] == t.node {
                    t.node
                } else {
                    self.product(&t.factors)
                };
                let piece = self.scaled(&t.coef, node);
                acc = self.add(acc, piece);
            }
            return acc;
        };
        let (with, without): (Vec<Term>, Vec<Term>) = terms
            .into_iter()
            .partition(|t| t.factors.len() >= 2 && t.factors.contains(&f));
        let inner: Vec<Term> = with
            .into_iter()
            .map(|mut t| {
                let pos = t.factors.iter().position(|&x| x == f).unwrap_or(0);
                t.factors.remove(pos);
                t.node = if t.factors.len() == 1 {
                    t.factors[0]
                } else {
                    ExprId(u32::MAX)
                };
                t
            })
            .collect();
        let inner_sum = self.factor_terms(inner);
        let piece = self.mul(f, inner_sum);
        let rest = self.factor_terms(without);
        self.add(rest, piece)
    }

    /// `factors[0] * factors[1] * ...`, left to right.
    fn product(&mut self, factors: &[ExprId]) -> ExprId {
        let mut acc = self.one();
        for &f in factors {
            acc = self.mul(acc, f);
        }
        acc
    }

    /// `k * x`.
    fn scaled(&mut self, k: &Coef, x: ExprId) -> ExprId {
        let c = self.labelled_constant(k.value, &k.recipe);
        self.mul(c, x)
    }

    /// The constant `v`, recording the label `recipe` makes as its provenance
    /// ([`Graph::record_label`]), made only if `v` has none yet and can have one.
    fn labelled_constant(&mut self, v: f64, recipe: &Option<Rc<Recipe>>) -> ExprId {
        if v != 0.0
            && v.is_finite()
            && !is_round(v)
            && !self.labels.contains_key(&v.abs().to_bits())
        {
            let label = recipe.as_ref().and_then(|r| r.label(self));
            if label.is_none() && super::provenance::trace_enabled() {
                let why = match recipe {
                    None => "a linear pass's coefficient without a recipe".to_owned(),
                    Some(r) => {
                        let mut bare = Vec::new();
                        r.unlabelled(self, &mut bare);
                        let mut why = format!(
                            "a linear pass's recipe of {} steps, no label; unlabelled: {bare:?}; {}",
                            r.size(),
                            r.failure(self).unwrap_or_default()
                        );
                        for w in bare {
                            if let Some(o) = self.origins.get(&w.abs().to_bits()) {
                                why.push_str(&format!("\n  < {w:?}: {}", o.replace('\n', "\n  ")));
                            }
                        }
                        why
                    }
                };
                self.trace_why(v, &why);
            }
            self.record_label(v, label);
        }
        self.constant(v)
    }
}

fn dedup(v: &[ExprId]) -> Vec<ExprId> {
    let mut v = v.to_vec();
    v.sort_unstable();
    v.dedup();
    v
}

impl Graph {
    /// Merge the constants of a sum and the sums written inline into it (used once): a sum
    /// `c + S` over a sum `S = c2 + ...` used nowhere else becomes `(c + c2) + ...`. Returns the
    /// new output ids; names carry over.
    pub fn merge_inline_constants(&mut self, outputs: &[ExprId]) -> Vec<ExprId> {
        let uses = self.use_counts(outputs);
        self.rebuild(outputs, false, |g, old, map| {
            let mut terms: Vec<(ExprId, Coef)> = Vec::new();
            let mut constants = 0;
            let mut constant = Coef::number(0.0);
            let mut stack = vec![(old, Coef::number(1.0), true)];
            let minus_one = Coef::number(-1.0);
            while let Some((e, k, root)) = stack.pop() {
                let inline = root || uses[e.index()] == 1;
                match g.nodes[e.index()] {
                    Node::Const(c) => {
                        constants += 1;
                        constant = constant.plus(&k.times(&Coef::of(c)));
                    }
                    Node::Add(p, q) if inline => {
                        stack.push((q, k.clone(), false));
                        stack.push((p, k, false));
                    }
                    Node::Sub(p, q) if inline => {
                        stack.push((q, k.times(&minus_one), false));
                        stack.push((p, k, false));
                    }
                    Node::Neg(p) if inline => stack.push((p, k.times(&minus_one), false)),
                    Node::Mul(c, p)
                        if inline
                            && uses[p.index()] == 1
                            && matches!(g.nodes[p.index()], Node::Add(..) | Node::Sub(..))
                            && g.as_const(c).is_some() =>
                    {
                        let kc = Coef::of(g.as_const(c).unwrap_or(1.0));
                        stack.push((p, k.times(&kc), false));
                    }
                    _ => terms.push((map[e.index()], k)),
                }
            }
            if constants >= 2 {
                let mut f = Form::constant(constant);
                let one = Coef::number(1.0);
                for (x, k) in terms {
                    f.add_scaled(&Form::atom(x, k), &one);
                }
                g.emit_form(&f)
            } else {
                g.rebuilt_sum(old, map)
            }
        })
    }
}

//! Emission of a graph's outputs as readable Rust statements.
//!
//! The style is RobCoGen's: one `let` per intermediate that is used more than once (or that
//! carries a name hint), everything used once inlined into its user, `sin`/`cos` hoisted to the
//! top of each section and named, negations written as subtractions (the graph's canonical form
//! already guarantees that, see the [module documentation](super)). Operands are parenthesised
//! exactly as the graph associates them, so the emitted code evaluates the same floating-point
//! operations in the same order as [`Graph::eval`]: the two agree bit for bit.

use std::collections::HashSet;

use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::quote;

use super::{ExprId, Graph, Node};

/// The name of the marker macro that [`section_marker`] emits and [`format_source`] turns into
/// a comment line.
pub const SECTION_MACRO: &str = "__vjoint_section";

/// How the [`Emitter`] writes calls and temporaries.
#[derive(Clone, Debug)]
pub struct EmitOptions {
    /// Path of the sine function, called as `<sin>(x)`. Default `libm::sin`.
    pub sin: TokenStream,
    /// Path of the cosine function. Default `libm::cos`.
    pub cos: TokenStream,
    /// Path of the square root function. Default `libm::sqrt`.
    pub sqrt: TokenStream,
    /// Path of a function returning `(sin x, cos x)` in one call, used where a section needs
    /// both of the same argument (`let (s2, c2) = libm::sincos(q[1]);`: one argument
    /// reduction instead of two; libm's results are bit-identical to the separate calls).
    /// `None`: always separate calls. Default `libm::sincos`.
    pub sincos: Option<TokenStream>,
    /// Path of a function `fn([f64; N]) -> [(f64, f64); N]` returning the sine and cosine of
    /// every entry (`vjoint_kernel::sincos_all`, all entries at once in vector registers). When
    /// set, every `sin`/`cos` the function needs (of the outputs announced by
    /// [`Emitter::declare_outputs`] and of the first section) comes from one call at the top
    /// of the first section, a later section's leftovers from one call each:
    /// `let [(s1, c1), (s2, c2), (_, c3)] = vjoint_kernel::sincos_all([q[0], q[1], q[2]]);`
    /// ([`sincos`](Self::sincos), [`sin`](Self::sin) and [`cos`](Self::cos) are then unused).
    /// Default `None`.
    pub sincos_all: Option<TokenStream>,
    /// Prefix of the temporaries without a name hint: `t0`, `t1`, ... Default `"t"`.
    ///
    /// Must be a valid start of an identifier.
    pub temp_prefix: String,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            sin: quote!(libm::sin),
            cos: quote!(libm::cos),
            sqrt: quote!(libm::sqrt),
            sincos: Some(quote!(libm::sincos)),
            sincos_all: None,
            temp_prefix: "t".to_owned(),
        }
    }
}

/// Binding power of an emitted expression, for parenthesisation.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    /// `a + b`, `a - b`.
    Sum,
    /// `a * b`, `a / b`.
    Product,
    /// `-a` (also a negative literal).
    Unary,
    /// Names, literals, inputs, calls.
    Atom,
}

/// Turns graph outputs into Rust statements, one function body at a time.
///
/// An emitter keeps state across the sections of one function: a value let-bound in an earlier
/// [`emit_assignments`](Emitter::emit_assignments) or [`emit_section`](Emitter::emit_section)
/// call is referred to by name later, never recomputed. Use one emitter per generated function.
///
/// Whether a node gets a `let` is decided from how often it is used by everything emitted so
/// far plus everything announced by [`declare_outputs`](Emitter::declare_outputs). A node that
/// was inlined (used once) in an earlier section and turns out to be needed again in a later one
/// is computed again; declare all outputs of the function first to avoid that.
///
/// Temporaries are named `t0`, `t1`, ... in emission order; output is deterministic.
#[derive(Debug)]
pub struct Emitter {
    opts: EmitOptions,
    /// Use count of each node (operand edges of counted nodes plus output references).
    uses: Vec<u32>,
    /// Whether a node's operand edges are already in `uses`.
    counted: Vec<bool>,
    /// Output references announced by `declare_outputs` and not yet emitted.
    declared: Vec<u32>,
    /// The `let` name of each bound node.
    bound: Vec<Option<Ident>>,
    /// Traversal stamps (one epoch per traversal).
    visited: Vec<u32>,
    epoch: u32,
    taken: HashSet<String>,
    next_temp: usize,
    /// Everything announced by `declare_outputs` (the trigonometry of all of it is hoisted
    /// into the first section when [`EmitOptions::sincos_all`] is set).
    declared_list: Vec<ExprId>,
    /// Whether the first section (and so the hoisted trigonometry) has been emitted.
    started: bool,
}

impl Default for Emitter {
    fn default() -> Self {
        Self::new()
    }
}

impl Emitter {
    /// An emitter with the default options (`libm` functions, temporaries `t0`, `t1`, ...).
    pub fn new() -> Self {
        Self::with_options(EmitOptions::default())
    }

    /// An emitter with the given options.
    pub fn with_options(opts: EmitOptions) -> Self {
        Emitter {
            opts,
            uses: Vec::new(),
            counted: Vec::new(),
            declared: Vec::new(),
            bound: Vec::new(),
            visited: Vec::new(),
            epoch: 0,
            taken: HashSet::new(),
            next_temp: 0,
            declared_list: Vec::new(),
            started: false,
        }
    }

    /// The `let` name under which `e` has been emitted, if it has.
    pub fn binding(&self, e: ExprId) -> Option<&Ident> {
        self.bound.get(e.index())?.as_ref()
    }

    /// Announce every output the function will emit (in any later section), so that values
    /// shared between sections are let-bound where first computed. Optional; each announced
    /// output should later be emitted once.
    pub fn declare_outputs(&mut self, graph: &Graph, outputs: &[ExprId]) {
        self.grow(graph);
        self.declared_list.extend_from_slice(outputs);
        for &o in outputs {
            self.declared[o.index()] += 1;
            self.uses[o.index()] += 1;
            self.count_edges(graph, o);
        }
    }

    /// Several sections of one function: all their outputs are declared first (see
    /// [`declare_outputs`](Self::declare_outputs)), then each section is emitted with its
    /// marker, in order.
    pub fn emit_sections(
        &mut self,
        graph: &Graph,
        sections: &[(&str, &[(ExprId, TokenStream)])],
    ) -> TokenStream {
        for (_, outputs) in sections {
            let ids: Vec<ExprId> = outputs.iter().map(|(e, _)| *e).collect();
            self.declare_outputs(graph, &ids);
        }
        let mut ts = TokenStream::new();
        for (title, outputs) in sections {
            ts.extend(self.emit_section(graph, title, outputs));
        }
        ts
    }

    /// The section marker for `title` followed by [`emit_assignments`](Self::emit_assignments).
    /// [`format_source`] turns the marker into a `// title` comment.
    pub fn emit_section(
        &mut self,
        graph: &Graph,
        title: &str,
        outputs: &[(ExprId, TokenStream)],
    ) -> TokenStream {
        let mut ts = section_marker(title);
        ts.extend(self.emit_assignments(graph, outputs));
        ts
    }

    /// Statements computing `outputs`: the `let`s they need (those of `sin`/`cos` first), then
    /// one assignment `target = expr;` per output, in order. `target` is any place expression,
    /// e.g. `out[1][2]` or `m.data[3]`. Constant outputs are written as literals.
    ///
    /// # Panics
    /// If an input name of `graph` does not tokenize as Rust.
    pub fn emit_assignments(
        &mut self,
        graph: &Graph,
        outputs: &[(ExprId, TokenStream)],
    ) -> TokenStream {
        self.grow(graph);
        for &(o, _) in outputs {
            if self.declared[o.index()] > 0 {
                self.declared[o.index()] -= 1;
            } else {
                self.uses[o.index()] += 1;
                self.count_edges(graph, o);
            }
        }
        let mut stmts = TokenStream::new();

        // Hoist sin/cos: find those the outputs need (not behind an existing binding).
        self.epoch += 1;
        let mut trig = Vec::new();
        let mut stack: Vec<ExprId> = outputs.iter().map(|(o, _)| *o).collect();
        if self.opts.sincos_all.is_some() && !self.started {
            // One call for the whole function: the trigonometry of every declared output.
            stack.extend_from_slice(&self.declared_list);
        }
        self.started = true;
        while let Some(n) = stack.pop() {
            let i = n.index();
            if self.visited[i] == self.epoch || self.bound[i].is_some() {
                continue;
            }
            self.visited[i] = self.epoch;
            let node = graph.node(n);
            if matches!(node, Node::Sin(_) | Node::Cos(_)) {
                trig.push(n);
            }
            stack.extend(node.operands());
        }
        trig.sort_unstable();
        self.epoch += 1;
        if let Some(all) = self.opts.sincos_all.clone() {
            self.emit_sincos_all(graph, &trig, &all, &mut stmts);
        } else if let Some(sincos) = self.opts.sincos.clone() {
            // Pairs sin(a), cos(a) of one argument: one call for both.
            for &t in &trig {
                let Node::Sin(arg) = *graph.node(t) else {
                    continue;
                };
                let Some(&c) = trig
                    .iter()
                    .find(|&&u| matches!(*graph.node(u), Node::Cos(b) if b == arg))
                else {
                    continue;
                };
                if self.bound[t.index()].is_some() || self.bound[c.index()].is_some() {
                    continue;
                }
                self.bind_below(graph, arg, &mut stmts);
                let value = self.expr(graph, arg).0;
                let sn = self.fresh_name(graph, t);
                let cn = self.fresh_name(graph, c);
                stmts.extend(quote!(let (#sn, #cn) = #sincos(#value);));
                self.bound[t.index()] = Some(sn);
                self.bound[c.index()] = Some(cn);
            }
        }
        for &t in &trig {
            self.bind_below(graph, t, &mut stmts);
        }
        for &(o, _) in outputs {
            self.bind_below(graph, o, &mut stmts);
        }
        for (o, target) in outputs {
            let value = self.expr(graph, *o).0;
            stmts.extend(quote!(#target = #value;));
        }
        stmts
    }

    /// One `sincos_all` call for every `sin`/`cos` in `trig` (not yet bound), grouped by
    /// argument in order of first appearance: `let [(s1, c1), (_, c3)] = all([q[0], q[2]]);`
    /// after a comment saying what it computes.
    fn emit_sincos_all(
        &mut self,
        graph: &Graph,
        trig: &[ExprId],
        all: &TokenStream,
        stmts: &mut TokenStream,
    ) {
        // (argument, sin node, cos node)
        let mut args: Vec<(ExprId, Option<ExprId>, Option<ExprId>)> = Vec::new();
        for &t in trig {
            if self.bound[t.index()].is_some() {
                continue;
            }
            let (arg, is_sin) = match *graph.node(t) {
                Node::Sin(a) => (a, true),
                Node::Cos(a) => (a, false),
                _ => continue,
            };
            let i = match args.iter().position(|&(a, _, _)| a == arg) {
                Some(i) => i,
                None => {
                    args.push((arg, None, None));
                    args.len() - 1
                }
            };
            if is_sin {
                args[i].1 = Some(t);
            } else {
                args[i].2 = Some(t);
            }
        }
        if args.is_empty() {
            return;
        }
        for &(arg, _, _) in &args {
            self.bind_below(graph, arg, stmts);
        }
        let mut values = Vec::new();
        let mut pairs = Vec::new();
        for &(arg, sin, cos) in &args {
            values.push(self.expr(graph, arg).0);
            let mut name = |n: Option<ExprId>| match n {
                Some(n) => {
                    let id = self.fresh_name(graph, n);
                    self.bound[n.index()] = Some(id.clone());
                    quote!(#id)
                }
                None => quote!(_),
            };
            let (sn, cn) = (name(sin), name(cos));
            pairs.push(quote!((#sn, #cn)));
        }
        stmts.extend(section_marker(
            "Sines and cosines, all at once (sincos_all: within 1 ulp of libm, vectorised)",
        ));
        stmts.extend(quote!(let [#(#pairs),*] = #all([#(#values),*]);));
    }

    fn grow(&mut self, graph: &Graph) {
        let n = graph.len();
        if self.uses.len() < n {
            self.uses.resize(n, 0);
            self.counted.resize(n, false);
            self.declared.resize(n, 0);
            self.bound.resize(n, None);
            self.visited.resize(n, 0);
        }
    }

    /// Add the operand edges of `root` and of every node below it not yet counted.
    fn count_edges(&mut self, graph: &Graph, root: ExprId) {
        if self.counted[root.index()] {
            return;
        }
        self.counted[root.index()] = true;
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            for op in graph.node(n).operands() {
                self.uses[op.index()] += 1;
                if !self.counted[op.index()] {
                    self.counted[op.index()] = true;
                    stack.push(op);
                }
            }
        }
    }

    fn needs_let(&self, graph: &Graph, n: ExprId) -> bool {
        match graph.node(n) {
            Node::Const(_) | Node::Input(_) => false,
            Node::Sin(_) | Node::Cos(_) => true,
            _ => self.uses[n.index()] >= 2 || graph.name(n).is_some(),
        }
    }

    /// Emit, in post-order, the `let` of every node at or below `root` that needs one.
    fn bind_below(&mut self, graph: &Graph, root: ExprId, stmts: &mut TokenStream) {
        let mut stack = vec![(root, false)];
        while let Some((n, expanded)) = stack.pop() {
            let i = n.index();
            let node = graph.node(n);
            if self.bound[i].is_some() || matches!(node, Node::Const(_) | Node::Input(_)) {
                continue;
            }
            if expanded {
                if self.needs_let(graph, n) {
                    let value = self.expr(graph, n).0;
                    let name = self.fresh_name(graph, n);
                    stmts.extend(quote!(let #name = #value;));
                    self.bound[i] = Some(name);
                }
                continue;
            }
            if self.visited[i] == self.epoch {
                continue;
            }
            self.visited[i] = self.epoch;
            stack.push((n, true));
            let ops: Vec<ExprId> = node.operands().collect();
            stack.extend(ops.into_iter().rev().map(|o| (o, false)));
        }
    }

    fn fresh_name(&mut self, graph: &Graph, n: ExprId) -> Ident {
        let hinted = graph.name(n).map(str::to_owned).or_else(|| {
            let (prefix, arg) = match *graph.node(n) {
                Node::Sin(a) => ("sin_", a),
                Node::Cos(a) => ("cos_", a),
                _ => return None,
            };
            let Node::Input(k) = *graph.node(arg) else {
                return None;
            };
            let stem: String = graph.inputs()[k as usize]
                .chars()
                .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            (!stem.is_empty()).then(|| format!("{prefix}{stem}"))
        });
        let name = match hinted {
            Some(base) => {
                let mut name = base.clone();
                let mut k = 2;
                while self.taken.contains(&name) {
                    name = format!("{base}_{k}");
                    k += 1;
                }
                name
            }
            None => loop {
                let name = format!("{}{}", self.opts.temp_prefix, self.next_temp);
                self.next_temp += 1;
                if !self.taken.contains(&name) {
                    break name;
                }
            },
        };
        let ident = Ident::new(&name, Span::call_site());
        self.taken.insert(name);
        ident
    }

    /// The inline expression of `n` (bound operands by name) and its binding power.
    fn expr(&self, graph: &Graph, n: ExprId) -> (TokenStream, Prec) {
        if let Some(name) = &self.bound[n.index()] {
            return (quote!(#name), Prec::Atom);
        }
        match *graph.node(n) {
            Node::Const(c) => match graph.constant_name(c) {
                Some((name, negated)) => {
                    let id = Ident::new(name, Span::call_site());
                    if negated {
                        (quote!(-#id), Prec::Unary)
                    } else {
                        (quote!(#id), Prec::Atom)
                    }
                }
                None => literal(c),
            },
            Node::Input(k) => {
                let name = &graph.inputs()[k as usize];
                let ts = name
                    .parse::<TokenStream>()
                    .unwrap_or_else(|e| panic!("input name {name:?} is not Rust tokens: {e}"));
                (ts, Prec::Atom)
            }
            Node::Add(a, b) => self.binary(graph, a, '+', b, Prec::Sum),
            Node::Sub(a, b) => self.binary(graph, a, '-', b, Prec::Sum),
            Node::Mul(a, b) => self.binary(graph, a, '*', b, Prec::Product),
            Node::Div(a, b) => self.binary(graph, a, '/', b, Prec::Product),
            Node::Neg(a) => {
                let (t, p) = self.expr(graph, a);
                let t = if p <= Prec::Unary { paren(t) } else { t };
                (quote!(-#t), Prec::Unary)
            }
            Node::Sqrt(a) => self.call(graph, &self.opts.sqrt, a),
            Node::Sin(a) => self.call(graph, &self.opts.sin, a),
            Node::Cos(a) => self.call(graph, &self.opts.cos, a),
        }
    }

    fn binary(
        &self,
        graph: &Graph,
        a: ExprId,
        op: char,
        b: ExprId,
        prec: Prec,
    ) -> (TokenStream, Prec) {
        let (mut ta, pa) = self.expr(graph, a);
        // `a + -N * x` is `a - N * x` and `a - -N` is `a + N` for a named constant's negative
        // `-N`, bit for bit (IEEE negation is exact and commutes with `*` and `/`).
        let (op, (mut tb, pb)) = match (op, self.negated_operand(graph, b)) {
            ('+', Some(t)) => ('-', t),
            ('-', Some(t)) => ('+', t),
            _ => (op, self.expr(graph, b)),
        };
        // Left-associative operators: the left operand needs parentheses only if it binds more
        // loosely; the right one also if it binds equally (`a - (b - c)`, and `a + (b + c)` to
        // keep the graph's evaluation order).
        if pa < prec {
            ta = paren(ta);
        }
        if pb <= prec {
            tb = paren(tb);
        }
        let op = Punct::new(op, Spacing::Alone);
        (quote!(#ta #op #tb), prec)
    }

    /// The expression of `-n` without a leading minus, where `n` is written with one from a
    /// named constant's negative (`-N`, `-N * x`, `-N * x / y`): `N`, `N * x`, `N * x / y`.
    fn negated_operand(&self, graph: &Graph, n: ExprId) -> Option<(TokenStream, Prec)> {
        if self.bound[n.index()].is_some() {
            return None;
        }
        match *graph.node(n) {
            Node::Const(c) => match graph.constant_name(c) {
                Some((name, true)) => {
                    let id = Ident::new(name, Span::call_site());
                    Some((quote!(#id), Prec::Atom))
                }
                _ => None,
            },
            Node::Mul(a, b) | Node::Div(a, b) => {
                let (ta, pa) = self.negated_operand(graph, a)?;
                let (mut tb, pb) = self.expr(graph, b);
                let ta = if pa < Prec::Product { paren(ta) } else { ta };
                if pb <= Prec::Product {
                    tb = paren(tb);
                }
                let op = if matches!(graph.node(n), Node::Mul(..)) {
                    Punct::new('*', Spacing::Alone)
                } else {
                    Punct::new('/', Spacing::Alone)
                };
                Some((quote!(#ta #op #tb), Prec::Product))
            }
            _ => None,
        }
    }

    fn call(&self, graph: &Graph, path: &TokenStream, a: ExprId) -> (TokenStream, Prec) {
        let arg = self.expr(graph, a).0;
        (quote!(#path(#arg)), Prec::Atom)
    }
}

fn paren(ts: TokenStream) -> TokenStream {
    TokenTree::Group(Group::new(Delimiter::Parenthesis, ts)).into()
}

/// A float literal that parses back to exactly `c`, in its shortest round-trip form (`0.4318`,
/// `1e-10`, `-2.5`); `f64::INFINITY`, `f64::NEG_INFINITY` and `f64::NAN` for the non-finite
/// values (open limits). The one float formatter of the generator (kernel bodies and module
/// constants).
pub fn float_literal(c: f64) -> TokenStream {
    literal(c).0
}

/// [`float_literal`] and its binding power (a negative value is a unary minus).
fn literal(c: f64) -> (TokenStream, Prec) {
    if c.is_nan() {
        return (quote!(f64::NAN), Prec::Atom);
    }
    if c == f64::NEG_INFINITY {
        return (quote!(f64::NEG_INFINITY), Prec::Atom);
    }
    let magnitude = if c.is_infinite() {
        quote!(f64::INFINITY)
    } else {
        // `{:?}` of a finite f64 is its shortest round-trip form and a float literal (`1.0`,
        // `1e-10`); `f64_unsuffixed` (Display: `0.0000000001`) is only the never-taken fallback.
        let text = format!("{:?}", c.abs());
        let lit: Literal = text
            .parse()
            .unwrap_or_else(|_| Literal::f64_unsuffixed(c.abs()));
        quote!(#lit)
    };
    if c.is_sign_negative() {
        (quote!(-#magnitude), Prec::Unary)
    } else {
        (magnitude, Prec::Atom)
    }
}

/// The marker statement `__vjoint_section!("title");` that [`format_source`] turns into a
/// `// title` comment line (prettyplease drops comments, so sections travel as markers).
pub fn section_marker(title: &str) -> TokenStream {
    let mac = Ident::new(SECTION_MACRO, Span::call_site());
    let lit = Literal::string(title);
    quote!(#mac!(#lit);)
}

/// Pretty-print a whole file with prettyplease and turn section markers into comments.
///
/// # Errors
/// If `file` does not parse as a Rust file (a bug in the generator, or a name Rust refuses);
/// [`crate::generate::generate_with`] reports it with the spec's name.
pub fn format_source(file: TokenStream) -> Result<String, syn::Error> {
    let parsed: syn::File = syn::parse2(file)?;
    let text = prettyplease::unparse(&parsed);
    let prefix = format!("{SECTION_MACRO}!(");
    let mut out = String::with_capacity(text.len());
    let mut previous = "";
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        // prettyplease breaks a long marker over three lines: `name!(`, the literal, `);`.
        let joined;
        let marker = if trimmed == prefix {
            let lit = lines.next().unwrap_or("").trim();
            let close = lines.next().unwrap_or("").trim();
            joined = format!("{prefix}{lit}{close}");
            joined.as_str()
        } else {
            trimmed
        };
        let title = marker
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|lit| syn::parse_str::<syn::LitStr>(lit).ok())
            .map(|lit| lit.value());
        match title {
            Some(title) => {
                let indent = &line[..line.len() - trimmed.len()];
                let p = previous.trim_end();
                if !(p.is_empty() || p.ends_with('{')) {
                    out.push('\n');
                }
                for part in title.lines() {
                    out.push_str(indent);
                    out.push_str("// ");
                    out.push_str(part);
                    out.push('\n');
                }
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
        previous = line;
    }
    Ok(out)
}

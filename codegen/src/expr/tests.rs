//! Tests of the expression graph: folding rules one by one, hash-consing, the interpreter
//! against an independent recursive evaluation, op counts, and the emitted code (run by a small
//! interpreter of the emitted Rust syntax, bit-compared with the graph's interpreter).

use std::collections::HashMap;
use std::rc::Rc;

use proc_macro2::TokenStream;
use quote::quote;

use vjoint_test_support::Rng;

use super::*;

// ---- helpers ---------------------------------------------------------------------------------

fn xy() -> (Graph, ExprId, ExprId) {
    let mut g = Graph::new();
    let x = g.input("q[0]");
    let y = g.input("q[1]");
    (g, x, y)
}

// ---- constant folding and elementary rules ---------------------------------------------------

#[test]
fn constant_folding_of_every_operation() {
    let mut g = Graph::new();
    let a = g.constant(0.3);
    let b = g.constant(-1.7);
    let cases = [
        (g.add(a, b), 0.3 + -1.7),
        (g.sub(a, b), 0.3 - -1.7),
        (g.mul(a, b), 0.3 * -1.7),
        (g.div(a, b), 0.3 / -1.7),
        (g.neg(a), -0.3),
        (g.sqrt(a), libm::sqrt(0.3)),
        (g.sin(b), libm::sin(-1.7)),
        (g.cos(b), libm::cos(-1.7)),
    ];
    for (e, v) in cases {
        assert_eq!(g.as_const(e).map(f64::to_bits), Some(v.to_bits()));
    }
    // Nothing but constants was created.
    assert!((0..g.len()).all(|i| matches!(g.nodes[i], Node::Const(_))));
}

#[test]
fn constants_are_shared_and_negative_zero_normalised() {
    let mut g = Graph::new();
    assert_eq!(g.constant(2.5), g.constant(2.5));
    let z = g.constant(-0.0);
    assert_eq!(z, g.zero());
    assert_eq!(g.as_const(z).unwrap().to_bits(), 0.0f64.to_bits());
    let one = g.constant(1.0);
    assert_eq!(g.one(), one);
    // A fold producing -0.0 gives the zero node too.
    let m = g.constant(-1.0);
    let p = g.mul(m, z);
    assert_eq!(p, z);
}

#[test]
fn identities_with_zero_and_one() {
    let (mut g, x, _) = xy();
    let zero = g.zero();
    let one = g.one();
    let minus_one = g.constant(-1.0);
    assert_eq!(g.add(x, zero), x);
    assert_eq!(g.add(zero, x), x);
    assert_eq!(g.sub(x, zero), x);
    let nx = g.sub(zero, x);
    assert_eq!(*g.node(nx), Node::Neg(x));
    assert_eq!(g.mul(x, zero), zero);
    assert_eq!(g.mul(zero, x), zero);
    assert_eq!(g.mul(x, one), x);
    assert_eq!(g.mul(one, x), x);
    assert_eq!(g.mul(x, minus_one), nx);
    assert_eq!(g.mul(minus_one, x), nx);
    assert_eq!(g.div(zero, x), zero);
    assert_eq!(g.div(x, one), x);
    assert_eq!(g.sub(x, x), zero);
    assert_eq!(g.neg(nx), x);
    let four = g.constant(4.0);
    let r = g.sqrt(four);
    assert_eq!(g.as_const(r), Some(2.0));
}

#[test]
fn division_by_power_of_two_is_a_product() {
    let (mut g, x, _) = xy();
    let two = g.constant(2.0);
    let half = g.constant(0.5);
    let d = g.div(x, two);
    assert_eq!(*g.node(d), Node::Mul(half, x));
    let three = g.constant(3.0);
    let d3 = g.div(x, three);
    assert_eq!(*g.node(d3), Node::Div(x, three));
}

// ---- negation normalisation ------------------------------------------------------------------

#[test]
fn negation_floats_out_of_products_and_quotients() {
    let (mut g, a, b) = xy();
    let na = g.neg(a);
    let nb = g.neg(b);
    let ab = g.mul(a, b);
    let neg_ab = g.neg(ab);
    assert_eq!(g.mul(na, b), neg_ab);
    assert_eq!(g.mul(a, nb), neg_ab);
    assert_eq!(g.mul(na, nb), ab);
    let q = g.div(a, b);
    let nq = g.neg(q);
    assert_eq!(g.div(na, b), nq);
    assert_eq!(g.div(a, nb), nq);
    assert_eq!(g.div(na, nb), q);
}

#[test]
fn negative_constant_factor_becomes_negation() {
    let (mut g, x, _) = xy();
    let m3 = g.constant(-3.0);
    let p3 = g.constant(3.0);
    let e = g.mul(m3, x);
    let three_x = g.mul(p3, x);
    assert_eq!(*g.node(e), Node::Neg(three_x));
    assert_eq!(*g.node(three_x), Node::Mul(p3, x));
}

#[test]
fn negation_folds_into_sums() {
    let (mut g, a, b) = xy();
    let na = g.neg(a);
    let nb = g.neg(b);
    let a_minus_b = g.sub(a, b);
    let b_minus_a = g.sub(b, a);
    let a_plus_b = g.add(a, b);
    assert_eq!(*g.node(a_minus_b), Node::Sub(a, b));
    assert_eq!(g.add(a, nb), a_minus_b);
    assert_eq!(g.add(na, b), b_minus_a);
    assert_eq!(g.sub(a, nb), a_plus_b);
    let neg_sum = g.neg(a_plus_b);
    assert_eq!(g.sub(na, b), neg_sum);
    assert_eq!(g.add(na, nb), neg_sum);
    assert_eq!(g.neg(a_minus_b), b_minus_a);
}

#[test]
fn negative_constant_terms_become_subtractions() {
    let (mut g, x, _) = xy();
    let m2 = g.constant(-2.0);
    let p2 = g.constant(2.0);
    let e = g.add(x, m2);
    assert_eq!(*g.node(e), Node::Sub(x, p2));
    let f = g.sub(x, m2);
    assert_eq!(*g.node(f), Node::Add(p2, x));
}

// ---- ordering, hash-consing, merging -------------------------------------------------------

#[test]
fn hash_consing_and_commutativity() {
    let (mut g, a, b) = xy();
    let build = |g: &mut Graph| {
        let s = g.sin(a);
        let p = g.mul(s, b);
        let k = g.constant(0.25);
        let t = g.add(p, k);
        g.div(t, a)
    };
    let e1 = build(&mut g);
    let n = g.len();
    let e2 = build(&mut g);
    assert_eq!(e1, e2);
    assert_eq!(g.len(), n, "rebuilding created nodes");
    assert_eq!(g.mul(a, b), g.clone().mul(b, a));
    let ab = g.mul(a, b);
    assert_eq!(g.mul(b, a), ab);
    let s = g.add(a, b);
    assert_eq!(g.add(b, a), s);
    assert_eq!(g.input("q[0]"), a);
    assert_eq!(g.inputs(), ["q[0]".to_owned(), "q[1]".to_owned()]);
    assert_eq!(g.input_index("q[1]"), Some(1));
    assert_eq!(g.input_index("q[2]"), None);
}

#[test]
fn constants_come_first() {
    let (mut g, x, _) = xy();
    let k = g.constant(0.7);
    let m = g.mul(x, k);
    assert_eq!(*g.node(m), Node::Mul(k, x));
    let s = g.add(x, k);
    assert_eq!(*g.node(s), Node::Add(k, x));
}

#[test]
fn constant_factors_merge() {
    let (mut g, x, y) = xy();
    let c2 = g.constant(2.0);
    let c3 = g.constant(3.0);
    let c6 = g.constant(6.0);
    let three_x = g.mul(c3, x);
    let e = g.mul(c2, three_x);
    assert_eq!(*g.node(e), Node::Mul(c6, x));
    // A constant is not pulled out of a product of non-constants: (3 x) y stays.
    let f = g.mul(three_x, y);
    assert_eq!(*g.node(f), Node::Mul(y, three_x));
}

#[test]
fn like_terms_merge() {
    let (mut g, x, _) = xy();
    let c2 = g.constant(2.0);
    let c3 = g.constant(3.0);
    let c5 = g.constant(5.0);
    let two_x = g.mul(c2, x);
    let three_x = g.mul(c3, x);
    let e = g.add(two_x, three_x);
    assert_eq!(*g.node(e), Node::Mul(c5, x));
    assert_eq!(g.add(x, x), two_x);
    assert_eq!(g.sub(three_x, x), two_x);
    let m = g.sub(two_x, three_x);
    assert_eq!(*g.node(m), Node::Neg(x));
    let four_x = g.add(x, three_x);
    assert_eq!(g.coef(four_x).0, 4.0);
}

#[test]
fn sum_constants_merge() {
    let (mut g, x, _) = xy();
    let c1 = g.constant(1.0);
    let c2 = g.constant(2.0);
    let c3 = g.constant(3.0);
    let one_plus_x = g.add(c1, x);
    let e = g.add(c2, one_plus_x);
    assert_eq!(*g.node(e), Node::Add(c3, x));
    let two_minus_x = g.sub(c2, x);
    let f = g.add(c1, two_minus_x);
    assert_eq!(*g.node(f), Node::Sub(c3, x));
    let x_minus_two = g.sub(x, c2);
    let h = g.add(c3, x_minus_two);
    assert_eq!(h, one_plus_x);
    let i = g.sub(c3, one_plus_x);
    assert_eq!(i, two_minus_x);
    let j = g.sub(one_plus_x, c3);
    assert_eq!(j, x_minus_two);
    let k = g.sub(x_minus_two, c1);
    assert_eq!(*g.node(k), Node::Sub(x, c3));
    let l = g.sub(c1, two_minus_x);
    let minus_one_plus_x = g.sub(x, c1);
    assert_eq!(l, minus_one_plus_x);
}

#[test]
fn cancellations() {
    let (mut g, x, y) = xy();
    let d = g.sub(x, y);
    let s = g.add(x, y);
    assert_eq!(g.add(d, y), x);
    assert_eq!(g.add(y, d), x);
    assert_eq!(g.sub(s, y), x);
    assert_eq!(g.sub(s, x), y);
    assert_eq!(g.sub(x, d), y);
    let ny = g.neg(y);
    assert_eq!(g.sub(x, s), ny);
    assert_eq!(g.sub(d, x), ny);
}

// ---- trigonometry ----------------------------------------------------------------------------

#[test]
fn trig_parity() {
    let (mut g, x, y) = xy();
    let nx = g.neg(x);
    let s = g.sin(x);
    let c = g.cos(x);
    let ns = g.neg(s);
    assert_eq!(g.sin(nx), ns);
    assert_eq!(g.cos(nx), c);
    let d = g.sub(x, y);
    let sd = g.sin(d);
    let cd = g.cos(d);
    let r = g.sub(y, x);
    let nsd = g.neg(sd);
    assert_eq!(g.sin(r), nsd);
    assert_eq!(g.cos(r), cd);
}

#[test]
fn pythagoras_plain_squares() {
    let (mut g, x, _) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let ss = g.mul(s, s);
    let cc = g.mul(c, c);
    let e = g.add(ss, cc);
    assert!(g.is_one(e));
    let e = g.add(cc, ss);
    assert!(g.is_one(e));
}

#[test]
fn pythagoras_constant_and_symbolic_coefficients() {
    let (mut g, x, y) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let k = g.constant(0.35);
    let ss = g.mul(s, s);
    let cc = g.mul(c, c);
    let kss = g.mul(k, ss);
    let kcc = g.mul(k, cc);
    assert_eq!(g.add(kss, kcc), k);
    // Symbolic coefficient, in the shapes y (s s) and (y s) s.
    let yss = g.mul(y, ss);
    let ycc = g.mul(y, cc);
    assert_eq!(g.add(yss, ycc), y);
    let ys = g.mul(y, s);
    let ys_s = g.mul(ys, s);
    let yc = g.mul(y, c);
    let yc_c = g.mul(yc, c);
    assert_eq!(g.add(ys_s, yc_c), y);
    assert_eq!(g.add(ys_s, ycc), y);
    // Different arguments do not cancel.
    let sy = g.sin(y);
    let sysy = g.mul(sy, sy);
    let e = g.add(sysy, cc);
    assert!(matches!(g.node(e), Node::Add(..)));
}

#[test]
fn pythagoras_mixed_constant_coefficients() {
    let (mut g, x, _) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let ss = g.mul(s, s);
    let cc = g.mul(c, c);
    let k1 = g.constant(0.5);
    let k2 = g.constant(2.0);
    let a = g.mul(k1, ss);
    let b = g.mul(k2, cc);
    // 0.5 s^2 + 2 c^2 = 2 - 1.5 s^2
    let e = g.add(a, b);
    let k15 = g.constant(1.5);
    let t = g.mul(k15, ss);
    assert_eq!(*g.node(e), Node::Sub(k2, t));
    assert_eq!(g.op_count(&[e]).arithmetic(), 3);
    let v = g.eval(&[e], &[0.7, 0.0])[0];
    let w = 0.5 * 0.7f64.sin().powi(2) + 2.0 * 0.7f64.cos().powi(2);
    assert!((v - w).abs() < 1e-15);
}

#[test]
fn pythagoras_one_level_down_a_sum() {
    let (mut g, x, y) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let k = g.constant(3.0);
    let ss = g.mul(s, s);
    let cc = g.mul(c, c);
    let kss = g.mul(k, ss);
    let kcc = g.mul(k, cc);
    let y_plus = g.add(y, kss);
    let e = g.add(y_plus, kcc);
    let y3 = g.add(k, y);
    assert_eq!(e, y3);
    let minus = g.sub(kss, y);
    let f = g.add(kcc, minus);
    let three_minus_y = g.sub(k, y);
    assert_eq!(f, three_minus_y);
}

#[test]
fn one_minus_square_only_when_partner_exists() {
    let (mut g, x, y) = xy();
    let one = g.one();
    let s = g.sin(x);
    let ss = g.mul(s, s);
    // cos(x) does not exist yet: 1 - s^2 stays, and no cos node is created.
    let e = g.sub(one, ss);
    assert_eq!(*g.node(e), Node::Sub(one, ss));
    assert!(g.lookup(Node::Cos(x)).is_none());
    let c = g.cos(x);
    let e = g.sub(one, ss);
    let cc = g.mul(c, c);
    assert_eq!(e, cc);
    // With a coefficient: k - k c^2 = k s^2; y - y s^2 = y c^2.
    let k = g.constant(0.2);
    let kcc = g.mul(k, cc);
    let kss = g.mul(k, ss);
    assert_eq!(g.sub(k, kcc), kss);
    let yss = g.mul(y, ss);
    let ycc = g.mul(y, cc);
    assert_eq!(g.sub(y, yss), ycc);
}

#[test]
fn right_angles_are_exact() {
    use std::f64::consts::{FRAC_PI_2, PI};
    assert_eq!(sin_cos_of_const_angle(0.0), (0.0, 1.0));
    assert_eq!(sin_cos_of_const_angle(FRAC_PI_2), (1.0, 0.0));
    assert_eq!(sin_cos_of_const_angle(-FRAC_PI_2), (-1.0, 0.0));
    assert_eq!(sin_cos_of_const_angle(PI), (0.0, -1.0));
    assert_eq!(sin_cos_of_const_angle(-PI), (0.0, -1.0));
    assert_eq!(sin_cos_of_const_angle(3.0 * FRAC_PI_2), (-1.0, 0.0));
    assert_eq!(sin_cos_of_const_angle(2.0 * PI + 1e-13), (0.0, 1.0));
    // libm is not exact there:
    assert_ne!(libm::cos(-FRAC_PI_2), 0.0);
    // Elsewhere: libm values.
    assert_eq!(
        sin_cos_of_const_angle(0.3),
        (libm::sin(0.3), libm::cos(0.3))
    );
    assert_eq!(
        sin_cos_of_const_angle(FRAC_PI_2 + 1e-9),
        (libm::sin(FRAC_PI_2 + 1e-9), libm::cos(FRAC_PI_2 + 1e-9))
    );
}

// ---- op counts -------------------------------------------------------------------------------

#[test]
fn op_count_of_a_hand_built_graph() {
    let (mut g, x, y) = xy();
    let s = g.sin(x); // sin_cos 1
    let c = g.cos(x); // sin_cos 2
    let a = g.mul(s, y); // mul 1
    let b = g.add(a, c); // add 1
    let d = g.mul(a, b); // mul 2
    let na = g.neg(a);
    let e = g.sub(d, na); // d + a: add 2, the negation is free
    let nb = g.neg(b); // an output: neg 1
    let half = g.constant(2.0);
    let f = g.div(b, half); // 0.5 b: mul 3
    let r = g.div(y, b); // div 1
    let q = g.sqrt(r); // sqrt 1
    let unused = g.mul(q, x);
    let _ = unused;
    let n = g.op_count(&[e, nb, f, q, e, x]);
    assert_eq!(
        n,
        OpCount {
            add: 2,
            mul: 3,
            div: 1,
            sqrt: 1,
            sin_cos: 2,
            neg: 1
        }
    );
    assert_eq!(n.arithmetic(), 6);
    assert_eq!(
        n.to_string(),
        "6 arithmetic (2 add, 3 mul, 1 div), 2 sin/cos, 1 sqrt, 1 neg"
    );
    assert_eq!(g.op_count(&[x]), OpCount::default());
}

// ---- random trees against an independent evaluation ------------------------------------------

/// A plain expression tree, evaluated recursively without the graph.
enum Tree {
    Const(f64),
    Input(usize),
    Add(Rc<Tree>, Rc<Tree>),
    Sub(Rc<Tree>, Rc<Tree>),
    Mul(Rc<Tree>, Rc<Tree>),
    Div(Rc<Tree>, Rc<Tree>),
    Neg(Rc<Tree>),
    Sqrt(Rc<Tree>),
    Sin(Rc<Tree>),
    Cos(Rc<Tree>),
}

const NAMES: [&str; 4] = ["q[0]", "q[1]", "q[2]", "q[3]"];

impl Tree {
    /// Value and an absolute rounding-error scale (the error is a small multiple of
    /// `eps * scale`).
    fn eval(&self, x: &[f64]) -> (f64, f64) {
        match self {
            Tree::Const(c) => (*c, c.abs()),
            Tree::Input(i) => (x[*i], x[*i].abs()),
            Tree::Add(a, b) | Tree::Sub(a, b) => {
                let ((va, ma), (vb, mb)) = (a.eval(x), b.eval(x));
                let v = if matches!(self, Tree::Add(..)) {
                    va + vb
                } else {
                    va - vb
                };
                (v, ma + mb)
            }
            Tree::Mul(a, b) => {
                let ((va, ma), (vb, mb)) = (a.eval(x), b.eval(x));
                (va * vb, ma * mb)
            }
            Tree::Div(a, b) => {
                let ((va, ma), (vb, mb)) = (a.eval(x), b.eval(x));
                let v = va / vb;
                (v, ma / vb.abs() + v.abs() * mb / vb.abs() + v.abs())
            }
            Tree::Neg(a) => {
                let (v, m) = a.eval(x);
                (-v, m)
            }
            Tree::Sqrt(a) => {
                let (v, m) = a.eval(x);
                let r = v.sqrt();
                (r, m / (2.0 * r) + r)
            }
            Tree::Sin(a) => {
                let (v, m) = a.eval(x);
                (v.sin(), m + 1.0)
            }
            Tree::Cos(a) => {
                let (v, m) = a.eval(x);
                (v.cos(), m + 1.0)
            }
        }
    }

    fn build(&self, g: &mut Graph) -> ExprId {
        match self {
            Tree::Const(c) => g.constant(*c),
            Tree::Input(i) => g.input(NAMES[*i]),
            Tree::Add(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.add(a, b)
            }
            Tree::Sub(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.sub(a, b)
            }
            Tree::Mul(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.mul(a, b)
            }
            Tree::Div(a, b) => {
                let (a, b) = (a.build(g), b.build(g));
                g.div(a, b)
            }
            Tree::Neg(a) => {
                let a = a.build(g);
                g.neg(a)
            }
            Tree::Sqrt(a) => {
                let a = a.build(g);
                g.sqrt(a)
            }
            Tree::Sin(a) => {
                let a = a.build(g);
                g.sin(a)
            }
            Tree::Cos(a) => {
                let a = a.build(g);
                g.cos(a)
            }
        }
    }
}

/// Random trees with many exact zeros, ones, negative constants, reused subtrees and trig
/// squares, so that every rewrite rule fires. Denominators and square-root arguments are kept
/// `>= 1` so that the comparison is well conditioned.
struct TreeGen {
    rng: Rng,
    pool: Vec<Rc<Tree>>,
}

impl TreeGen {
    fn leaf(&mut self) -> Rc<Tree> {
        const CONSTS: [f64; 9] = [0.0, 1.0, -1.0, 2.0, -2.0, 0.5, -3.25, 0.4318, 1.5];
        match self.rng.below(10) {
            0..=3 => Rc::new(Tree::Input(self.rng.below(4))),
            4..=6 => Rc::new(Tree::Const(CONSTS[self.rng.below(9)])),
            7 => Rc::new(Tree::Const(self.rng.range(-2.0, 2.0))),
            _ if !self.pool.is_empty() => self.pool[self.rng.below(self.pool.len())].clone(),
            _ => Rc::new(Tree::Input(0)),
        }
    }

    fn tree(&mut self, depth: u32) -> Rc<Tree> {
        if depth == 0 || self.rng.below(8) == 0 {
            return self.leaf();
        }
        let d = depth - 1;
        let t = match self.rng.below(13) {
            0 | 1 => Tree::Add(self.tree(d), self.tree(d)),
            2 | 3 => Tree::Sub(self.tree(d), self.tree(d)),
            4 | 5 => Tree::Mul(self.tree(d), self.tree(d)),
            6 => {
                // a / (1.5 + b b) or a / constant
                let den = if self.rng.below(2) == 0 {
                    let b = self.tree(d.min(2));
                    Rc::new(Tree::Add(
                        Rc::new(Tree::Const(1.5)),
                        Rc::new(Tree::Mul(b.clone(), b)),
                    ))
                } else {
                    Rc::new(Tree::Const([2.0, -4.0, 3.0, 0.25][self.rng.below(4)]))
                };
                Tree::Div(self.tree(d), den)
            }
            7 => Tree::Neg(self.tree(d)),
            8 => {
                let b = self.tree(d.min(2));
                Tree::Sqrt(Rc::new(Tree::Add(
                    Rc::new(Tree::Const(1.0)),
                    Rc::new(Tree::Mul(b.clone(), b)),
                )))
            }
            9 => Tree::Sin(self.tree(d.min(2))),
            10 => Tree::Cos(self.tree(d.min(2))),
            _ => {
                // k1 sin(u)^2 + k2 cos(u)^2 (+ or - rest), in assorted shapes
                let u = self.tree(1);
                let s = Rc::new(Tree::Sin(u.clone()));
                let c = Rc::new(Tree::Cos(u));
                let k1 = self.leaf();
                let k2 = if self.rng.below(2) == 0 {
                    k1.clone()
                } else {
                    self.leaf()
                };
                let ss = Rc::new(Tree::Mul(s.clone(), s.clone()));
                let cc = Rc::new(Tree::Mul(c.clone(), c));
                let ts = match self.rng.below(3) {
                    0 => Rc::new(Tree::Mul(k1, ss)),
                    1 => Rc::new(Tree::Mul(Rc::new(Tree::Mul(k1, s.clone())), s)),
                    _ => ss,
                };
                let tc = Rc::new(Tree::Mul(k2, cc));
                let rest = self.tree(d.min(1));
                match self.rng.below(4) {
                    0 => Tree::Add(ts, tc),
                    1 => Tree::Add(Rc::new(Tree::Add(rest, ts)), tc),
                    2 => Tree::Add(tc, Rc::new(Tree::Sub(ts, rest))),
                    _ => Tree::Sub(rest, Rc::new(Tree::Sub(tc, ts))),
                }
            }
        };
        let t = Rc::new(t);
        if self.rng.below(3) == 0 {
            self.pool.push(t.clone());
            if self.pool.len() > 24 {
                self.pool.remove(0);
            }
        }
        t
    }
}

#[test]
fn random_trees_match_recursive_evaluation() {
    let mut tg = TreeGen {
        rng: Rng::new(0x9e37_79b9_7f4a_7c15),
        pool: Vec::new(),
    };
    let mut checked = 0;
    for _ in 0..400 {
        let mut g = Graph::new();
        let trees: Vec<Rc<Tree>> = (0..5).map(|_| tg.tree(5)).collect();
        let outs: Vec<ExprId> = trees.iter().map(|t| t.build(&mut g)).collect();
        for _ in 0..3 {
            let x: Vec<f64> = (0..4).map(|_| tg.rng.range(-2.0, 2.0)).collect();
            // Inputs never created in this graph are not in g.inputs(): map by name.
            let xs: Vec<f64> = g
                .inputs()
                .iter()
                .map(|n| x[NAMES.iter().position(|m| m == n).unwrap()])
                .collect();
            let got = g.eval(&outs, &xs);
            for (t, v) in trees.iter().zip(got) {
                let (want, scale) = t.eval(&x);
                assert!(
                    (v - want).abs() <= 1e-12 * scale.max(1e-300),
                    "graph {v} vs tree {want} (scale {scale})"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 400 * 5 * 3);
}

// ---- emitted code, run by an interpreter of its syntax ---------------------------------------

/// Runs emitted statements (`let`s, `out[k] = ...;` assignments, section markers) by walking
/// their syn syntax tree, and counts the operations written in them.
struct Mini {
    inputs: HashMap<String, f64>,
    env: HashMap<String, f64>,
    out: HashMap<usize, f64>,
    ops: OpCount,
    lets: usize,
}

impl Mini {
    fn new(g: &Graph, x: &[f64]) -> Self {
        let inputs = g
            .inputs()
            .iter()
            .zip(x)
            .map(|(n, v)| (n.parse::<TokenStream>().unwrap().to_string(), *v))
            .collect();
        Mini {
            inputs,
            env: HashMap::new(),
            out: HashMap::new(),
            ops: OpCount::default(),
            lets: 0,
        }
    }

    fn run(&mut self, stmts: &TokenStream) {
        let block: syn::Block = syn::parse2(quote!({ #stmts })).expect("emitted code parses");
        for stmt in &block.stmts {
            match stmt {
                syn::Stmt::Local(local) if matches!(local.pat, syn::Pat::Tuple(_)) => {
                    // let (s, c) = libm::sincos(x);
                    let syn::Pat::Tuple(t) = &local.pat else {
                        unreachable!()
                    };
                    let init = &local.init.as_ref().unwrap().expr;
                    let syn::Expr::Call(c) = &**init else {
                        panic!("tuple let of a call")
                    };
                    let syn::Expr::Path(f) = &*c.func else {
                        panic!("callee")
                    };
                    assert_eq!(f.path.segments.last().unwrap().ident, "sincos");
                    let arg = self.eval(&c.args[0]);
                    let (sv, cv) = libm::sincos(arg);
                    self.ops.sin_cos += 2;
                    for (pat, v) in t.elems.iter().zip([sv, cv]) {
                        let syn::Pat::Ident(p) = pat else {
                            panic!("tuple element")
                        };
                        assert!(self.env.insert(p.ident.to_string(), v).is_none());
                        self.lets += 1;
                    }
                }
                syn::Stmt::Local(local) => {
                    let syn::Pat::Ident(p) = &local.pat else {
                        panic!("let pattern")
                    };
                    let v = self.eval(&local.init.as_ref().unwrap().expr);
                    let name = p.ident.to_string();
                    assert!(self.env.insert(name, v).is_none(), "let rebinds a name");
                    self.lets += 1;
                }
                syn::Stmt::Macro(m) => {
                    assert!(m.mac.path.is_ident(SECTION_MACRO));
                }
                syn::Stmt::Expr(syn::Expr::Assign(a), Some(_)) => {
                    let v = self.eval(&a.right);
                    let syn::Expr::Index(ix) = &*a.left else {
                        panic!("target")
                    };
                    let k = match &*ix.index {
                        syn::Expr::Lit(syn::ExprLit {
                            lit: syn::Lit::Int(i),
                            ..
                        }) => i.base10_parse::<usize>().unwrap(),
                        _ => panic!("target index"),
                    };
                    self.out.insert(k, v);
                }
                _ => panic!("unexpected statement"),
            }
        }
    }

    fn eval(&mut self, e: &syn::Expr) -> f64 {
        match e {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Float(f),
                ..
            }) => {
                assert!(f.suffix().is_empty() || f.suffix() == "f64");
                f.base10_parse::<f64>().unwrap()
            }
            syn::Expr::Path(p) => {
                let text = quote!(#p).to_string();
                match text.as_str() {
                    "f64 :: NAN" => f64::NAN,
                    "f64 :: INFINITY" => f64::INFINITY,
                    "f64 :: NEG_INFINITY" => f64::NEG_INFINITY,
                    _ => *self
                        .env
                        .get(&text)
                        .unwrap_or_else(|| panic!("unbound {text}")),
                }
            }
            syn::Expr::Index(_) | syn::Expr::Field(_) => {
                let text = quote!(#e).to_string();
                *self
                    .inputs
                    .get(&text)
                    .unwrap_or_else(|| panic!("no input {text}"))
            }
            syn::Expr::Paren(p) => self.eval(&p.expr),
            syn::Expr::Unary(u) => {
                assert!(matches!(u.op, syn::UnOp::Neg(_)));
                let v = self.eval(&u.expr);
                let literal = match &*u.expr {
                    syn::Expr::Lit(_) => true,
                    syn::Expr::Path(p) => p.path.segments[0].ident == "f64",
                    _ => false,
                };
                if !literal {
                    self.ops.neg += 1;
                }
                -v
            }
            syn::Expr::Binary(b) => {
                let (l, r) = (self.eval(&b.left), self.eval(&b.right));
                match b.op {
                    syn::BinOp::Add(_) => {
                        self.ops.add += 1;
                        l + r
                    }
                    syn::BinOp::Sub(_) => {
                        self.ops.add += 1;
                        l - r
                    }
                    syn::BinOp::Mul(_) => {
                        self.ops.mul += 1;
                        l * r
                    }
                    syn::BinOp::Div(_) => {
                        self.ops.div += 1;
                        l / r
                    }
                    _ => panic!("operator"),
                }
            }
            syn::Expr::Call(c) => {
                assert_eq!(c.args.len(), 1);
                let arg = self.eval(&c.args[0]);
                let syn::Expr::Path(p) = &*c.func else {
                    panic!("callee")
                };
                match p.path.segments.last().unwrap().ident.to_string().as_str() {
                    "sin" => {
                        self.ops.sin_cos += 1;
                        libm::sin(arg)
                    }
                    "cos" => {
                        self.ops.sin_cos += 1;
                        libm::cos(arg)
                    }
                    "sqrt" => {
                        self.ops.sqrt += 1;
                        libm::sqrt(arg)
                    }
                    f => panic!("function {f}"),
                }
            }
            _ => panic!("unexpected expression {}", quote!(#e)),
        }
    }
}

fn targets(n: usize) -> Vec<TokenStream> {
    (0..n)
        .map(|i| {
            let i = proc_macro2::Literal::usize_unsuffixed(i);
            quote!(out[#i])
        })
        .collect()
}

fn pairs(outs: &[ExprId]) -> Vec<(ExprId, TokenStream)> {
    outs.iter().copied().zip(targets(outs.len())).collect()
}

/// Nodes (not constants or inputs) used at least twice among the outputs, or sin/cos.
fn expected_lets(g: &Graph, outs: &[ExprId]) -> usize {
    let reach = g.reachable(outs);
    let mut uses = vec![0; g.len()];
    for &o in outs {
        uses[o.index()] += 1;
    }
    for i in (0..g.len()).filter(|&i| reach[i]) {
        for op in g.nodes[i].operands() {
            uses[op.index()] += 1;
        }
    }
    (0..g.len())
        .filter(|&i| reach[i])
        .filter(|&i| match g.nodes[i] {
            Node::Const(_) | Node::Input(_) => false,
            Node::Sin(_) | Node::Cos(_) => true,
            _ => uses[i] >= 2,
        })
        .count()
}

#[test]
fn emitted_code_of_random_graphs_runs_bit_identically() {
    let mut tg = TreeGen {
        rng: Rng::new(0x2545_f491_4f6c_dd1d),
        pool: Vec::new(),
    };
    for _ in 0..200 {
        let mut g = Graph::new();
        let outs: Vec<ExprId> = (0..6).map(|_| tg.tree(5).build(&mut g)).collect();
        let code = Emitter::new().emit_assignments(&g, &pairs(&outs));
        let x: Vec<f64> = (0..g.inputs().len())
            .map(|_| tg.rng.range(-2.0, 2.0))
            .collect();
        let want = g.eval(&outs, &x);
        let mut mini = Mini::new(&g, &x);
        mini.run(&code);
        for (k, w) in want.iter().enumerate() {
            assert_eq!(mini.out[&k].to_bits(), w.to_bits(), "output {k}: {code}");
        }
        // What is written is what is counted, and shared nodes are let-bound exactly once.
        assert_eq!(mini.ops, g.op_count(&outs), "{code}");
        assert_eq!(mini.lets, expected_lets(&g, &outs), "{code}");
    }
}

/// The small graph of the emission tests: a planar 2R arm's end-effector position.
fn planar_2r() -> (Graph, Vec<ExprId>) {
    let mut g = Graph::new();
    let q1 = g.input("q[0]");
    let q2 = g.input("q[1]");
    let s1 = g.sin(q1);
    let c1 = g.cos(q1);
    g.set_name(s1, "s1");
    g.set_name(c1, "c1");
    let q12 = g.add(q1, q2);
    let s12 = g.sin(q12);
    let c12 = g.cos(q12);
    g.set_name(s12, "s12");
    g.set_name(c12, "c12");
    let l1 = g.constant(0.4318);
    let l2 = g.constant(0.4331);
    let a = g.mul(l1, c1);
    let b = g.mul(l2, c12);
    let x = g.add(a, b);
    let a = g.mul(l1, s1);
    let b = g.mul(l2, s12);
    let y = g.add(a, b);
    // Jacobian, column 1 = (-y, x), column 2 = (-l2 s12, l2 c12)
    let ny = g.neg(y);
    let l2s12 = g.mul(l2, s12);
    let nl2s12 = g.neg(l2s12);
    let l2c12 = g.mul(l2, c12);
    let zero = g.zero();
    (g, vec![x, y, ny, x, nl2s12, l2c12, zero])
}

#[test]
fn emitted_code_of_a_small_graph() {
    let (g, outs) = planar_2r();
    let mut em = Emitter::new();
    let body = em.emit_section(&g, "Planar 2R", &pairs(&outs));
    let src = format_source(quote! {
        pub fn fk(q: &[f64; 2], out: &mut [f64; 7]) { #body }
    })
    .unwrap();
    let expected = "\
pub fn fk(q: &[f64; 2], out: &mut [f64; 7]) {
    // Planar 2R
    let (s1, c1) = libm::sincos(q[0]);
    let t0 = q[0] + q[1];
    let (s12, c12) = libm::sincos(t0);
    let t1 = 0.4331 * c12;
    let t2 = 0.4318 * c1 + t1;
    let t3 = 0.4331 * s12;
    let t4 = 0.4318 * s1 + t3;
    out[0] = t2;
    out[1] = t4;
    out[2] = -t4;
    out[3] = t2;
    out[4] = -t3;
    out[5] = t1;
    out[6] = 0.0;
}
";
    assert_eq!(src, expected);
    // q[0] + q[1] is bound because two trig calls use it, even without a name.
    assert_eq!(em.binding(outs[0]).unwrap().to_string(), "t2");
    assert_eq!(
        g.op_count(&outs).to_string(),
        "7 arithmetic (3 add, 4 mul, 0 div), 4 sin/cos, 0 sqrt, 2 neg"
    );
}

#[test]
fn a_named_negative_constant_flips_the_sum_it_enters() {
    let mut g = Graph::new();
    let a = g.input("q[0]");
    let x = g.input("q[1]");
    let k = g.constant(0.861795);
    let kx = g.mul(k, x);
    let sum = g.add(a, kx);
    let ka = g.mul(k, a);
    let kax = g.mul(ka, x);
    let sum2 = g.sub(a, kax);
    let diff = g.sub(a, k);
    let outs = [sum, sum2, diff];
    // Bit for bit what the literals compute: the interpreter runs the literal form.
    let x0 = [0.3, -1.7];
    let want = g.eval(&outs, &x0);
    let mut mini = Mini::new(&g, &x0);
    mini.run(&Emitter::new().emit_assignments(&g, &pairs(&outs)));
    for (k, w) in want.iter().enumerate() {
        assert_eq!(mini.out[&k].to_bits(), w.to_bits());
    }
    let named = NamedConstant {
        name: "MXR3".to_owned(),
        value: -0.861795,
        label: Label::parameter("MXR3"),
        derived: None,
    };
    g.use_constant_names(&[named]);
    let body = Emitter::new().emit_assignments(&g, &pairs(&outs));
    // The named code, the constant written back as its value, runs bit-identically too.
    let back: TokenStream = body
        .to_string()
        .replace("MXR3", "(-0.861795)")
        .parse()
        .unwrap();
    let mut mini = Mini::new(&g, &x0);
    mini.run(&back);
    for (k, w) in want.iter().enumerate() {
        assert_eq!(mini.out[&k].to_bits(), w.to_bits(), "{back}");
    }
    let src = format_source(quote!(fn f() { #body })).unwrap();
    // `a + -MXR3 * x` is `a - MXR3 * x`, `a - -MXR3` is `a + MXR3`: the same IEEE operations
    // (negation is exact).
    assert!(src.contains("out[0] = q[0] - MXR3 * q[1];"), "{src}");
    assert!(src.contains("out[2] = q[0] + MXR3;"), "{src}");
    assert!(!src.contains("- -") && !src.contains("+ -"), "{src}");
}

#[test]
fn emission_is_deterministic() {
    let emit = || {
        let (g, outs) = planar_2r();
        let body = Emitter::new().emit_assignments(&g, &pairs(&outs));
        format_source(quote!(fn f() { #body })).unwrap()
    };
    assert_eq!(emit(), emit());
}

#[test]
fn sections_reuse_earlier_lets() {
    let (g, outs) = planar_2r();
    let (first, second) = outs.split_at(2);
    let mut em = Emitter::new();
    em.declare_outputs(&g, &outs);
    let mut body = em.emit_section(&g, "Position", &pairs(first));
    let second: Vec<(ExprId, TokenStream)> = second
        .iter()
        .zip(2usize..)
        .map(|(&e, i)| (e, targets(i + 1).pop().unwrap()))
        .collect();
    body.extend(em.emit_section(&g, "Jacobian", &second));
    let src = format_source(quote!(fn f() { #body })).unwrap();
    assert!(src.contains("    // Position\n    let (s1, c1)"), "{src}");
    assert!(src.contains(";\n\n    // Jacobian\n"), "{src}");
    // The second section refers to the position's temporaries by name.
    let y_name = em
        .binding(outs[1])
        .expect("y is bound: used by out[1] and out[2]");
    assert!(src.contains(&format!("out[2] = -{y_name};")), "{src}");
    // Nothing is computed twice: the ops written equal the ops counted.
    let (x, mut mini) = (vec![0.3, -1.1], Mini::new(&g, &[0.3, -1.1]));
    mini.run(&body);
    assert_eq!(mini.ops, g.op_count(&outs));
    let want = g.eval(&outs, &x);
    for (k, w) in want.iter().enumerate() {
        assert_eq!(mini.out[&k].to_bits(), w.to_bits());
    }
}

#[test]
fn declared_outputs_are_not_recomputed_in_later_sections() {
    let (mut g, x, y) = xy();
    let p = g.mul(x, y);
    let k = g.constant(3.0);
    let a = g.add(k, p); // p used once here ...
    let b = g.div(p, y); // ... and once in the second section
    let section = |em: &mut Emitter, g: &Graph| {
        let mut body = em.emit_section(g, "one", &[(a, quote!(out[0]))]);
        body.extend(em.emit_section(g, "two", &[(b, quote!(out[1]))]));
        let mut mini = Mini::new(g, &[1.0, 2.0]);
        mini.run(&body);
        mini.ops.arithmetic()
    };
    // emit_sections declares for itself.
    let mut em = Emitter::new();
    let body = em.emit_sections(
        &g,
        &[
            ("one", &[(a, quote!(out[0]))]),
            ("two", &[(b, quote!(out[1]))]),
        ],
    );
    let mut mini = Mini::new(&g, &[1.0, 2.0]);
    mini.run(&body);
    assert_eq!(mini.ops.arithmetic(), 3);
    assert_eq!(mini.out[&1], 1.0);
    // Without the declaration x*y is inlined in the first section and computed again.
    assert_eq!(section(&mut Emitter::new(), &g), 4);
    let mut em = Emitter::new();
    em.declare_outputs(&g, &[a, b]);
    assert_eq!(section(&mut em, &g), 3);
    assert_eq!(g.op_count(&[a, b]).arithmetic(), 3);
    let _ = &mut g;
}

#[test]
fn literals_round_trip_exactly() {
    let mut g = Graph::new();
    let vals = [
        0.4318,
        0.1,
        1.0 / 3.0,
        1e-300,
        5e-324,
        f64::MIN_POSITIVE,
        2.5e20,
        123_456_789.123_456_78,
        f64::MAX,
        -0.0203,
        -1e-17,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let outs: Vec<ExprId> = vals.iter().map(|&v| g.constant(v)).collect();
    let code = Emitter::new().emit_assignments(&g, &pairs(&outs));
    let mut mini = Mini::new(&g, &[]);
    mini.run(&code);
    for (k, v) in vals.iter().enumerate() {
        assert_eq!(mini.out[&k].to_bits(), v.to_bits(), "{code}");
    }
    assert!(code.to_string().contains("0.4318"));
    let text = format_source(quote!(fn f() { #code })).unwrap();
    assert!(text.contains("out[9] = -0.0203;"), "{text}");
}

#[test]
fn custom_function_paths_and_temp_prefix() {
    let (mut g, x, y) = xy();
    let s = g.sin(x);
    let c = g.cos(y);
    let p = g.add(s, c);
    let r = g.sqrt(p);
    let r2 = g.mul(r, r);
    let opts = EmitOptions {
        sin: quote!(f64::sin),
        cos: quote!(crate::math::cos),
        sqrt: quote!(my_sqrt),
        sincos: None,
        sincos_all: None,
        temp_prefix: "v".to_owned(),
    };
    let code = Emitter::with_options(opts).emit_assignments(&g, &[(r2, quote!(out[0]))]);
    let src = format_source(quote!(fn f() { #code })).unwrap();
    assert!(src.contains("let sin_q0 = f64::sin(q[0]);"), "{src}");
    assert!(
        src.contains("let cos_q1 = crate::math::cos(q[1]);"),
        "{src}"
    );
    assert!(src.contains("let v0 = my_sqrt(sin_q0 + cos_q1);"), "{src}");
    assert!(src.contains("out[0] = v0 * v0;"), "{src}");
}

#[test]
fn sin_and_cos_of_one_argument_share_a_sincos_call() {
    let (mut g, x, y) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let d = g.cos(y);
    let sc = g.mul(s, c);
    let e = g.add(sc, d);
    let code = Emitter::new().emit_assignments(&g, &[(e, quote!(out[0]))]);
    let src = format_source(quote!(fn f() { #code })).unwrap();
    assert!(
        src.contains("let (sin_q0, cos_q0) = libm::sincos(q[0]);"),
        "{src}"
    );
    assert!(src.contains("let cos_q1 = libm::cos(q[1]);"), "{src}");
    assert_eq!(src.matches("libm::sin(").count(), 0, "{src}");
}

#[test]
fn every_sine_and_cosine_of_a_section_comes_from_one_sincos_all_call() {
    let (mut g, x, y) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let d = g.cos(y);
    let xy = g.add(x, y);
    let s2 = g.sin(xy);
    let sc = g.mul(s, c);
    let e = g.add(sc, d);
    let e = g.add(e, s2);
    let opts = EmitOptions {
        sincos_all: Some(quote!(vjoint_kernel::sincos_all)),
        ..EmitOptions::default()
    };
    let code = Emitter::with_options(opts).emit_assignments(&g, &[(e, quote!(out[0]))]);
    let src = format_source(quote!(fn f() { #code })).unwrap();
    assert!(
        src.contains(
            "let [(sin_q0, cos_q0), (_, cos_q1), (t0, _)] = vjoint_kernel::sincos_all([\n"
        ) || src.contains(
            "let [(sin_q0, cos_q0), (_, cos_q1), (t0, _)] = vjoint_kernel::sincos_all([q[0], q[1], q[0] + q[1]]);"
        ),
        "{src}"
    );
    assert!(src.contains("// Sines and cosines"), "{src}");
    assert_eq!(src.matches("libm::").count(), 0, "{src}");
}

#[test]
fn name_hints_are_used_and_made_unique() {
    let (mut g, x, y) = xy();
    let a = g.mul(x, y);
    let b = g.add(x, y);
    g.set_name(a, "w");
    g.set_name(b, "w");
    let c = g.div(a, b);
    let code = Emitter::new().emit_assignments(&g, &[(c, quote!(out[0]))]);
    let src = format_source(quote!(fn f() { #code })).unwrap();
    assert!(src.contains("let w = q[0] * q[1];"), "{src}");
    assert!(src.contains("let w_2 = q[0] + q[1];"), "{src}");
    assert!(src.contains("out[0] = w / w_2;"), "{src}");
}

#[test]
fn parentheses_follow_the_graph() {
    let mut g = Graph::new();
    let [a, b, c, d] = ["a", "b", "c", "d"].map(|n| g.input(n));
    let ab = g.add(a, b);
    let cd = g.add(c, d);
    let s = g.add(ab, cd); // (a + b) + (c + d): the right sum keeps its parentheses
    let m = g.sub(a, cd); // a - (c + d)
    let p = g.mul(ab, c); // (a + b) * c
    let q = g.div(c, p); // c / ((a + b) * c)
    let n = g.neg(ab); // -(a + b)
    let outs = [s, m, q, n];
    let code = Emitter::new().emit_assignments(&g, &pairs(&outs));
    let src = format_source(quote!(fn f() { #code })).unwrap();
    assert!(src.contains("let t0 = a + b;"), "{src}");
    assert!(src.contains("let t1 = c + d;"), "{src}");
    assert!(src.contains("out[0] = t0 + t1;"), "{src}");
    assert!(src.contains("out[1] = a - t1;"), "{src}");
    assert!(src.contains("out[2] = c / (c * t0);"), "{src}");
    assert!(src.contains("out[3] = -t0;"), "{src}");
    // Inlined operands: parentheses exactly where the graph's association needs them.
    let mut h = Graph::new();
    let [a, b, c, d] = ["a", "b", "c", "d"].map(|n| h.input(n));
    let ab = h.add(a, b);
    let cmd = h.sub(c, d);
    let e1 = h.add(ab, cmd);
    let bmc = h.sub(b, c);
    let e2 = h.sub(a, bmc);
    let amb = h.sub(a, b);
    let cpd = h.add(c, d);
    let e3 = h.mul(amb, cpd);
    let bc = h.mul(b, c);
    let e4 = h.div(a, bc);
    let ac = h.mul(a, c);
    let e5 = h.div(ac, d);
    let bd = h.mul(b, d);
    let e6 = h.neg(bd);
    let outs = [e1, e2, e3, e4, e5, e6];
    let code = Emitter::new().emit_assignments(&h, &pairs(&outs));
    let src = format_source(quote!(fn f() { #code })).unwrap();
    let expected = "\
fn f() {
    out[0] = a + b + (c - d);
    out[1] = a - (b - c);
    out[2] = (a - b) * (c + d);
    out[3] = a / (b * c);
    out[4] = a * c / d;
    out[5] = -(b * d);
}
";
    assert_eq!(src, expected);
}

// ---- scale -----------------------------------------------------------------------------------

/// Forward kinematics and the geometric Jacobian of an `n`-joint modified-DH chain, built the
/// straightforward way (4x4 homogeneous products), on a fresh graph: the outputs (the rotation
/// and position rows of the pose, then one Jacobian column per joint).
fn naive_fk_jacobian(n: usize) -> (Graph, Vec<ExprId>) {
    let mut g = Graph::new();
    type M = [[ExprId; 4]; 4];
    let zero = g.zero();
    let one = g.one();
    let mut t: M = [[zero; 4]; 4];
    for (i, row) in t.iter_mut().enumerate() {
        row[i] = one;
    }
    let right = std::f64::consts::FRAC_PI_2;
    let alphas = [0.0, -right, 0.0, right, -right];
    let mut frames = Vec::new();
    for j in 0..n {
        let (sa, ca) = sin_cos_of_const_angle(alphas[j % 5]);
        let (sa, ca) = (g.constant(sa), g.constant(ca));
        let a = g.constant(0.1 * j as f64);
        let d = g.constant(0.05 * (j % 3) as f64);
        let q = g.input(&format!("q[{j}]"));
        let s = g.sin(q);
        let c = g.cos(q);
        g.set_name(s, &format!("s{}", j + 1));
        g.set_name(c, &format!("c{}", j + 1));
        // Craig: RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
        let ns = g.neg(s);
        let s_ca = g.mul(s, ca);
        let c_ca = g.mul(c, ca);
        let nsa = g.neg(sa);
        let s_sa = g.mul(s, sa);
        let c_sa = g.mul(c, sa);
        let nsa_d = g.mul(nsa, d);
        let ca_d = g.mul(ca, d);
        let a_local: M = [
            [c, ns, zero, a],
            [s_ca, c_ca, nsa, nsa_d],
            [s_sa, c_sa, ca, ca_d],
            [zero, zero, zero, one],
        ];
        let mut next = [[zero; 4]; 4];
        for r in 0..4 {
            for col in 0..4 {
                let terms: Vec<ExprId> = (0..4).map(|k| g.mul(t[r][k], a_local[k][col])).collect();
                next[r][col] = g.sum(&terms);
            }
        }
        t = next;
        frames.push(t);
    }
    let p = [t[0][3], t[1][3], t[2][3]];
    let mut outs: Vec<ExprId> = t[..3].iter().flatten().copied().collect();
    for f in &frames {
        let z = [f[0][2], f[1][2], f[2][2]];
        let r = [0, 1, 2].map(|i| g.sub(p[i], f[i][3]));
        let cross = |g: &mut Graph, i: usize, j: usize| {
            let a = g.mul(z[i], r[j]);
            let b = g.mul(z[j], r[i]);
            g.sub(a, b)
        };
        let jv = [
            cross(&mut g, 1, 2),
            cross(&mut g, 2, 0),
            cross(&mut g, 0, 1),
        ];
        outs.extend(jv);
        outs.extend(z);
    }
    (g, outs)
}

/// The naive FK + Jacobian grows linearly with the chain: once the first frames' zeros are used
/// up (n > 4), each further joint adds the same work (a 4x4 product and a Jacobian column,
/// about 40 operations and 60 graph nodes), so the increments from n to n + 1 stay flat up to
/// n = 12; quadratic growth would make them grow, expression swell multiply. Sizes, not
/// times: times are a benchmark's business (`examples/scaling.rs`). And the emitted 10-joint
/// code computes what the graph computes.
#[test]
fn naive_chain_grows_linearly() {
    let sizes: Vec<(usize, usize)> = (4..=12)
        .map(|n| {
            let (g, outs) = naive_fk_jacobian(n);
            assert_eq!(g.op_count(&outs).sin_cos, 2 * n);
            (g.op_count(&outs).arithmetic(), g.len())
        })
        .collect();
    eprintln!("naive FK + Jacobian, n = 4..=12, (arithmetic ops, graph nodes): {sizes:?}");
    // Increment k is from n = 4 + k to 5 + k.
    let ops_inc: Vec<usize> = sizes.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let node_inc: Vec<usize> = sizes.windows(2).map(|w| w[1].1 - w[0].1).collect();
    for (what, inc) in [("arithmetic ops", &ops_inc), ("graph nodes", &node_inc)] {
        // The increments of n = 5 -> 6 and 6 -> 7 set the per-joint cost.
        let base = inc[1].max(inc[2]) as f64;
        for (k, d) in inc.iter().enumerate().skip(3) {
            assert!(
                *d as f64 <= 1.25 * base,
                "{what}: joint {} adds {d}, the 6th and 7th added at most {base} ({inc:?})",
                k + 5
            );
        }
    }
    let (g, outs) = naive_fk_jacobian(10);
    let body = Emitter::new().emit_section(&g, "Forward kinematics and Jacobian", &pairs(&outs));
    let src =
        format_source(quote!(pub fn fk(q: &[f64; 10], out: &mut [f64; 72]) { #body })).unwrap();
    eprintln!(
        "10 joints: {}; {} nodes, {} lines",
        g.op_count(&outs),
        g.len(),
        src.lines().count()
    );
    // And the emitted code computes what the graph computes.
    let x: Vec<f64> = (0..10).map(|i| 0.1 * i as f64 - 0.4).collect();
    let mut mini = Mini::new(&g, &x);
    mini.run(&body);
    let want = g.eval(&outs, &x);
    for (k, w) in want.iter().enumerate() {
        assert_eq!(mini.out[&k].to_bits(), w.to_bits());
    }
}

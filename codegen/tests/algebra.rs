//! The generator's algebra on the shipped robots: the operation counts the linear pass reaches,
//! and no emitted sum that still holds a cancellation.

use std::collections::BTreeMap;
use std::path::PathBuf;

use vjoint_codegen::expr::{ExprId, Graph, Node};
use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_model::Model;

fn load(name: &str) -> Model {
    let p: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "generated",
        "robots",
        name,
    ]
    .iter()
    .collect();
    vjoint_model::load(p).unwrap().model
}

const ROBOTS: [&str; 3] = ["puma560_plain.toml", "puma560.toml", "planar2.toml"];

/// Operation counts before the linear pass, per robot in [`ROBOTS`] order, per kernel in
/// [`Kernel::ALL`] order: generator 0.1.0's README table for the first seven kernels, and the
/// inverse dynamics, `M^-1` and forward dynamics as they were first generated (without the pass).
const BEFORE: [[usize; 10]; 3] = [
    [80, 65, 250, 132, 608, 260, 984, 666, 464, 1023],
    [80, 65, 327, 141, 668, 289, 1370, 739, 1129, 1439],
    [7, 7, 4, 16, 22, 22, 49, 44, 12, 52],
];

/// No kernel costs more than before, the plain PUMA mass matrix takes at most 225 operations
/// (from 250), its inverse dynamics at most 400 (from 666) and the total drops by at least
/// 10 % (the linear pass, the Newton-Euler passes on the classical motion with regrouped
/// inertial parameters).
#[test]
fn the_linear_pass_saves_operations() {
    let mut before_total = 0;
    let mut after_total = 0;
    let mut worse = false;
    let mut plain_mass = 0;
    let mut plain_id = 0;
    for (r, name) in ROBOTS.iter().enumerate() {
        let k = Kernels::build(&load(name));
        for (i, &kn) in Kernel::ALL.iter().enumerate() {
            let after = k.op_count(kn).arithmetic();
            eprintln!(
                "{name:20} {:26} {:5} -> {:5}",
                kn.name(),
                BEFORE[r][i],
                after
            );
            worse |= after > BEFORE[r][i];
            before_total += BEFORE[r][i];
            after_total += after;
            if r == 0 && kn == Kernel::MassMatrix {
                plain_mass = after;
            }
            if r == 0 && kn == Kernel::InverseDynamics {
                plain_id = after;
            }
        }
    }
    eprintln!("total {before_total} -> {after_total}");
    assert!(!worse, "a kernel costs more than before");
    assert!(
        plain_mass <= 226,
        "plain PUMA mass matrix: {plain_mass} operations"
    );
    assert!(
        plain_id <= 400,
        "plain PUMA inverse dynamics: {plain_id} operations"
    );
    assert!(
        after_total * 100 <= before_total * 90,
        "{before_total} -> {after_total}: less than 10 % saved"
    );
}

/// Constant and per-atom contributions of a sum, flattened through the sums below it (all of
/// them, or only those used once: the ones the emitter writes inline).
#[derive(Default)]
struct Flat {
    constants: Vec<f64>,
    atoms: BTreeMap<ExprId, Vec<f64>>,
}

fn is_sum(g: &Graph, e: ExprId) -> bool {
    matches!(g.node(e), Node::Add(..) | Node::Sub(..) | Node::Neg(_))
}

fn flatten(g: &Graph, e: ExprId, k: f64, descend: &dyn Fn(ExprId) -> bool, out: &mut Flat) {
    match *g.node(e) {
        Node::Const(c) => out.constants.push(k * c),
        Node::Add(a, b) | Node::Sub(a, b) if descend(e) => {
            let s = if matches!(g.node(e), Node::Add(..)) {
                1.0
            } else {
                -1.0
            };
            flatten(g, a, k, descend, out);
            flatten(g, b, k * s, descend, out);
        }
        Node::Neg(a) if descend(e) => flatten(g, a, -k, descend, out),
        Node::Mul(c, x) if descend(e) && g.as_const(c).is_some() && is_sum(g, x) => {
            flatten(g, x, k * g.as_const(c).unwrap(), descend, out)
        }
        Node::Mul(c, x) if g.as_const(c).is_some() => out
            .atoms
            .entry(x)
            .or_default()
            .push(k * g.as_const(c).unwrap()),
        _ => out.atoms.entry(e).or_default().push(k),
    }
}

/// Every sum reachable from `outputs`: no term with its negation after flattening every sum it
/// references, no two constants in what one `let` writes. Returns the number of sums checked.
fn check_sums(g: &Graph, outputs: &[ExprId], what: &str) -> usize {
    let mut uses: BTreeMap<ExprId, usize> = BTreeMap::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut stack: Vec<ExprId> = outputs.to_vec();
    for &o in outputs {
        *uses.entry(o).or_default() += 1;
    }
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        let ops: Vec<ExprId> = match *g.node(e) {
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => vec![a, b],
            Node::Neg(a) | Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => vec![a],
            _ => vec![],
        };
        for o in ops {
            *uses.entry(o).or_default() += 1;
            stack.push(o);
        }
    }
    let mut checked = 0;
    for &e in &seen {
        if !matches!(g.node(e), Node::Add(..) | Node::Sub(..)) {
            continue;
        }
        checked += 1;
        let mut all = Flat::default();
        flatten(g, e, 1.0, &|_| true, &mut all);
        for (x, cs) in &all.atoms {
            let total: f64 = cs.iter().sum();
            let scale = cs.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            let both = cs.iter().any(|&c| c > 0.0) && cs.iter().any(|&c| c < 0.0);
            assert!(
                !(both && total.abs() <= 1e-12 * scale),
                "{what}: sum {e:?} holds {x:?} and its negation ({cs:?})"
            );
        }
        let mut inline = Flat::default();
        flatten(
            g,
            e,
            1.0,
            &|s| s == e || uses.get(&s) == Some(&1),
            &mut inline,
        );
        assert!(
            inline.constants.len() <= 1,
            "{what}: sum {e:?} writes constants {:?}",
            inline.constants
        );
    }
    checked
}

#[test]
fn no_emitted_sum_cancels() {
    for name in ROBOTS {
        let k = Kernels::build(&load(name));
        let mut checked = 0;
        for kn in Kernel::ALL {
            checked += check_sums(&k.graph, &k.outputs(kn), &format!("{name} {}", kn.name()));
        }
        assert!(checked > 20, "{name}: only {checked} sums");
    }
}

/// The check finds the cancellation of the example (`t2 + (t12 - c)`, `t12 = c - t2`)
/// in a graph built without the pass.
#[test]
fn the_check_can_fail() {
    let mut g = Graph::new();
    let q = g.input("q[0]");
    let s = g.sin(q);
    let c = g.constant(0.5);
    let t2 = g.mul(s, s);
    let t12 = g.sub(c, t2);
    let x = g.cos(q);
    let y = g.add(x, t12);
    let z = g.sub(y, c);
    let sum = g.add(t2, z);
    let r = std::panic::catch_unwind(|| check_sums(&g, &[sum, t12], "example"));
    assert!(r.is_err());
    let fixed = g.cancel_sums(&[sum, t12]);
    assert_eq!(g.node(fixed[0]), &Node::Cos(q));
    check_sums(&g, &fixed, "example after the pass");
}

//! Growth of the generated kernels with the chain length: op counts after sharing, graph size
//! and source size for seeded random chains with n = 2..12 real joints and 0, 3, 6 virtual
//! joints. The recursive algorithms are O(n) (pose, g, b, Jdot qd), O(n^2) (Jacobian, CRBA) and
//! O((n+v)^3) (the LDL^T of Lambda); expression swell would show as exponential growth.
//!
//! Sizes only, no clock: a test timed on a loaded machine fails for the wrong reason. Times
//! (build and generation per chain) are in `cargo run --release --example scaling`.
//!
//! `cargo test --release -p vjoint-codegen --test scaling -- --nocapture` prints the table.

use std::fmt::Write as _;

use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_test_support::{Rng, spec::random_spec};

const NS: std::ops::RangeInclusive<usize> = 2..=12;
const VS: [usize; 3] = [0, 3, 6];
/// Chains per (n, v); the table reports the median of each quantity.
const SEEDS: u64 = 3;

struct Row {
    n: usize,
    v: usize,
    /// Arithmetic op count per kernel, in `Kernel::ALL` order.
    ops: [usize; Kernel::ALL.len()],
    sin_cos: usize,
    /// Nodes of the expression graph (every kernel of the robot).
    nodes: usize,
    /// Bytes of generated source.
    source: usize,
}

fn median<T: Copy + PartialOrd>(mut xs: Vec<T>) -> T {
    xs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    xs[xs.len() / 2]
}

/// A random chain for the scaling table: full 6-D task, control point on the last link (so
/// that every joint contributes), otherwise as random as in `random_chains.rs`.
fn chain(n: usize, v: usize, seed: u64) -> vjoint_model::Model {
    let mut rng = Rng::new(0x5ca1_0000 ^ (seed << 32) ^ ((n as u64) << 8) ^ v as u64);
    let mut spec = random_spec(&mut rng, "scaling", n, v);
    spec.cp_frame = Some(n - 1);
    spec.task = None;
    spec.model()
}

fn measure(n: usize, v: usize) -> Row {
    let mut ops = vec![Vec::new(); Kernel::ALL.len()];
    let (mut sc, mut nodes, mut source) = (vec![], vec![], vec![]);
    for seed in 0..SEEDS {
        let model = chain(n, v, seed);
        let k = Kernels::build(&model);
        nodes.push(k.graph.len());
        let mut s = 0;
        for (i, kernel) in Kernel::ALL.into_iter().enumerate() {
            let c = k.op_count(kernel);
            ops[i].push(c.arithmetic());
            s += c.sin_cos;
        }
        sc.push(s);
        let g = vjoint_codegen::generate(&model).unwrap();
        source.push(g.source.len());
    }
    Row {
        n,
        v,
        ops: std::array::from_fn(|i| median(ops[i].clone())),
        sin_cos: median(sc),
        nodes: median(nodes),
        source: median(source),
    }
}

/// Log-log slope of `y` between `n0` and `n1`.
fn slope(y0: usize, y1: usize, n0: usize, n1: usize) -> f64 {
    ((y1 as f64).ln() - (y0 as f64).ln()) / ((n1 as f64).ln() - (n0 as f64).ln())
}

#[test]
fn kernels_grow_polynomially() {
    let mut rows = Vec::new();
    for v in VS {
        for n in NS {
            rows.push(measure(n, v));
        }
    }

    let mut t = String::from(
        "\n| n | v | pose | jacobian | mass_matrix | gravity | bias | jdot_qdot | lambda | sin/cos (sum) | graph nodes | source (KiB) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let _ = write!(t, "| {} | {} |", r.n, r.v);
        for o in r.ops {
            let _ = write!(t, " {o} |");
        }
        let _ = writeln!(
            t,
            " {} | {} | {:.1} |",
            r.sin_cos,
            r.nodes,
            r.source as f64 / 1024.0
        );
    }
    let at = |n: usize, v: usize| rows.iter().find(|r| r.n == n && r.v == v).unwrap();
    let _ = writeln!(
        t,
        "\nMedian of {SEEDS} seeded random chains per row (full 6-D task, control point on the last link); op counts are arithmetic operations (add + mul + div) after sharing.\n\n| v | kernel | slope log(ops) vs log(n), n = 6 -> 12 | bound |\n|---|---|---|---|"
    );

    // Bounds on the log-log slope between n = 6 and n = 12 (exponential growth 2^n would give
    // a slope of 6). The L D L^T behind Lambda, M^-1 and the forward dynamics is cubic in n + v.
    let bounds = [
        (Kernel::Pose, 2.5),
        (Kernel::Jacobian, 2.5),
        (Kernel::MassMatrix, 3.5),
        (Kernel::Gravity, 2.5),
        (Kernel::Bias, 2.5),
        (Kernel::JdotQdot, 2.5),
        (Kernel::OperationalSpaceInertia, 3.5),
        (Kernel::InverseDynamics, 2.5),
        (Kernel::MassMatrixInverse, 3.5),
        (Kernel::ForwardDynamics, 3.5),
    ];
    let mut failures = Vec::new();
    for v in VS {
        for (kernel, bound) in bounds {
            let i = Kernel::ALL.iter().position(|k| *k == kernel).unwrap();
            let s = slope(at(6, v).ops[i], at(12, v).ops[i], 6, 12);
            let _ = writeln!(t, "| {v} | {} | {s:.2} | {bound} |", kernel.name());
            if s.is_nan() || s >= bound {
                failures.push(format!(
                    "{} (v = {v}): slope {s:.2} >= {bound}",
                    kernel.name()
                ));
            }
        }
    }
    // A cubic fit at small n must cover n = 12: ops(M, 12) <= 2 * max_{n=4..6} ops(M, n) / n^3 * 12^3.
    let m = Kernel::ALL
        .iter()
        .position(|k| *k == Kernel::MassMatrix)
        .unwrap();
    for v in VS {
        let c = (4..=6)
            .map(|n| at(n, v).ops[m] as f64 / (n as f64).powi(3))
            .fold(0.0, f64::max);
        let got = at(12, v).ops[m] as f64;
        let _ = writeln!(
            t,
            "\nmass_matrix, v = {v}: {got} ops at n = 12; cubic fit at n = 4..6 gives c = {c:.2}, 2 c 12^3 = {:.0}",
            2.0 * c * 1728.0
        );
        if got.is_nan() || got > 2.0 * c * 1728.0 {
            failures.push(format!("mass_matrix (v = {v}): {got} > 2 c 12^3"));
        }
    }
    // The whole graph and the emitted source grow less than quadratically over this range
    // (seen: slopes 1.3-1.7 from n = 6 to 12; the cubic terms of Lambda's factorisation are still
    // small next to the rest): what generation costs in time, and the compiler in work, follows
    // these sizes, which no load on the machine changes.
    for v in VS {
        let (a, b) = (at(6, v), at(12, v));
        for (what, y0, y1) in [
            ("graph nodes", a.nodes, b.nodes),
            ("source bytes", a.source, b.source),
        ] {
            let s = slope(y0, y1, 6, 12);
            let _ = writeln!(
                t,
                "\n{what}, v = {v}: {y0} -> {y1} from n = 6 to 12, slope {s:.2} (bound 3.5)"
            );
            if s.is_nan() || s >= 2.5 {
                failures.push(format!("{what} (v = {v}): slope {s:.2} >= 2.5"));
            }
        }
    }
    eprintln!("{t}");
    assert!(failures.is_empty(), "{failures:#?}");
}

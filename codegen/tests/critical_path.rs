//! The latency-weighted critical path of every shipped spec's kernels and steps
//! (`Graph::critical_path`), checked against a second algorithm: a memoised depth-first search
//! from the outputs. `cargo test --release -p vjoint-codegen --test critical_path -- --nocapture`
//! prints the table BENCHMARKS.md quotes (round eight).

use std::collections::HashMap;

use vjoint_codegen::expr::{ExprId, Graph, Latency};
use vjoint_codegen::sym::{Kernel, Kernels, Steps};

/// Longest path to `e` by recursion (inputs ready at 0).
fn depth(g: &Graph, e: ExprId, lat: &Latency, memo: &mut HashMap<ExprId, u32>) -> u32 {
    if let Some(&d) = memo.get(&e) {
        return d;
    }
    let node = *g.node(e);
    let own = lat.of(&node);
    let below = node
        .operands()
        .map(|o| depth(g, o, lat, memo))
        .max()
        .unwrap_or(0);
    memo.insert(e, below + own);
    below + own
}

fn both(g: &Graph, outputs: &[ExprId], lat: &Latency) -> u32 {
    let fast = g.critical_path(outputs, lat, &|_| 0);
    let mut memo = HashMap::new();
    let slow = outputs
        .iter()
        .map(|&o| depth(g, o, lat, &mut memo))
        .max()
        .unwrap_or(0);
    assert_eq!(fast, slow);
    fast
}

#[test]
fn critical_paths_agree_with_a_depth_first_search() {
    let lat = Latency::default();
    for name in [
        "puma560_plain",
        "puma560",
        "ur5e_plain",
        "panda_plain",
        "planar2",
    ] {
        let checked = vjoint_model::load(format!("../generated/robots/{name}.toml")).unwrap();
        let model = &checked.model;
        let mut k = Kernels::build(model);
        for kn in Kernel::ALL {
            let o = k.outputs(kn);
            let cp = both(&k.graph, &o, &lat);
            println!(
                "{name} {kn:?}: {} ops, critical path {cp} cycles",
                k.graph.op_count(&o).arithmetic()
            );
        }
        let steps = Steps::build(&mut k, model);
        for (label, s) in [
            ("plain", Some(&steps.plain_step)),
            ("virtual", steps.virtual_step.as_ref()),
        ] {
            let Some(s) = s else { continue };
            let (p1, p2) = (
                both(&k.graph, &s.phase1(), &lat),
                both(&k.graph, &s.phase2(), &lat),
            );
            let ops = k.graph.op_count(&s.outputs()).arithmetic();
            println!(
                "{name} {label} step: {ops} ops, critical path phase 1 {p1}, phase 2 {p2} cycles"
            );
            // A chain is never longer than all the work in sequence.
            assert!(p1.max(p2) as usize <= 40 * ops);
        }
    }
}

//! Numeric evaluation of the graph (the reference semantics of the symbolic stage).

use super::{ExprId, Graph, Node};

impl Graph {
    /// Which nodes the `outputs` depend on (including the outputs themselves), indexed by node.
    pub(crate) fn reachable(&self, outputs: &[ExprId]) -> Vec<bool> {
        let mut seen = vec![false; self.nodes.len()];
        let mut top = 0;
        for &o in outputs {
            seen[o.index()] = true;
            top = top.max(o.index() + 1);
        }
        // Operands are older than their users: one backward sweep marks everything.
        for i in (0..top).rev() {
            if seen[i] {
                for op in self.nodes[i].operands() {
                    seen[op.index()] = true;
                }
            }
        }
        seen
    }

    /// Evaluate `outputs` numerically, `inputs[i]` being the value of input `i` (the order of
    /// [`Graph::inputs`]). Every node the outputs depend on is evaluated once, in node order,
    /// with plain `f64` arithmetic and `libm::{sqrt, sin, cos}` (the functions the generated code
    /// calls by default), so the result is bit-identical to the emitted code's.
    ///
    /// # Panics
    /// If an output depends on an input `i >= inputs.len()`.
    pub fn eval(&self, outputs: &[ExprId], inputs: &[f64]) -> Vec<f64> {
        let seen = self.reachable(outputs);
        let mut value = vec![0.0; seen.len()];
        for (i, _) in seen.iter().enumerate().filter(|(_, s)| **s) {
            let v = |e: ExprId| value[e.index()];
            value[i] = match self.nodes[i] {
                Node::Const(c) => c,
                Node::Input(k) => match inputs.get(k as usize) {
                    Some(&x) => x,
                    None => panic!(
                        "eval: no value for input {k} ({}): {} inputs given",
                        self.inputs[k as usize],
                        inputs.len()
                    ),
                },
                Node::Add(a, b) => v(a) + v(b),
                Node::Sub(a, b) => v(a) - v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Neg(a) => -v(a),
                Node::Sqrt(a) => libm::sqrt(v(a)),
                Node::Sin(a) => libm::sin(v(a)),
                Node::Cos(a) => libm::cos(v(a)),
            };
        }
        outputs.iter().map(|o| value[o.index()]).collect()
    }
}

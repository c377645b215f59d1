//! Operation counts after sharing.

use std::fmt;

use super::{ExprId, Graph, Node};

/// The operations needed to compute a set of outputs, each shared node counted once.
///
/// Counting follows the project's convention: every binary add, subtract, multiply or divide is
/// one arithmetic operation; a negation that folds into a subtraction is free (by the graph's
/// canonical form every negation does, except one that is itself an output or the argument of
/// `sqrt`: those are counted in [`OpCount::neg`]); `sin`, `cos` and `sqrt` are counted
/// separately. Constants and inputs cost nothing.
#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Square roots.
    pub sqrt: usize,
    /// Sines and cosines.
    pub sin_cos: usize,
    /// Negations that survive in the emitted code.
    pub neg: usize,
}

impl OpCount {
    /// `add + mul + div`.
    pub fn arithmetic(&self) -> usize {
        self.add + self.mul + self.div
    }
}

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} arithmetic ({} add, {} mul, {} div), {} sin/cos, {} sqrt",
            self.arithmetic(),
            self.add,
            self.mul,
            self.div,
            self.sin_cos,
            self.sqrt
        )?;
        if self.neg > 0 {
            write!(f, ", {} neg", self.neg)?;
        }
        Ok(())
    }
}

impl Graph {
    /// The operations needed to compute `outputs`, each node reachable from them counted once.
    /// This is exactly what [`Emitter`](super::Emitter) writes for these outputs in one section.
    pub fn op_count(&self, outputs: &[ExprId]) -> OpCount {
        let mut n = OpCount::default();
        for (i, _) in self
            .reachable(outputs)
            .iter()
            .enumerate()
            .filter(|(_, s)| **s)
        {
            match self.nodes[i] {
                Node::Const(_) | Node::Input(_) => {}
                Node::Add(..) | Node::Sub(..) => n.add += 1,
                Node::Mul(..) => n.mul += 1,
                Node::Div(..) => n.div += 1,
                Node::Neg(_) => n.neg += 1,
                Node::Sqrt(_) => n.sqrt += 1,
                Node::Sin(_) | Node::Cos(_) => n.sin_cos += 1,
            }
        }
        n
    }
}

/// Latencies in cycles for [`Graph::critical_path`]: AMD Zen 3's (`addsd`/`mulsd` 3, `divsd`
/// 13, `sqrtsd` 20) and about 40 for a sine or cosine of `sincos_all`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Latency {
    /// Add or subtract.
    pub add: u32,
    /// Multiply.
    pub mul: u32,
    /// Divide.
    pub div: u32,
    /// Square root.
    pub sqrt: u32,
    /// Sine or cosine.
    pub sin_cos: u32,
}

impl Latency {
    /// The latency of `node`'s own operation (0 for constants and inputs, 1 for a negation).
    pub fn of(&self, node: &Node) -> u32 {
        match *node {
            Node::Const(_) | Node::Input(_) => 0,
            Node::Add(..) | Node::Sub(..) => self.add,
            Node::Mul(..) => self.mul,
            Node::Div(..) => self.div,
            Node::Neg(_) => 1,
            Node::Sqrt(_) => self.sqrt,
            Node::Sin(_) | Node::Cos(_) => self.sin_cos,
        }
    }
}

impl Default for Latency {
    fn default() -> Self {
        Latency {
            add: 3,
            mul: 3,
            div: 13,
            sqrt: 20,
            sin_cos: 40,
        }
    }
}

impl Graph {
    /// The longest chain of dependent operations from the inputs (ready at `start` of the
    /// input's index, in cycles) to any of `outputs`, in cycles of `lat`: the time no schedule
    /// beats, however many execution units. A surviving negation costs one cycle.
    pub fn critical_path(
        &self,
        outputs: &[ExprId],
        lat: &Latency,
        start: &dyn Fn(u32) -> u32,
    ) -> u32 {
        let seen = self.reachable(outputs);
        let mut t = vec![0u32; self.nodes.len()];
        for (i, node) in self.nodes.iter().enumerate() {
            if !seen[i] {
                continue;
            }
            let ready = node.operands().map(|o| t[o.index()]).max().unwrap_or(0);
            let own = match *node {
                Node::Input(k) => start(k),
                _ => lat.of(node),
            };
            t[i] = ready + own;
        }
        outputs.iter().map(|o| t[o.index()]).max().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counted by hand: `sin(a) * b + c` is 40 + 3 + 3; `(b + c) / a` 3 + 13; an input
    /// starting late delays everything after it.
    #[test]
    fn the_longest_chain_is_counted() {
        let mut g = Graph::new();
        let (a, b, c) = (g.input("a"), g.input("b"), g.input("c"));
        let s = g.sin(a);
        let sb = g.mul(s, b);
        let x = g.add(sb, c);
        let bc = g.add(b, c);
        let y = g.div(bc, a);
        let lat = Latency::default();
        assert_eq!(g.critical_path(&[x], &lat, &|_| 0), 46);
        assert_eq!(g.critical_path(&[y], &lat, &|_| 0), 16);
        assert_eq!(g.critical_path(&[x, y], &lat, &|_| 0), 46);
        assert_eq!(
            g.critical_path(&[y], &lat, &|i| if i == 2 { 100 } else { 0 }),
            116
        );
        assert_eq!(g.critical_path(&[], &lat, &|_| 0), 0);
    }
}

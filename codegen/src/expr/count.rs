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

//! Fixed-size symbolic factorisations: `M = L D L^T` and the operational-space inertia
//! `Lambda = (J M^-1 J^T)^-1` (Khatib 1987) through it.
//!
//! Exact zeros of `M` (structural zeros of the robot: orthogonal base prismatic joints, axes
//! that do not couple) stay exact zeros in the graph, so the elimination skips their fill-in by
//! itself. Division by a constant pivot is a multiplication by its reciprocal; each symbolic
//! pivot is inverted once.
//!
//! The rows and columns of `M` may be taken in any elimination order
//! ([`operational_space_inertia_ordered`], [`permuted`]): tip first keeps the zeros of
//! `L^-T J^T` where the wrist's columns of `J` have no linear part. The pivots are returned in
//! chain order (pivot `k` is the one of chain joint `k`, whatever the order).
//!
//! Steps, with `L` unit lower triangular and `D` diagonal:
//! 1. `M = L D L^T` (the pivots `d_i` are returned so the kernel can check them);
//! 2. `Y = L^-1 J^T` by forward substitution ((n+v) x m);
//! 3. `A = J M^-1 J^T = Y^T D^-1 Y` (m x m, symmetric);
//! 4. `A = L_A D_A L_A^T`, `X = L_A^-1`, `Lambda = X^T D_A^-1 X`.

use crate::expr::{ExprId, Graph};

/// `L D L^T` of a symmetric matrix given by its upper triangle (`a[i][j]`, `i <= j`).
pub struct Ldl {
    /// Unit lower triangle: `l[i][k]` for `k < i`.
    pub l: Vec<Vec<ExprId>>,
    /// Pivots `d_i`.
    pub d: Vec<ExprId>,
    /// `1 / d_i`.
    pub inv_d: Vec<ExprId>,
}

fn reciprocal(g: &mut Graph, d: ExprId) -> ExprId {
    let one = g.one();
    match g.as_const(d) {
        Some(c) => g.reciprocal_constant(c),
        None => g.div(one, d),
    }
}

/// Symmetric entry from an upper-triangle store.
fn sym(a: &[Vec<ExprId>], i: usize, j: usize) -> ExprId {
    if i <= j { a[i][j] } else { a[j][i] }
}

impl Ldl {
    /// Factor `a` (upper triangle used).
    pub fn new(g: &mut Graph, a: &[Vec<ExprId>]) -> Ldl {
        let n = a.len();
        let mut l = vec![vec![g.zero(); n]; n];
        let mut d = vec![g.zero(); n];
        let mut inv_d = vec![g.zero(); n];
        // w[i][k] = l[i][k] d[k]
        let mut w = vec![vec![g.zero(); n]; n];
        for j in 0..n {
            let mut djj = sym(a, j, j);
            for k in 0..j {
                let t = g.mul(w[j][k], l[j][k]);
                djj = g.sub(djj, t);
            }
            d[j] = djj;
            inv_d[j] = reciprocal(g, djj);
            for i in j + 1..n {
                let mut s = sym(a, i, j);
                for k in 0..j {
                    let t = g.mul(w[i][k], l[j][k]);
                    s = g.sub(s, t);
                }
                w[i][j] = s;
                l[i][j] = g.mul(s, inv_d[j]);
            }
        }
        Ldl { l, d, inv_d }
    }

    /// `L^-1 B` for a dense `B` (rows = n), forward substitution.
    pub fn forward(&self, g: &mut Graph, b: &[Vec<ExprId>]) -> Vec<Vec<ExprId>> {
        let n = self.d.len();
        let cols = b.first().map_or(0, |r| r.len());
        let mut y = b.to_vec();
        for c in 0..cols {
            for i in 0..n {
                let mut s = b[i][c];
                for k in 0..i {
                    let t = g.mul(self.l[i][k], y[k][c]);
                    s = g.sub(s, t);
                }
                y[i][c] = s;
            }
        }
        y
    }
}

/// `Lambda` and everything needed to check it.
pub struct OperationalInertia {
    /// Pivots of `M` (must be > 0).
    pub mass_pivots: Vec<ExprId>,
    /// Pivots of `J M^-1 J^T` (must be clearly > 0: the task Jacobian has full rank).
    pub task_pivots: Vec<ExprId>,
    /// Diagonal of `J M^-1 J^T` (the scale for the pivot test).
    pub task_diagonal: Vec<ExprId>,
    /// `Lambda`, upper triangle.
    pub lambda: Vec<Vec<ExprId>>,
}

/// The upper triangle of a symmetric matrix (given by its upper triangle) with rows and
/// columns taken in `order`: entry `(i, j)` is `a[order[i]][order[j]]`.
pub fn permuted(a: &[Vec<ExprId>], order: &[usize]) -> Vec<Vec<ExprId>> {
    let n = order.len();
    (0..n)
        .map(|i| (0..n).map(|j| sym(a, order[i], order[j])).collect())
        .collect()
}

/// Candidate elimination orders for `M = L D L^T`: the chain's own (base first); reversed
/// (tip first, Featherstone's `L^T D L`, whose `L^-T J^T` keeps the zeros of a wrist's
/// columns with no linear part); and the first `lead` joints (virtual joints on the base,
/// whose block of `M` is constant) first, the rest tip first.
pub fn elimination_orders(n: usize, lead: usize) -> Vec<Vec<usize>> {
    let mut orders = vec![(0..n).collect(), (0..n).rev().collect()];
    if lead > 0 && lead < n {
        orders.push((0..lead).chain((lead..n).rev()).collect());
    }
    orders
}

/// `Lambda = (J M^-1 J^T)^-1` from `M` (upper triangle) and the task Jacobian `jac[row][col]`.
pub fn operational_space_inertia(
    g: &mut Graph,
    mass: &[Vec<ExprId>],
    jac: &[Vec<ExprId>],
) -> OperationalInertia {
    let order: Vec<usize> = (0..mass.len()).collect();
    operational_space_inertia_ordered(g, mass, jac, &order)
}

/// [`operational_space_inertia`] with `M` factored in the elimination `order` (a permutation
/// of the chain indices); the mass pivots are returned in chain order.
pub fn operational_space_inertia_ordered(
    g: &mut Graph,
    mass: &[Vec<ExprId>],
    jac: &[Vec<ExprId>],
    order: &[usize],
) -> OperationalInertia {
    let m = jac.len();
    let ldl = Ldl::new(g, &permuted(mass, order));
    let n = mass.len();
    // J^T as n x m, its rows in elimination order
    let jt: Vec<Vec<ExprId>> = (0..n)
        .map(|i| (0..m).map(|r| jac[r][order[i]]).collect())
        .collect();
    let y = ldl.forward(g, &jt);
    // A = Y^T D^-1 Y
    let z: Vec<Vec<ExprId>> = (0..n)
        .map(|i| (0..m).map(|c| g.mul(y[i][c], ldl.inv_d[i])).collect())
        .collect();
    let mut a = vec![vec![g.zero(); m]; m];
    for r in 0..m {
        for c in r..m {
            let mut s = g.zero();
            for i in 0..n {
                let t = g.mul(z[i][r], y[i][c]);
                s = g.add(s, t);
            }
            a[r][c] = s;
        }
    }
    let task_diagonal = (0..m).map(|i| a[i][i]).collect();
    let la = Ldl::new(g, &a);
    // X = L_A^-1 (unit lower triangular): solve L_A X = I column by column.
    let identity: Vec<Vec<ExprId>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| if i == j { g.one() } else { g.zero() })
                .collect()
        })
        .collect();
    let x = la.forward(g, &identity);
    // Lambda = X^T D^-1 X, upper triangle: lambda[r][c] = sum_k x[k][r] x[k][c] / d_k, k >= max(r,c)
    let mut lambda = vec![vec![g.zero(); m]; m];
    for r in 0..m {
        for c in r..m {
            let mut s = g.zero();
            for k in c..m {
                let xr = g.mul(x[k][r], la.inv_d[k]);
                let t = g.mul(xr, x[k][c]);
                s = g.add(s, t);
            }
            lambda[r][c] = s;
        }
    }
    let mut mass_pivots = ldl.d.clone();
    for (i, &k) in order.iter().enumerate() {
        mass_pivots[k] = ldl.d[i];
    }
    OperationalInertia {
        mass_pivots,
        task_pivots: la.d,
        task_diagonal,
        lambda,
    }
}

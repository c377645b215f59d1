//! Full inverse dynamics, the inverse mass matrix and forward dynamics on the graph.
//!
//! - [`inverse_dynamics`]: one recursive Newton-Euler pass with the joint accelerations
//!   ([`super::dynamics::newton_euler_terms`]: the classical motion in local body frames, the
//!   links' regrouped inertial parameters), plus each joint's own inertia (rotor or virtual)
//!   times its acceleration: `tau = M(q) qdd + b(q, qd) + g(q)` in one pass that shares the
//!   forward kinematics and the joint sines with every other kernel.
//! - [`MassInverse`]: `M^-1 = L^-T D^-1 L^-1` from the unrolled `M = L D L^T` of
//!   [`super::factor::Ldl`]; exact zeros of `M` stay zeros, so the factorisation skips their
//!   fill-in. The kernels factor `M` with its rows and columns in the elimination order that
//!   costs least ([`super::factor::elimination_orders`]: base first, tip first, or the
//!   virtual joints on the base first and then tip first).
//! - [`forward_dynamics`]: `qdd = M^-1 (tau - b - g)` by a forward substitution, the pivots and
//!   a back substitution on the same factors, with `b + g` from one Newton-Euler pass at
//!   `qdd = 0`.
//!
//! Why `L D L^T` rather than the articulated-body algorithm: the generated `M` already costs a
//! few hundred operations after the robot's zeros fold away, and its factorisation on a
//! 6..10-joint chain is a few hundred more, all straight-line; the ABA needs a 6 x 6 articulated
//! inertia per body and a division per joint in the same pass, and gives no `M^-1` on the way.
//! The ABA was not built and measured; `vjoint generate` prints the op counts of this route
//! (plain PUMA: `M^-1` 385, forward dynamics 675 operations).

use super::dynamics::{NewtonEulerTerms, newton_euler_terms};
use super::factor::Ldl;
use super::robot::SymRobot;
use crate::expr::{ExprId, Graph};

/// `tau = M(q) qdd + b(q, qd) + g(q)` by one Newton-Euler pass with accelerations `qdd` (n+v
/// nodes, chain order; constant zeros give `b + g`).
///
/// Forward: `v_k = v_{k-1} + S_k qd_k`, `a_k = a_{k-1} + S_k qdd_k + v_k x S_k qd_k`, the base
/// accelerated against gravity; each link's force `f = I a + v x* I v`. Backward:
/// `tau_k = S_k . sum f + d_k qdd_k` with `d_k` the joint's own inertia, as in the reference's
/// `rnea_with_gravity` and in the mass matrix's diagonal.
pub fn inverse_dynamics(g: &mut Graph, robot: &SymRobot, qdd: &[ExprId]) -> Vec<ExprId> {
    let terms = NewtonEulerTerms {
        gravity: true,
        velocity: true,
        qdd: Some(qdd),
    };
    let (tau, _) = newton_euler_terms(g, robot, terms);
    tau.iter()
        .enumerate()
        .map(|(k, &t)| {
            let own = g.constant(robot.own_inertia(k));
            let d = g.mul(own, qdd[k]);
            g.add(t, d)
        })
        .collect()
}

/// `M^-1` from the factors of `M = L D L^T`.
pub struct MassInverse {
    /// `M^-1`, upper triangle (`inv[i][j]`, `i <= j`; the rest zero).
    pub inverse: Vec<Vec<ExprId>>,
}

impl MassInverse {
    /// `M^-1 = X^T D^-1 X` with `X = L^-1` (unit lower triangular, by forward substitution on
    /// the identity): `inv[r][c] = sum_{k >= c} x[k][r] x[k][c] / d_k` for `r <= c`.
    pub fn new(g: &mut Graph, ldl: &Ldl) -> MassInverse {
        let n = ldl.d.len();
        let identity: Vec<Vec<ExprId>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if i == j { g.one() } else { g.zero() })
                    .collect()
            })
            .collect();
        let x = ldl.forward(g, &identity);
        let mut inverse = vec![vec![g.zero(); n]; n];
        for r in 0..n {
            for c in r..n {
                let mut s = g.zero();
                for k in c..n {
                    let xr = g.mul(x[k][r], ldl.inv_d[k]);
                    let t = g.mul(xr, x[k][c]);
                    s = g.add(s, t);
                }
                inverse[r][c] = s;
            }
        }
        MassInverse { inverse }
    }
}

/// `qdd = M^-1 (tau - h)` from the factors of `M` and `h = b + g` (both n+v, chain order):
/// `y = L^-1 (tau - h)`, `z = D^-1 y`, `qdd = L^-T z`.
pub fn forward_dynamics(g: &mut Graph, ldl: &Ldl, tau: &[ExprId], h: &[ExprId]) -> Vec<ExprId> {
    let n = ldl.d.len();
    let rhs: Vec<Vec<ExprId>> = (0..n).map(|i| vec![g.sub(tau[i], h[i])]).collect();
    let y = ldl.forward(g, &rhs);
    let z: Vec<ExprId> = (0..n).map(|i| g.mul(y[i][0], ldl.inv_d[i])).collect();
    let mut x = vec![g.zero(); n];
    for i in (0..n).rev() {
        let mut s = z[i];
        for k in i + 1..n {
            let t = g.mul(ldl.l[k][i], x[k]);
            s = g.sub(s, t);
        }
        x[i] = s;
    }
    x
}

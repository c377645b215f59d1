//! The operational-space control step on the graph: the core algebra of one step of
//! `vjoint_runtime::VirtualOsc` (on the augmented chain) and `PlainOsc` (on the real joints),
//! from the kernels' own nodes (pose, J, M, `b + g`, `Jdot qd` of [`Kernels`], after their linear
//! pass), so that the forward kinematics and the sines are computed once and every zero of J
//! and M (the virtual joints' constant inertias and unit columns included) folds away.
//!
//! The step is emitted in two phases around a few lines of numeric code (the orientation
//! error, whose log map branches, and the per-row motion/force law): phase 1 ends with the
//! pivots the runtime tests, phase 2 starts from the task force `f*` (graph inputs `f_star[i]`).
//!
//! Phase 1, with `K` the law's joint space (all `D` chain joints, or the `N` real ones):
//! 1. `M = L D L^T` ([`Ldl`]: `l_ij = w_ij / d_j`) in the cheapest of the candidate elimination
//!    orders (chain order, tip first, the base's virtual joints first, the real joints tip first
//!    and the virtual joints last; every candidate is built and the one with the fewest
//!    operations kept). The pivots are tested by chain joint, as the runtime indexes them; `A =
//!    J M^-1 J^T` below is the same matrix whatever the order, so its pivots (the rank test) are
//!    the runtime's;
//! 2. `Y = L^-1 J^T`, `Z = D^-1 Y`, `A = J M^-1 J^T = Y^T Z` (upper triangle), the pivots of
//!    `A = L_A D_A L_A^T` and its diagonal (the scale of the rank test);
//! 3. `xd = J qd`, `J q_v` (virtual columns only).
//!
//! Phase 2 (with `Lambda = L_A^-T D_A^-1 L_A^-1` and `y0 = L^-1 Gamma_0` from the same factors):
//! 4. `Jbar^T Gamma_0 = Lambda J M^-1 Gamma_0 = Lambda Z^T y0`, so `f_net = Lambda (f* - Jdot qd
//!    - Z^T y0) + F_force` is one product with Lambda, never `Jbar` itself;
//! 5. `Gamma = J^T f_net + Gamma_0 + (b + g)`, `b + g` by one Newton-Euler pass at `qdd = 0`
//!    with gravity and `Jdot qd` on its outward half (`nonlinear_and_jdot`; fewer operations
//!    than the `b`, `g` and `Jdot qd` kernels' passes): Khatib's law with full compensation, as
//!    `vjoint_runtime::osc` (`Gamma = J^T (F - Jbar^T Gamma_0) + Gamma_0`, `F = Lambda (f* -
//!    Jdot qd) + F_force`, `+ b + g`);
//! 6. virtual step: `qdd = M^-1 (Gamma - b - g) = L^-T (Z f_net + D^-1 L^-1 Gamma_0)`, its
//!    virtual rows (what the runtime integrates into the virtual state): with the virtual joints
//!    last in the elimination order they need only the virtual rows of the back substitution.
//!
//! A square J (`K = m`: 6 real joints, 6 task rows) of full rank (the rank test guarantees it)
//! has `J^T Lambda J M^-1 = J^T J^-T M J^-1 J M^-1 = I`, so the null-space term `Gamma_0 - J^T
//! Lambda J M^-1 Gamma_0` is exactly zero: steps 4-5 leave `J M^-1 Gamma_0` and `Gamma_0` out
//! (the runtime computes the same zero to rounding). Last, the step's own sums go through the
//! linear pass ([`Graph::cancel_sums`], [`Graph::factor_sums`]) where that saves operations.
//!
//! The plain step reads the real columns of J, the real block of M, and `b + g`, `Jdot qd` with
//! the virtual rates at zero (as `PlainOsc` calls the kernels with `qd = [qd_r; 0]`):
//! [`substitute`] rebuilds those nodes with the virtual `qd` inputs replaced by zero.

use std::collections::HashMap;

use vjoint_model::{ChainJoint, JointKind, Model};

use super::dynamics::{control_point_acceleration, newton_euler};
use super::factor::{Ldl, elimination_orders, permuted};
use super::kernels::Kernels;
use super::robot::SymRobot;
use crate::expr::{ExprId, Graph, Node, OpCount};

/// `b + g` and `Jdot qd` from one Newton-Euler pass with gravity and velocities: `Jdot qd`
/// ([`control_point_acceleration`]) reads only the pass's angular velocities and
/// accelerations, which gravity does not touch, so it shares the outward pass with `b + g`.
/// (`SymRobot` is rebuilt on the kernels' graph: hash-consing gives back its nodes.)
fn nonlinear_and_jdot(k: &mut Kernels, model: &Model) -> (Vec<ExprId>, Vec<ExprId>) {
    let g = &mut k.graph;
    let robot = SymRobot::new(g, model);
    let (h, _) = newton_euler(g, &robot, true, true);
    let (lin, ang) = control_point_acceleration(g, &robot);
    let full = [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]];
    let jdot = model
        .task_rows
        .iter()
        .map(|row| full[row.index()])
        .collect();
    (h, jdot)
}

/// The nodes of one step function.
pub struct StepNodes {
    /// Whether this is the virtual-joint step (`false`: the plain step).
    pub is_virtual: bool,
    /// Chain index of each joint of the law's joint space (`K` entries).
    pub joints: Vec<usize>,
    /// Control-point pose, 3 x 4 (rotation | position).
    pub pose: Vec<Vec<ExprId>>,
    /// `xd = J qd` (task rows).
    pub xd: Vec<ExprId>,
    /// `J q_v` on the task rows (the virtual step; zeros in the plain step).
    pub jqv: Vec<ExprId>,
    /// The diagonal of the law's mass matrix (`K`).
    pub mass_diagonal: Vec<ExprId>,
    /// Pivots of `M = L D L^T` (`K`).
    pub mass_pivots: Vec<ExprId>,
    /// Diagonal of `J M^-1 J^T` (task rows).
    pub task_diagonal: Vec<ExprId>,
    /// Pivots of `J M^-1 J^T = L_A D_A L_A^T` (task rows).
    pub task_pivots: Vec<ExprId>,
    /// `Lambda`, upper triangle (the rest zero).
    pub lambda: Vec<Vec<ExprId>>,
    /// `Gamma` (`K`).
    pub gamma: Vec<ExprId>,
    /// `qdd = M^-1 (Gamma - b - g)` on the virtual rows (`K`; zeros elsewhere and in the
    /// plain step).
    pub qdd: Vec<ExprId>,
}

impl StepNodes {
    /// The outputs of phase 1 (pose, `xd`, `J q_v`, the mass diagonal, both pivot sets).
    pub fn phase1(&self) -> Vec<ExprId> {
        let mut v: Vec<ExprId> = self.pose.concat();
        for x in [
            &self.xd,
            &self.jqv,
            &self.mass_diagonal,
            &self.mass_pivots,
            &self.task_diagonal,
            &self.task_pivots,
        ] {
            v.extend(x);
        }
        v
    }

    /// The outputs of phase 2 (Lambda's upper triangle, `Gamma`, `qdd`).
    pub fn phase2(&self) -> Vec<ExprId> {
        let m = self.lambda.len();
        let mut v: Vec<ExprId> = (0..m)
            .flat_map(|i| (i..m).map(move |j| (i, j)))
            .map(|(i, j)| self.lambda[i][j])
            .collect();
        v.extend(&self.gamma);
        v.extend(&self.qdd);
        v
    }

    /// Replace every output, given in the order of [`StepNodes::outputs`].
    fn set_outputs(&mut self, new: &[ExprId]) {
        let mut it = new.iter().copied();
        let mut next = |v: &mut Vec<ExprId>| {
            for e in v.iter_mut() {
                *e = it.next().unwrap_or(*e);
            }
        };
        for row in &mut self.pose {
            next(row);
        }
        for v in [
            &mut self.xd,
            &mut self.jqv,
            &mut self.mass_diagonal,
            &mut self.mass_pivots,
            &mut self.task_diagonal,
            &mut self.task_pivots,
        ] {
            next(v);
        }
        let m = self.lambda.len();
        for i in 0..m {
            let mut row = self.lambda[i][i..].to_vec();
            next(&mut row);
            self.lambda[i][i..].copy_from_slice(&row);
        }
        next(&mut self.gamma);
        next(&mut self.qdd);
    }

    /// Every output of the step function.
    pub fn outputs(&self) -> Vec<ExprId> {
        let mut v = self.phase1();
        v.extend(self.phase2());
        v
    }
}

/// The step functions of one robot, on the graph of its [`Kernels`].
pub struct Steps {
    /// The virtual-joint step (robots with virtual joints only).
    pub virtual_step: Option<StepNodes>,
    /// The plain step on the real joints (every robot).
    pub plain_step: StepNodes,
    /// Inputs `f_star[i]` (task rows), written by the numeric code between the phases.
    pub f_star: Vec<ExprId>,
    /// Inputs `force[i]`: `F_force` (task rows).
    pub force: Vec<ExprId>,
    /// Inputs `gamma0[a]` (`D`; the plain step reads the first `N`, by real joint).
    pub gamma0: Vec<ExprId>,
    /// Inputs `q_virtual[k]` (`D`, chain order).
    pub q_virtual: Vec<ExprId>,
    /// Inputs `virtual_weight[k]` (`D`, chain order; the virtual step reads the virtual
    /// joints'): each multiplies its joint's own diagonal entry of M.
    pub virtual_weight: Vec<ExprId>,
    /// Inputs `keep_position[k]` (`D`, chain order; 0 for a rotation-only joint, else 1): they
    /// multiply the position rows of the revolute virtual joints' Jacobian columns in the
    /// virtual step.
    pub keep_position: Vec<ExprId>,
    /// The chain joints whose `rotation_only` the virtual step covers: the revolute virtual
    /// joints (a rotation-only flag elsewhere is not covered: the robot answers `None`).
    pub rotation_only_covered: Vec<bool>,
}

impl Steps {
    /// Build both steps on `k`'s graph.
    pub fn build(k: &mut Kernels, model: &Model) -> Steps {
        let (nonlinear, jdot_qdot) = nonlinear_and_jdot(k, model);
        let m = k.task_dim;
        let g = &mut k.graph;
        let f_star: Vec<ExprId> = (0..m).map(|i| g.input(&format!("f_star[{i}]"))).collect();
        let force: Vec<ExprId> = (0..m).map(|i| g.input(&format!("force[{i}]"))).collect();
        let gamma0: Vec<ExprId> = (0..k.dof)
            .map(|a| g.input(&format!("gamma0[{a}]")))
            .collect();
        let q_virtual: Vec<ExprId> = (0..k.dof)
            .map(|a| g.input(&format!("q_virtual[{a}]")))
            .collect();
        let virtual_weight: Vec<ExprId> = (0..k.dof)
            .map(|a| g.input(&format!("virtual_weight[{a}]")))
            .collect();
        let keep_position: Vec<ExprId> = (0..k.dof)
            .map(|a| g.input(&format!("keep_position[{a}]")))
            .collect();
        let is_virtual: Vec<bool> = model
            .chain
            .iter()
            .map(|j| matches!(j, ChainJoint::Virtual(_)))
            .collect();
        let rotation_only_covered: Vec<bool> = model
            .chain
            .iter()
            .map(|&j| {
                matches!(j, ChainJoint::Virtual(_)) && model.joint_kind(j) == JointKind::Revolute
            })
            .collect();
        let position_row: Vec<bool> = model.task_rows.iter().map(|r| r.index() < 3).collect();
        let io = StepInputs {
            f_star: &f_star,
            force: &force,
            gamma0: &gamma0,
            q_virtual: &q_virtual,
            virtual_weight: &virtual_weight,
            keep_position: &keep_position,
            rotation_only_covered: &rotation_only_covered,
            position_row: &position_row,
        };
        let virtual_step = (model.n_virtual() > 0).then(|| {
            let joints: Vec<usize> = (0..k.dof).collect();
            let terms = Terms {
                pose: k.pose.clone(),
                jacobian: k.jacobian.clone(),
                mass: k.mass.clone(),
                nonlinear: nonlinear.clone(),
                jdot_qdot: jdot_qdot.clone(),
                qd: k.qd.clone(),
            };
            step(&mut k.graph, &terms, &joints, &is_virtual, &io, true)
        });
        // The plain step: virtual rates at zero in b and Jdot qd.
        let zero = k.graph.zero();
        let map: HashMap<ExprId, ExprId> = (0..k.dof)
            .filter(|&a| is_virtual[a])
            .map(|a| (k.qd[a], zero))
            .collect();
        let nonlinear = substitute(&mut k.graph, &nonlinear, &map);
        let jdot_qdot = substitute(&mut k.graph, &jdot_qdot, &map);
        let terms = Terms {
            pose: k.pose.clone(),
            jacobian: k.jacobian.clone(),
            mass: k.mass.clone(),
            nonlinear,
            jdot_qdot,
            qd: k.qd.clone(),
        };
        let joints = model.real_chain_indices();
        let plain_io = StepInputs {
            gamma0: &gamma0[..joints.len()],
            ..io
        };
        let plain_step = step(&mut k.graph, &terms, &joints, &is_virtual, &plain_io, false);
        Steps {
            virtual_step,
            plain_step,
            f_star,
            force,
            gamma0,
            q_virtual,
            virtual_weight,
            keep_position,
            rotation_only_covered,
        }
    }

    /// Operation counts of the emitted step functions, by function name.
    pub fn op_counts(&self, g: &Graph) -> Vec<(&'static str, OpCount)> {
        let mut v = Vec::new();
        if let Some(s) = &self.virtual_step {
            v.push(("virtual_osc_step", g.op_count(&s.outputs())));
        }
        v.push(("plain_osc_step", g.op_count(&self.plain_step.outputs())));
        v
    }
}

/// The kernels' nodes a step reads (chain order, full matrices).
struct Terms {
    pose: Vec<Vec<ExprId>>,
    jacobian: Vec<Vec<ExprId>>,
    mass: Vec<Vec<ExprId>>,
    /// `b + g` by one Newton-Euler pass at `qdd = 0`.
    nonlinear: Vec<ExprId>,
    jdot_qdot: Vec<ExprId>,
    qd: Vec<ExprId>,
}

/// The step's own inputs (`gamma0` indexed by the law's joint space).
#[derive(Clone, Copy)]
struct StepInputs<'a> {
    f_star: &'a [ExprId],
    force: &'a [ExprId],
    gamma0: &'a [ExprId],
    q_virtual: &'a [ExprId],
    /// `virtual_weight[k]`, `keep_position[k]` (chain order; the virtual step only).
    virtual_weight: &'a [ExprId],
    keep_position: &'a [ExprId],
    /// The chain joints `keep_position` applies to (the revolute virtual joints).
    rotation_only_covered: &'a [bool],
    /// Whether each task row is a position row.
    position_row: &'a [bool],
}

/// `x = L^-T z` by back substitution on the unit lower triangle of `ldl`.
fn back(g: &mut Graph, ldl: &Ldl, z: &[ExprId]) -> Vec<ExprId> {
    let n = z.len();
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

/// The law's `J` (`m x K`) and `M` (upper triangle, `K x K`), in the law's joint order. In the
/// virtual step (`weighted`) a virtual joint's own diagonal entry of M is multiplied by its
/// `virtual_weight` and the position rows of a revolute virtual joint's column by its
/// `keep_position`, as `vjoint_runtime::VirtualOsc` weights M and zeroes the position rows of
/// its `rotation_only` joints.
fn law_matrices(
    g: &mut Graph,
    t: &Terms,
    joints: &[usize],
    is_virtual: &[bool],
    io: &StepInputs<'_>,
    weighted: bool,
) -> LawMatrices {
    let kdim = joints.len();
    let zero = g.zero();
    let jac = t
        .jacobian
        .iter()
        .zip(io.position_row)
        .map(|(row, &position)| {
            joints
                .iter()
                .map(|&c| {
                    if weighted && position && io.rotation_only_covered[c] {
                        g.mul(row[c], io.keep_position[c])
                    } else {
                        row[c]
                    }
                })
                .collect()
        })
        .collect();
    let mass = (0..kdim)
        .map(|a| {
            (0..kdim)
                .map(|b| {
                    let (ca, cb) = (joints[a], joints[b]);
                    if a > b {
                        zero
                    } else if weighted && a == b && is_virtual[ca] {
                        g.mul(t.mass[ca][cb], io.virtual_weight[ca])
                    } else {
                        t.mass[ca][cb]
                    }
                })
                .collect()
        })
        .collect();
    LawMatrices { jac, mass }
}

struct LawMatrices {
    jac: Vec<Vec<ExprId>>,
    mass: Vec<Vec<ExprId>>,
}

/// `M = L D L^T` in an elimination `order` (local indices of the law's joint space) and what
/// phase 1 derives from it: `Y = L^-1 J^T`, `Z = D^-1 Y` (rows in elimination order), `A = J
/// M^-1 J^T = Y^T Z` (upper triangle; the same matrix whatever the order) and its factors.
struct Factors {
    order: Vec<usize>,
    ldl: Ldl,
    z: Vec<Vec<ExprId>>,
    amat: Vec<Vec<ExprId>>,
    la: Ldl,
}

impl Factors {
    fn new(g: &mut Graph, law: &LawMatrices, order: &[usize]) -> Factors {
        let m = law.jac.len();
        let zero = g.zero();
        let ldl = Ldl::new(g, &permuted(&law.mass, order));
        let jt: Vec<Vec<ExprId>> = order
            .iter()
            .map(|&a| (0..m).map(|r| law.jac[r][a]).collect())
            .collect();
        let y = ldl.forward(g, &jt);
        let z: Vec<Vec<ExprId>> = (0..order.len())
            .map(|i| (0..m).map(|c| g.mul(y[i][c], ldl.inv_d[i])).collect())
            .collect();
        let mut amat = vec![vec![zero; m]; m];
        for r in 0..m {
            for c in r..m {
                let terms: Vec<ExprId> =
                    (0..order.len()).map(|i| g.mul(z[i][r], y[i][c])).collect();
                amat[r][c] = g.sum(&terms);
            }
        }
        let la = Ldl::new(g, &amat);
        Factors {
            order: order.to_vec(),
            ldl,
            z,
            amat,
            la,
        }
    }

    /// The pivots of `M` by law joint (what the runtime's chain-order test indexes).
    fn mass_pivots(&self) -> Vec<ExprId> {
        let mut p = self.ldl.d.clone();
        for (i, &a) in self.order.iter().enumerate() {
            p[a] = self.ldl.d[i];
        }
        p
    }
}

/// `Lambda = L_A^-T D_A^-1 L_A^-1 = X^T D_A^-1 X`, `X = L_A^-1`, upper triangle.
fn lambda_from(g: &mut Graph, la: &Ldl) -> Vec<Vec<ExprId>> {
    let m = la.d.len();
    let identity: Vec<Vec<ExprId>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| if i == j { g.one() } else { g.zero() })
                .collect()
        })
        .collect();
    let x = la.forward(g, &identity);
    let zero = g.zero();
    let mut lambda = vec![vec![zero; m]; m];
    for r in 0..m {
        for c in r..m {
            let terms: Vec<ExprId> = (c..m)
                .map(|k| {
                    let xr = g.mul(x[k][r], la.inv_d[k]);
                    g.mul(xr, x[k][c])
                })
                .collect();
            lambda[r][c] = g.sum(&terms);
        }
    }
    lambda
}

/// Candidate elimination orders of the law's joint space (local indices): chain order, tip
/// first, the base's virtual joints first and the rest tip first, and the real joints tip
/// first with the virtual joints last (whose `qdd` rows then need only the virtual rows of
/// the back substitution).
fn law_orders(virtual_local: &[bool]) -> Vec<Vec<usize>> {
    let kdim = virtual_local.len();
    let lead = virtual_local.iter().take_while(|&&v| v).count();
    let mut orders = elimination_orders(kdim, lead);
    if virtual_local.iter().any(|&v| v) {
        let real_rev = (0..kdim).rev().filter(|&a| !virtual_local[a]);
        orders.push(
            real_rev
                .chain((0..kdim).filter(|&a| virtual_local[a]))
                .collect(),
        );
    }
    orders
}

/// The step on the joint space `joints` (chain indices): see the module docs. Every candidate
/// elimination order of M is built and the cheapest kept.
fn step(
    g: &mut Graph,
    t: &Terms,
    joints: &[usize],
    is_virtual: &[bool],
    io: &StepInputs<'_>,
    virtual_step: bool,
) -> StepNodes {
    let law = law_matrices(g, t, joints, is_virtual, io, virtual_step);
    let virtual_local: Vec<bool> = joints
        .iter()
        .map(|&c| virtual_step && is_virtual[c])
        .collect();
    let cands: Vec<StepNodes> = law_orders(&virtual_local)
        .iter()
        .map(|order| {
            let f = Factors::new(g, &law, order);
            step_on(g, t, &law, &f, joints, &virtual_local, io, virtual_step)
        })
        .collect();
    let mut best: Option<(usize, StepNodes)> = None;
    for c in cands {
        let cost = g.op_count(&c.outputs()).arithmetic();
        if best.as_ref().is_none_or(|(b, _)| cost < *b) {
            best = Some((cost, c));
        }
    }
    let (cost, mut best) = best.expect("at least one elimination order");
    // The linear pass over the step's own sums, kept where it saves operations.
    let outs = best.outputs();
    let cancelled = g.cancel_sums(&outs);
    let factored = g.factor_sums(&cancelled);
    let factored = g.cancel_sums(&factored);
    let (c1, c2) = (
        g.op_count(&cancelled).arithmetic(),
        g.op_count(&factored).arithmetic(),
    );
    if c1.min(c2) < cost {
        best.set_outputs(if c2 < c1 { &factored } else { &cancelled });
    }
    best
}

/// The step's nodes from one factorisation `f`.
#[allow(clippy::too_many_arguments)]
fn step_on(
    g: &mut Graph,
    t: &Terms,
    law: &LawMatrices,
    f: &Factors,
    joints: &[usize],
    virtual_local: &[bool],
    io: &StepInputs<'_>,
    virtual_step: bool,
) -> StepNodes {
    let (kdim, m) = (joints.len(), law.jac.len());
    let zero = g.zero();
    let jac = &law.jac;
    // xd = J qd; J q_v over the virtual columns.
    let qd: Vec<ExprId> = joints.iter().map(|&c| t.qd[c]).collect();
    let xd: Vec<ExprId> = jac.iter().map(|row| g.dot(row, &qd)).collect();
    let jqv: Vec<ExprId> = jac
        .iter()
        .map(|row| {
            let terms: Vec<ExprId> = (0..kdim)
                .filter(|&a| virtual_local[a])
                .map(|a| g.mul(row[a], io.q_virtual[joints[a]]))
                .collect();
            g.sum(&terms)
        })
        .collect();
    let lambda = lambda_from(g, &f.la);
    let lam = |r: usize, c: usize| if r <= c { lambda[r][c] } else { lambda[c][r] };
    // A square J (K = m) of full rank (the rank test) has J^T Lambda J M^-1 = I: the null-space
    // term `Gamma_0 - J^T Lambda J M^-1 Gamma_0` is exactly zero and is left out.
    let square = kdim == m;
    // J M^-1 Gamma_0 = Y^T D^-1 L^-1 Gamma_0 = Z^T y0, y0 = L^-1 Gamma_0 (elimination order).
    let g0: Vec<Vec<ExprId>> = f.order.iter().map(|&a| vec![io.gamma0[a]]).collect();
    let y0: Vec<ExprId> = f.ldl.forward(g, &g0).into_iter().map(|r| r[0]).collect();
    // v = f* - Jdot qd - J M^-1 Gamma_0; f_net = Lambda v + F_force.
    let v: Vec<ExprId> = (0..m)
        .map(|r| {
            let d = g.sub(io.f_star[r], t.jdot_qdot[r]);
            if square {
                return d;
            }
            let zr: Vec<ExprId> = f.z.iter().map(|row| row[r]).collect();
            let ju = g.dot(&zr, &y0);
            g.sub(d, ju)
        })
        .collect();
    let f_net: Vec<ExprId> = (0..m)
        .map(|r| {
            let row: Vec<ExprId> = (0..m).map(|c| lam(r, c)).collect();
            let lv = g.dot(&row, &v);
            g.add(lv, io.force[r])
        })
        .collect();
    // Gamma = J^T f_net + Gamma_0 + (b + g).
    let gamma: Vec<ExprId> = (0..kdim)
        .map(|a| {
            let col: Vec<ExprId> = (0..m).map(|r| jac[r][a]).collect();
            let jtf = g.dot(&col, &f_net);
            let s = if square {
                jtf
            } else {
                g.add(jtf, io.gamma0[a])
            };
            g.add(s, t.nonlinear[joints[a]])
        })
        .collect();
    // qdd = L^-T (Z f_net + D^-1 y0), virtual rows (only the rows they reach are built).
    let mut qdd = vec![zero; kdim];
    if virtual_step {
        let w: Vec<ExprId> = (0..kdim)
            .map(|i| {
                let zf = g.dot(&f.z[i], &f_net);
                let z0 = g.mul(y0[i], f.ldl.inv_d[i]);
                g.add(zf, z0)
            })
            .collect();
        let x = back(g, &f.ldl, &w);
        for (i, &a) in f.order.iter().enumerate() {
            if virtual_local[a] {
                qdd[a] = x[i];
            }
        }
    }
    StepNodes {
        is_virtual: virtual_step,
        joints: joints.to_vec(),
        pose: t.pose.clone(),
        xd,
        jqv,
        mass_diagonal: (0..kdim).map(|a| law.mass[a][a]).collect(),
        mass_pivots: f.mass_pivots(),
        task_diagonal: (0..m).map(|i| f.amat[i][i]).collect(),
        task_pivots: f.la.d.clone(),
        lambda,
        gamma,
        qdd,
    }
}

/// `roots` rebuilt through the graph's constructors with the nodes of `map` replaced (nodes
/// that do not reach a replaced node are kept as they are, names included).
pub fn substitute(g: &mut Graph, roots: &[ExprId], map: &HashMap<ExprId, ExprId>) -> Vec<ExprId> {
    if map.is_empty() {
        return roots.to_vec();
    }
    // Reachable nodes, in id order (operands are older than their users).
    let mut seen = vec![false; g.len()];
    let mut stack: Vec<ExprId> = roots.to_vec();
    let mut order = Vec::new();
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut seen[n.index()], true) {
            continue;
        }
        order.push(n);
        stack.extend(g.node(n).operands());
    }
    order.sort();
    let mut new: HashMap<ExprId, ExprId> = map.clone();
    for n in order {
        if new.contains_key(&n) {
            continue;
        }
        let node = *g.node(n);
        let f = |e: ExprId| new.get(&e).copied().unwrap_or(e);
        let r = match node {
            Node::Const(_) | Node::Input(_) => n,
            Node::Add(a, b) => {
                let (a2, b2) = (f(a), f(b));
                if (a2, b2) == (a, b) { n } else { g.add(a2, b2) }
            }
            Node::Sub(a, b) => {
                let (a2, b2) = (f(a), f(b));
                if (a2, b2) == (a, b) { n } else { g.sub(a2, b2) }
            }
            Node::Mul(a, b) => {
                let (a2, b2) = (f(a), f(b));
                if (a2, b2) == (a, b) { n } else { g.mul(a2, b2) }
            }
            Node::Div(a, b) => {
                let (a2, b2) = (f(a), f(b));
                if (a2, b2) == (a, b) { n } else { g.div(a2, b2) }
            }
            Node::Neg(a) => {
                let a2 = f(a);
                if a2 == a { n } else { g.neg(a2) }
            }
            Node::Sqrt(a) => {
                let a2 = f(a);
                if a2 == a { n } else { g.sqrt(a2) }
            }
            Node::Sin(a) => {
                let a2 = f(a);
                if a2 == a { n } else { g.sin(a2) }
            }
            Node::Cos(a) => {
                let a2 = f(a);
                if a2 == a { n } else { g.cos(a2) }
            }
        };
        new.insert(n, r);
    }
    roots
        .iter()
        .map(|r| new.get(r).copied().unwrap_or(*r))
        .collect()
}

//! All kernels of one robot on one shared graph: the forward kinematics is built once and
//! shared by the pose, the Jacobian, `Jdot qd` and Lambda; the composite inertias by M and
//! Lambda.

use vjoint_model::{ChainJoint, Model};

use super::dynamics::{Composites, Motion, control_point_acceleration, mass_matrix, newton_euler};
use super::factor::{Ldl, elimination_orders, operational_space_inertia_ordered, permuted};
use super::forward_dynamics::{self, MassInverse};
use super::kinematics::{ForwardKinematics, mat_vec};
use super::robot::SymRobot;
use super::spatial::{vadd, vconst};
use crate::expr::{ExprId, Graph, OpCount};

/// The symbolic kernels of one robot.
pub struct Kernels {
    /// The shared expression graph.
    pub graph: Graph,
    /// Number of real joints `n`.
    pub n_real: usize,
    /// Augmented chain size `n + v`.
    pub dof: usize,
    /// Task rows `m`.
    pub task_dim: usize,
    /// Joint names in chain order (for the section comments).
    pub joint_names: Vec<String>,
    /// Inputs `q[i]` (n).
    pub q: Vec<ExprId>,
    /// Inputs `qd[k]` (n+v, chain order).
    pub qd: Vec<ExprId>,
    /// Control-point pose, 3x4 (rotation | position), row-major; the last row is `0 0 0 1`.
    pub pose: Vec<Vec<ExprId>>,
    /// Task Jacobian, m x (n+v).
    pub jacobian: Vec<Vec<ExprId>>,
    /// Mass matrix, (n+v) x (n+v), full (the lower triangle repeats the upper one's nodes).
    pub mass: Vec<Vec<ExprId>>,
    /// Gravity torques, n+v.
    pub gravity: Vec<ExprId>,
    /// Coriolis/centrifugal torques, n+v.
    pub bias: Vec<ExprId>,
    /// `Jdot qd` on the task rows, m.
    pub jdot_qdot: Vec<ExprId>,
    /// Lambda, m x m, full.
    pub lambda: Vec<Vec<ExprId>>,
    /// Pivots of `M = L D L^T` (n+v), as the Lambda kernel computes them.
    pub mass_pivots: Vec<ExprId>,
    /// The same pivots as the `M^-1` kernel computes them (the same values; the linear pass
    /// may write each kernel's differently).
    pub mass_inverse_pivots: Vec<ExprId>,
    /// The same pivots as the forward-dynamics kernel computes them.
    pub forward_dynamics_pivots: Vec<ExprId>,
    /// Pivots of `J M^-1 J^T = L D L^T` (m).
    pub task_pivots: Vec<ExprId>,
    /// Diagonal of `J M^-1 J^T` (m), the scale of the rank test.
    pub task_diagonal: Vec<ExprId>,
    /// Inputs `qdd[k]` (n+v, chain order) of the inverse dynamics.
    pub qdd: Vec<ExprId>,
    /// Inputs `tau[k]` (n+v, chain order) of the forward dynamics.
    pub tau: Vec<ExprId>,
    /// `tau = M qdd + b + g` by one Newton-Euler pass, n+v.
    pub inverse_dynamics: Vec<ExprId>,
    /// `M^-1`, (n+v) x (n+v), full (the lower triangle repeats the upper one's nodes).
    pub mass_inverse: Vec<Vec<ExprId>>,
    /// `b + g` (n+v), the Newton-Euler pass at `qdd = 0` the forward dynamics subtracts.
    pub nonlinear: Vec<ExprId>,
    /// `qdd = M^-1 (tau - b - g)`, n+v.
    pub forward_dynamics: Vec<ExprId>,
}

/// One kernel's outputs, for op counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Control-point pose.
    Pose,
    /// Task Jacobian.
    Jacobian,
    /// Mass matrix.
    MassMatrix,
    /// Gravity torques.
    Gravity,
    /// Coriolis/centrifugal torques.
    Bias,
    /// `Jdot qd`.
    JdotQdot,
    /// Lambda.
    OperationalSpaceInertia,
    /// `tau = M qdd + b + g` (one Newton-Euler pass).
    InverseDynamics,
    /// `M^-1` (with the pivots of `M`).
    MassMatrixInverse,
    /// `qdd = M^-1 (tau - b - g)` (with the pivots of `M`).
    ForwardDynamics,
}

impl Kernel {
    /// Every kernel, in emission order.
    pub const ALL: [Kernel; 10] = [
        Kernel::Pose,
        Kernel::Jacobian,
        Kernel::MassMatrix,
        Kernel::Gravity,
        Kernel::Bias,
        Kernel::JdotQdot,
        Kernel::OperationalSpaceInertia,
        Kernel::InverseDynamics,
        Kernel::MassMatrixInverse,
        Kernel::ForwardDynamics,
    ];

    /// The generated function's name.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Pose => "pose",
            Kernel::Jacobian => "jacobian",
            Kernel::MassMatrix => "mass_matrix",
            Kernel::Gravity => "gravity",
            Kernel::Bias => "bias",
            Kernel::JdotQdot => "jdot_qdot",
            Kernel::OperationalSpaceInertia => "operational_space_inertia",
            Kernel::InverseDynamics => "inverse_dynamics",
            Kernel::MassMatrixInverse => "mass_matrix_inverse",
            Kernel::ForwardDynamics => "forward_dynamics",
        }
    }
}

/// Values computed in an elimination `order` back in chain order.
fn unpermute(v: &[ExprId], order: &[usize]) -> Vec<ExprId> {
    let mut out = v.to_vec();
    for (i, &k) in order.iter().enumerate() {
        out[k] = v[i];
    }
    out
}

/// The candidate whose outputs take the fewest operations (the first of equals).
fn cheapest<T>(g: &Graph, cands: Vec<T>, outputs: impl Fn(&T) -> Vec<ExprId>) -> T {
    let mut best: Option<(usize, T)> = None;
    for c in cands {
        let cost = g.op_count(&outputs(&c)).arithmetic();
        if best.as_ref().is_none_or(|(b, _)| cost < *b) {
            best = Some((cost, c));
        }
    }
    best.map(|(_, c)| c).expect("at least one candidate")
}

/// The full symmetric matrix from its upper triangle (entry `(i, j)`, `i > j`, is `(j, i)`).
fn full(upper: &[Vec<ExprId>]) -> Vec<Vec<ExprId>> {
    let chain_order: Vec<usize> = (0..upper.len()).collect();
    permuted(upper, &chain_order)
}

/// `Jdot qd`, the task rows of `model`: the control point's classical acceleration with
/// `qdd = 0`, summed inward in the joints' own frames ([`control_point_acceleration`]), or
/// (where that is cheaper, as on a short chain) at the tip from the bias pass's motion `cp`
/// of the control point's body and turned into the base frame by the forward kinematics'
/// rotation.
fn jdot_qdot(
    g: &mut Graph,
    model: &Model,
    robot: &SymRobot,
    fk: &ForwardKinematics,
    cp: &Motion,
) -> Vec<ExprId> {
    let rows = |full: [ExprId; 6]| -> Vec<ExprId> {
        model
            .task_rows
            .iter()
            .map(|row| full[row.index()])
            .collect()
    };
    let (lin, ang) = control_point_acceleration(g, robot);
    let inward = rows([lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]);
    let at_tip = {
        let off = vconst(g, robot.cp_offset);
        let rel = cp.relative_acceleration(g, off);
        let ap = vadd(g, cp.vd, rel);
        let (rot, _) = fk.frame(g, robot.cp_body);
        let lin = mat_vec(g, &rot, ap);
        let ang = mat_vec(g, &rot, cp.wd);
        rows([lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]])
    };
    if g.op_count(&at_tip).arithmetic() < g.op_count(&inward).arithmetic() {
        at_tip
    } else {
        inward
    }
}

/// The pivots (chain order) and the full `M^-1` from `M = L D L^T` (`upper_m`: the upper
/// triangle of `M`) in the cheapest of the elimination `orders`.
fn cheapest_mass_inverse(
    g: &mut Graph,
    upper_m: &[Vec<ExprId>],
    orders: &[Vec<usize>],
) -> (Vec<ExprId>, Vec<Vec<ExprId>>) {
    let dof = upper_m.len();
    let cands: Vec<_> = orders
        .iter()
        .map(|o| {
            let ldl = Ldl::new(g, &permuted(upper_m, o));
            let inv = MassInverse::new(g, &ldl);
            let mut pos = vec![0; dof];
            for (i, &k) in o.iter().enumerate() {
                pos[k] = i;
            }
            let at = |i: usize, j: usize| {
                let (a, b) = (pos[i].min(pos[j]), pos[i].max(pos[j]));
                inv.inverse[a][b]
            };
            let full: Vec<Vec<ExprId>> = (0..dof)
                .map(|i| (0..dof).map(|j| at(i, j)).collect())
                .collect();
            (unpermute(&ldl.d, o), full)
        })
        .collect();
    cheapest(g, cands, |(p, m)| {
        let mut v = upper(m);
        v.extend(p);
        v
    })
}

/// The pivots and `qdd = M^-1 (tau - h)` (chain order) from `M = L D L^T` (`upper_m`: the
/// upper triangle of `M`) in the cheapest of the elimination `orders`; `h = b + g`.
fn cheapest_forward_dynamics(
    g: &mut Graph,
    upper_m: &[Vec<ExprId>],
    orders: &[Vec<usize>],
    tau: &[ExprId],
    nonlinear: &[ExprId],
) -> (Vec<ExprId>, Vec<ExprId>) {
    let cands: Vec<_> = orders
        .iter()
        .map(|o| {
            let ldl = Ldl::new(g, &permuted(upper_m, o));
            let tau_p: Vec<ExprId> = o.iter().map(|&k| tau[k]).collect();
            let h_p: Vec<ExprId> = o.iter().map(|&k| nonlinear[k]).collect();
            let x = forward_dynamics::forward_dynamics(g, &ldl, &tau_p, &h_p);
            (unpermute(&ldl.d, o), unpermute(&x, o))
        })
        .collect();
    cheapest(g, cands, |(p, x)| {
        let mut v = x.clone();
        v.extend(p);
        v
    })
}

fn upper(m: &[Vec<ExprId>]) -> Vec<ExprId> {
    let n = m.len();
    (0..n).flat_map(|i| (i..n).map(move |j| m[i][j])).collect()
}

impl Kernels {
    /// Run every symbolic algorithm for `model`.
    pub fn build(model: &Model) -> Kernels {
        let mut g = Graph::new();
        let robot = SymRobot::new(&mut g, model);
        let fk = ForwardKinematics::new(&mut g, &robot);

        let (r, p) = fk.control_point(&mut g, &robot);
        let pose = (0..3)
            .map(|i| vec![r[i][0], r[i][1], r[i][2], p[i]])
            .collect();

        let cols = fk.jacobian(&mut g, &robot);
        let jacobian: Vec<Vec<ExprId>> = model
            .task_rows
            .iter()
            .map(|row| cols.iter().map(|c| c[row.index()]).collect())
            .collect();

        let comp = Composites::new(&mut g, &robot);
        let upper_m = mass_matrix(&mut g, &robot, &comp);
        let dof = robot.dof();
        let mass = full(&upper_m);

        let (gravity, _) = newton_euler(&mut g, &robot, true, false);
        let (bias, cp) = newton_euler(&mut g, &robot, false, true);

        let jdot_qdot = jdot_qdot(&mut g, model, &robot, &fk, &cp);

        // M = L D L^T in the elimination order that makes each kernel cheapest.
        let on_base = robot
            .chain
            .iter()
            .take_while(
                |j| matches!(j, ChainJoint::Virtual(v) if robot.virtuals[*v].body.is_none()),
            )
            .count();
        let orders = elimination_orders(dof, on_base);
        let os = {
            let cands: Vec<_> = orders
                .iter()
                .map(|o| operational_space_inertia_ordered(&mut g, &upper_m, &jacobian, o))
                .collect();
            cheapest(&g, cands, |os| {
                let mut v = os.lambda.concat();
                v.extend(&os.mass_pivots);
                v.extend(&os.task_pivots);
                v
            })
        };
        let m = model.task_dim();
        let lambda = full(&os.lambda);

        // Full inverse dynamics, M^-1 and forward dynamics on the same graph (the factors of M
        // are the Lambda kernel's nodes, by hash-consing).
        let qdd: Vec<ExprId> = (0..dof).map(|k| g.input(&format!("qdd[{k}]"))).collect();
        let tau: Vec<ExprId> = (0..dof).map(|k| g.input(&format!("tau[{k}]"))).collect();
        let inverse_dynamics = forward_dynamics::inverse_dynamics(&mut g, &robot, &qdd);
        let zeros = vec![g.zero(); dof];
        let nonlinear = forward_dynamics::inverse_dynamics(&mut g, &robot, &zeros);
        let (inverse_pivots, mass_inverse) = cheapest_mass_inverse(&mut g, &upper_m, &orders);
        let (forward_pivots, fd) =
            cheapest_forward_dynamics(&mut g, &upper_m, &orders, &tau, &nonlinear);

        let mut k = Kernels {
            graph: g,
            n_real: model.n_real(),
            dof,
            task_dim: m,
            joint_names: model
                .chain
                .iter()
                .map(|&j| model.joint_name(j).to_owned())
                .collect(),
            q: robot.q.clone(),
            qd: robot.qd.clone(),
            pose,
            jacobian,
            mass,
            gravity,
            bias,
            jdot_qdot,
            lambda,
            mass_inverse_pivots: inverse_pivots,
            forward_dynamics_pivots: forward_pivots,
            mass_pivots: os.mass_pivots,
            task_pivots: os.task_pivots,
            task_diagonal: os.task_diagonal,
            qdd,
            tau,
            inverse_dynamics,
            mass_inverse,
            nonlinear,
            forward_dynamics: fd,
        };
        k.cancel_sums();
        k
    }

    /// The linear pass over every kernel, each kept in its cheapest form: the pass over all
    /// outputs at once ([`Graph::cancel_sums`] reuses the sums built for one kernel in the
    /// next), the pass over the kernel alone, or neither; then common factors pulled out where
    /// that saves operations, and one constant per written sum.
    fn cancel_sums(&mut self) {
        let all: Vec<ExprId> = Kernel::ALL
            .iter()
            .flat_map(|&kn| self.outputs(kn))
            .collect();
        let global = self.graph.cancel_sums(&all);
        let mut offset = 0;
        for kn in Kernel::ALL {
            let outs = self.outputs(kn);
            let mut best = outs.clone();
            let mut cost = self.graph.op_count(&outs).arithmetic();
            let together = global[offset..offset + outs.len()].to_vec();
            offset += outs.len();
            let alone = self.graph.cancel_sums(&outs);
            for cand in [together, alone] {
                let c = self.graph.op_count(&cand).arithmetic();
                if c < cost {
                    (best, cost) = (cand, c);
                }
            }
            // Common factors (a product is used once or not within one kernel).
            let factored = self.graph.factor_sums(&best);
            let factored = self.graph.cancel_sums(&factored);
            if self.graph.op_count(&factored).arithmetic() < cost {
                best = factored;
            }
            // One constant per written sum (a reused sum written inline brings its own).
            let best = self.graph.merge_inline_constants(&best);
            self.set_outputs(kn, &best);
        }
    }

    /// Replace the outputs of one kernel, given in the order of [`Kernels::outputs`].
    fn set_outputs(&mut self, kernel: Kernel, new: &[ExprId]) {
        let mut it = new.iter().copied();
        let mut vector = |v: &mut Vec<ExprId>| {
            for e in v.iter_mut() {
                *e = it.next().unwrap_or(*e);
            }
        };
        let full = |m: &mut Vec<Vec<ExprId>>, next: &mut dyn FnMut(&mut Vec<ExprId>)| {
            for row in m.iter_mut() {
                next(row);
            }
        };
        // a symmetric matrix: the upper triangle, mirrored
        fn symmetric(m: &mut [Vec<ExprId>], next: &mut dyn FnMut(&mut Vec<ExprId>)) {
            let n = m.len();
            let mut upper: Vec<ExprId> = (0..n).flat_map(|i| m[i][i..].to_vec()).collect();
            next(&mut upper);
            let mut it = upper.into_iter();
            for i in 0..n {
                for j in i..n {
                    if let Some(e) = it.next() {
                        m[i][j] = e;
                        m[j][i] = e;
                    }
                }
            }
        }
        match kernel {
            Kernel::Pose => full(&mut self.pose, &mut vector),
            Kernel::Jacobian => full(&mut self.jacobian, &mut vector),
            Kernel::MassMatrix => symmetric(&mut self.mass, &mut vector),
            Kernel::Gravity => vector(&mut self.gravity),
            Kernel::Bias => vector(&mut self.bias),
            Kernel::JdotQdot => vector(&mut self.jdot_qdot),
            Kernel::OperationalSpaceInertia => {
                symmetric(&mut self.lambda, &mut vector);
                vector(&mut self.mass_pivots);
                vector(&mut self.task_pivots);
                vector(&mut self.task_diagonal);
            }
            Kernel::InverseDynamics => vector(&mut self.inverse_dynamics),
            Kernel::MassMatrixInverse => {
                symmetric(&mut self.mass_inverse, &mut vector);
                vector(&mut self.mass_inverse_pivots);
            }
            Kernel::ForwardDynamics => {
                vector(&mut self.forward_dynamics);
                vector(&mut self.forward_dynamics_pivots);
            }
        }
    }

    /// The distinct output nodes of one kernel (symmetric matrices: upper triangle).
    pub fn outputs(&self, kernel: Kernel) -> Vec<ExprId> {
        match kernel {
            Kernel::Pose => self.pose.concat(),
            Kernel::Jacobian => self.jacobian.concat(),
            Kernel::MassMatrix => upper(&self.mass),
            Kernel::Gravity => self.gravity.clone(),
            Kernel::Bias => self.bias.clone(),
            Kernel::JdotQdot => self.jdot_qdot.clone(),
            Kernel::OperationalSpaceInertia => {
                let mut v = upper(&self.lambda);
                v.extend(&self.mass_pivots);
                v.extend(&self.task_pivots);
                v.extend(&self.task_diagonal);
                v
            }
            Kernel::InverseDynamics => self.inverse_dynamics.clone(),
            Kernel::MassMatrixInverse => {
                let mut v = upper(&self.mass_inverse);
                v.extend(&self.mass_inverse_pivots);
                v
            }
            Kernel::ForwardDynamics => {
                let mut v = self.forward_dynamics.clone();
                v.extend(&self.forward_dynamics_pivots);
                v
            }
        }
    }

    /// Operation count of one kernel after sharing.
    pub fn op_count(&self, kernel: Kernel) -> OpCount {
        self.graph.op_count(&self.outputs(kernel))
    }

    /// The graph's input vector for a configuration: `q` (n), `qd` (n+v; missing = 0);
    /// `qdd` and `tau` zero.
    pub fn inputs(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        self.inputs_with(q, qd, &[], &[])
    }

    /// The graph's input vector for `q` (n), `qd`, `qdd` and `tau` (n+v each; missing = 0).
    pub fn inputs_with(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.graph.inputs().len()];
        for (nodes, values) in [
            (&self.q, q),
            (&self.qd, qd),
            (&self.qdd, qdd),
            (&self.tau, tau),
        ] {
            for (i, &e) in nodes.iter().enumerate() {
                if let crate::expr::Node::Input(k) = *self.graph.node(e) {
                    x[k as usize] = values.get(i).copied().unwrap_or(0.0);
                }
            }
        }
        x
    }

    /// Evaluate a vector of nodes with the interpreter at `q`, `qd`, `qdd` and `tau`.
    pub fn eval_vector_with(
        &self,
        v: &[ExprId],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &[f64],
    ) -> Vec<f64> {
        self.graph.eval(v, &self.inputs_with(q, qd, qdd, tau))
    }

    /// Evaluate one kernel's outputs (as listed by [`Kernels::outputs`]) with the interpreter.
    pub fn eval(&self, kernel: Kernel, q: &[f64], qd: &[f64]) -> Vec<f64> {
        self.graph.eval(&self.outputs(kernel), &self.inputs(q, qd))
    }

    /// Evaluate a matrix of nodes with the interpreter.
    pub fn eval_matrix(&self, m: &[Vec<ExprId>], q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
        let flat: Vec<ExprId> = m.concat();
        let vals = self.graph.eval(&flat, &self.inputs(q, qd));
        let cols = m.first().map_or(0, |r| r.len());
        vals.chunks(cols.max(1)).map(|c| c.to_vec()).collect()
    }

    /// Evaluate a vector of nodes with the interpreter.
    pub fn eval_vector(&self, v: &[ExprId], q: &[f64], qd: &[f64]) -> Vec<f64> {
        self.graph.eval(v, &self.inputs(q, qd))
    }
}

//! All kernels of one robot on one shared graph: the forward kinematics is built once and
//! shared by the pose, the Jacobian, `Jdot qd` and Lambda; the composite inertias by M and
//! Lambda.

use vjoint_model::Model;

use super::dynamics::{Composites, mass_matrix, newton_euler};
use super::factor::{Ldl, operational_space_inertia};
use super::forward_dynamics::{self, MassInverse};
use super::kinematics::{ForwardKinematics, mat_vec};
use super::robot::SymRobot;
use super::spatial::*;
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
    /// Pivots of `M = L D L^T` (n+v).
    pub mass_pivots: Vec<ExprId>,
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
            .map(|row| cols.iter().map(|c| c[row.twist_index()]).collect())
            .collect();

        let comp = Composites::new(&mut g, &robot);
        let upper_m = mass_matrix(&mut g, &robot, &comp);
        let dof = robot.dof();
        let mass: Vec<Vec<ExprId>> = (0..dof)
            .map(|i| {
                (0..dof)
                    .map(|j| if i <= j { upper_m[i][j] } else { upper_m[j][i] })
                    .collect()
            })
            .collect();

        let (gravity, _) = newton_euler(&mut g, &robot, true, false);
        let (bias, cp) = newton_euler(&mut g, &robot, false, true);

        // Jdot qd: classical acceleration of the control point with qdd = 0.
        let off = vconst(&mut g, robot.cp_offset);
        let rel = cp.relative_acceleration(&mut g, off);
        let ap = vadd(&mut g, cp.vd, rel);
        let (rot, _) = fk.frame(&mut g, robot.cp_body);
        let ap0 = mat_vec(&mut g, &rot, ap);
        let aw0 = mat_vec(&mut g, &rot, cp.wd);
        let full = [ap0[0], ap0[1], ap0[2], aw0[0], aw0[1], aw0[2]];
        let jdot_qdot = model
            .task_rows
            .iter()
            .map(|row| full[row.twist_index()])
            .collect();

        let os = operational_space_inertia(&mut g, &upper_m, &jacobian);
        let m = model.task_dim();
        let lambda = (0..m)
            .map(|i| {
                (0..m)
                    .map(|j| {
                        if i <= j {
                            os.lambda[i][j]
                        } else {
                            os.lambda[j][i]
                        }
                    })
                    .collect()
            })
            .collect();

        // Full inverse dynamics, M^-1 and forward dynamics on the same graph (the factors of M
        // are the Lambda kernel's nodes, by hash-consing).
        let qdd: Vec<ExprId> = (0..dof).map(|k| g.input(&format!("qdd[{k}]"))).collect();
        let tau: Vec<ExprId> = (0..dof).map(|k| g.input(&format!("tau[{k}]"))).collect();
        let inverse_dynamics = forward_dynamics::inverse_dynamics(&mut g, &robot, &qdd);
        let zeros = vec![g.zero(); dof];
        let nonlinear = forward_dynamics::inverse_dynamics(&mut g, &robot, &zeros);
        let ldl = Ldl::new(&mut g, &upper_m);
        let inv = MassInverse::new(&mut g, &ldl);
        let mass_inverse = (0..dof)
            .map(|i| {
                (0..dof)
                    .map(|j| {
                        if i <= j {
                            inv.inverse[i][j]
                        } else {
                            inv.inverse[j][i]
                        }
                    })
                    .collect()
            })
            .collect();
        let fd = forward_dynamics::forward_dynamics(&mut g, &ldl, &tau, &nonlinear);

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

    /// Every output node, in one list (see [`Kernels::set_all_outputs`]).
    fn all_outputs(&self) -> Vec<ExprId> {
        let mut v = Vec::new();
        for m in [
            &self.pose,
            &self.jacobian,
            &self.mass,
            &self.lambda,
            &self.mass_inverse,
        ] {
            v.extend(m.concat());
        }
        for x in [
            &self.gravity,
            &self.bias,
            &self.jdot_qdot,
            &self.mass_pivots,
            &self.task_pivots,
            &self.task_diagonal,
            &self.inverse_dynamics,
            &self.forward_dynamics,
        ] {
            v.extend(x);
        }
        v
    }

    /// Replace every output node, in the order of [`Kernels::all_outputs`], keeping the old
    /// node of a kernel whose new nodes cost more operations.
    fn set_all_outputs(&mut self, new: &[ExprId]) {
        let mut it = new.iter().copied();
        let mut next = |m: &mut Vec<ExprId>| {
            for e in m.iter_mut() {
                *e = it.next().unwrap_or(*e);
            }
        };
        let mut mats = [
            std::mem::take(&mut self.pose),
            std::mem::take(&mut self.jacobian),
            std::mem::take(&mut self.mass),
            std::mem::take(&mut self.lambda),
            std::mem::take(&mut self.mass_inverse),
        ];
        for m in &mut mats {
            for row in m.iter_mut() {
                next(row);
            }
        }
        [
            self.pose,
            self.jacobian,
            self.mass,
            self.lambda,
            self.mass_inverse,
        ] = mats;
        next(&mut self.gravity);
        next(&mut self.bias);
        next(&mut self.jdot_qdot);
        next(&mut self.mass_pivots);
        next(&mut self.task_pivots);
        next(&mut self.task_diagonal);
        next(&mut self.inverse_dynamics);
        next(&mut self.forward_dynamics);
    }

    /// The linear pass ([`Graph::cancel_sums`]) over every output, kernel by kernel kept only
    /// where it does not cost operations.
    fn cancel_sums(&mut self) {
        let before: Vec<OpCount> = Kernel::ALL.iter().map(|&kn| self.op_count(kn)).collect();
        let old = self.all_outputs();
        let new = self.graph.cancel_sums(&old);
        let saved = self.clone_outputs();
        self.set_all_outputs(&new);
        let after: Vec<OpCount> = Kernel::ALL.iter().map(|&kn| self.op_count(kn)).collect();
        for (i, &kn) in Kernel::ALL.iter().enumerate() {
            if after[i].arithmetic() > before[i].arithmetic() {
                self.restore(kn, &saved);
            }
        }
        // Common factors, kernel by kernel (a product is used once or not within one kernel).
        for kn in Kernel::ALL {
            let outs = self.outputs(kn);
            let before = self.op_count(kn).arithmetic();
            let new = self.graph.factor_sums(&outs);
            let new = self.graph.cancel_sums(&new);
            let after = self.graph.op_count(&new).arithmetic();
            if after < before {
                let map: std::collections::HashMap<ExprId, ExprId> =
                    outs.iter().copied().zip(new).collect();
                self.remap(kn, &map);
            }
        }
        // One constant per written sum (a reused sum written inline brings its own).
        for kn in Kernel::ALL {
            let outs = self.outputs(kn);
            let new = self.graph.merge_inline_constants(&outs);
            let map: std::collections::HashMap<ExprId, ExprId> =
                outs.iter().copied().zip(new).collect();
            self.remap(kn, &map);
        }
    }

    /// Replace the output nodes of one kernel through `map`.
    fn remap(&mut self, kernel: Kernel, map: &std::collections::HashMap<ExprId, ExprId>) {
        let f = |v: &mut Vec<ExprId>| {
            for e in v.iter_mut() {
                if let Some(&n) = map.get(e) {
                    *e = n;
                }
            }
        };
        let fm = |m: &mut Vec<Vec<ExprId>>| m.iter_mut().for_each(f);
        match kernel {
            Kernel::Pose => fm(&mut self.pose),
            Kernel::Jacobian => fm(&mut self.jacobian),
            Kernel::MassMatrix => fm(&mut self.mass),
            Kernel::Gravity => f(&mut self.gravity),
            Kernel::Bias => f(&mut self.bias),
            Kernel::JdotQdot => f(&mut self.jdot_qdot),
            Kernel::OperationalSpaceInertia => {
                fm(&mut self.lambda);
                f(&mut self.mass_pivots);
                f(&mut self.task_pivots);
                f(&mut self.task_diagonal);
            }
            Kernel::InverseDynamics => f(&mut self.inverse_dynamics),
            Kernel::MassMatrixInverse => {
                fm(&mut self.mass_inverse);
                f(&mut self.mass_pivots);
            }
            Kernel::ForwardDynamics => {
                f(&mut self.forward_dynamics);
                f(&mut self.mass_pivots);
            }
        }
    }

    fn clone_outputs(&self) -> Kernels {
        Kernels {
            graph: Graph::new(),
            n_real: self.n_real,
            dof: self.dof,
            task_dim: self.task_dim,
            joint_names: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            pose: self.pose.clone(),
            jacobian: self.jacobian.clone(),
            mass: self.mass.clone(),
            gravity: self.gravity.clone(),
            bias: self.bias.clone(),
            jdot_qdot: self.jdot_qdot.clone(),
            lambda: self.lambda.clone(),
            mass_pivots: self.mass_pivots.clone(),
            task_pivots: self.task_pivots.clone(),
            task_diagonal: self.task_diagonal.clone(),
            qdd: Vec::new(),
            tau: Vec::new(),
            inverse_dynamics: self.inverse_dynamics.clone(),
            mass_inverse: self.mass_inverse.clone(),
            nonlinear: self.nonlinear.clone(),
            forward_dynamics: self.forward_dynamics.clone(),
        }
    }

    fn restore(&mut self, kernel: Kernel, saved: &Kernels) {
        match kernel {
            Kernel::Pose => self.pose = saved.pose.clone(),
            Kernel::Jacobian => self.jacobian = saved.jacobian.clone(),
            Kernel::MassMatrix => self.mass = saved.mass.clone(),
            Kernel::Gravity => self.gravity = saved.gravity.clone(),
            Kernel::Bias => self.bias = saved.bias.clone(),
            Kernel::JdotQdot => self.jdot_qdot = saved.jdot_qdot.clone(),
            Kernel::OperationalSpaceInertia => {
                self.lambda = saved.lambda.clone();
                self.mass_pivots = saved.mass_pivots.clone();
                self.task_pivots = saved.task_pivots.clone();
                self.task_diagonal = saved.task_diagonal.clone();
            }
            Kernel::InverseDynamics => self.inverse_dynamics = saved.inverse_dynamics.clone(),
            Kernel::MassMatrixInverse => {
                self.mass_inverse = saved.mass_inverse.clone();
                self.mass_pivots = saved.mass_pivots.clone();
            }
            Kernel::ForwardDynamics => {
                self.forward_dynamics = saved.forward_dynamics.clone();
                self.mass_pivots = saved.mass_pivots.clone();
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
                v.extend(&self.mass_pivots);
                v
            }
            Kernel::ForwardDynamics => {
                let mut v = self.forward_dynamics.clone();
                v.extend(&self.mass_pivots);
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

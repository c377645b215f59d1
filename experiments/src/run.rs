//! One closed-loop run: a controller (generated kernels) against the simulated real arm (the
//! faer reference as the plant), 1 kHz control on a 1 ms RK4 plant, with everything a reader
//! needs recorded per step and summarised.

use vjoint_runtime::{
    Controller, DlsWorkspace, PlainOscWorkspace, Robot, SdrWorkspace, TaskGains,
    VelocityToTorqueWorkspace, VirtualOscWorkspace, VirtualRrcWorkspace,
};
use vjoint_sim::{JointLimits, LimitCrossing, ModelError, Plant, ReferencePlant, Simulator};

pub use crate::plant::{PlantModel, PlantOptions};
use crate::scenario::Scenario;

/// The virtual joint state of a controller's workspace, for the record (`None` for controllers
/// without one).
pub trait VirtualView {
    /// Virtual positions by chain index (0 on real rows), if the controller integrates them.
    fn virtual_positions(&self) -> Option<Vec<f64>>;
}

impl<const D: usize, const M: usize> VirtualView for VirtualOscWorkspace<D, M> {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        Some(self.virtual_state.q.to_vec())
    }
}

impl<const D: usize, const M: usize> VirtualView for VirtualRrcWorkspace<D, M> {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        Some(self.virtual_state.q.to_vec())
    }
}

impl<W: VirtualView, const N: usize> VirtualView for VelocityToTorqueWorkspace<W, N> {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        self.outer.virtual_positions()
    }
}

impl<const M: usize> VirtualView for PlainOscWorkspace<M> {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        None
    }
}

impl VirtualView for DlsWorkspace {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        None
    }
}

impl VirtualView for SdrWorkspace {
    fn virtual_positions(&self) -> Option<Vec<f64>> {
        None
    }
}

/// Everything recorded at one control step (true state, not the measured one).
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Time (s).
    pub t: f64,
    /// Desired position of the control point (m).
    pub desired: [f64; 3],
    /// Actual position (m).
    pub actual: [f64; 3],
    /// Task error `[p_d - p; log(R_d R^T)]` restricted to the task rows (m, rad).
    pub error: Vec<f64>,
    /// Joint positions (rad).
    pub q: Vec<f64>,
    /// Joint velocities (rad/s).
    pub qd: Vec<f64>,
    /// Commanded torques (N m), after limits.
    pub tau: Vec<f64>,
    /// Determinant of the real task Jacobian (square tasks; else the product of its singular
    /// values).
    pub det: f64,
    /// Smallest singular value of the real task Jacobian.
    pub sigma_min: f64,
    /// The task error in the real arm's lost directions (see [`split_error`]).
    pub lost_error: f64,
    /// The task error in the other directions.
    pub other_error: f64,
    /// Virtual joint positions (chain order), if the controller has them.
    pub virtual_q: Option<Vec<f64>>,
    /// Whether a limit saturated the command.
    pub saturated: bool,
    /// Whether the controller reported a fault.
    pub fault: bool,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Ran to the end.
    Completed,
    /// Stopped early: non-finite state, runaway error or rates, or a plant failure.
    Diverged {
        /// When (s).
        t: f64,
        /// Why.
        reason: String,
    },
}

/// A whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: String,
    /// Whether the plant had noise, delay and friction.
    pub realistic: bool,
    /// Real joint names.
    pub joint_names: Vec<String>,
    /// Task row names.
    pub task_rows: Vec<String>,
    /// Chain index of each real joint.
    pub real_index: Vec<usize>,
    /// Per control step.
    pub records: Vec<Record>,
    /// How it ended.
    pub outcome: Outcome,
    /// The code that integrated the arm (the reference when a generated plant was asked for
    /// an arm without one, or with model error).
    pub plant_model: PlantModel,
    /// The plant's model error, if any (then the plant was the perturbed reference).
    pub model_error: Option<ModelError>,
    /// The first crossing of each joint's position and velocity limits (the plant reports
    /// them, [`vjoint_sim::Simulator::crossings`]); a run with any failed, whatever its
    /// error, as a real arm's limit switches would have stopped it.
    pub limits_crossed: Vec<LimitCrossing>,
}

impl Run {
    /// `<scenario>-<controller>[-noisy][-model-error-<seed>]`, the stem of the run's files
    /// (CSV and plots).
    pub fn stem(&self) -> String {
        format!(
            "{}-{}{}{}",
            self.scenario,
            self.controller,
            if self.realistic { "-noisy" } else { "" },
            self.model_error
                .map_or(String::new(), |e| format!("-model-error-{}", e.seed))
        )
    }
}

/// The determinant of a square matrix by Gaussian elimination with partial pivoting (0 for an
/// exactly singular one): the signed measure of the real Jacobian the runs, the tour and the
/// Python package record.
pub fn determinant(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let mut m = a.to_vec();
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap_or(c);
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..n {
            let f = m[r][c] / m[c][c];
            for k in c..n {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    det
}

/// The task error split into its part in the real arm's lost directions and the rest: the
/// lost directions are the left singular vectors of `J_r` whose singular value is below
/// [`LOST_DIRECTION_SIGMA`] (always at least the weakest one). Returns `(sigma_min, |e_lost|,
/// |e_other|)`.
pub fn split_error(j_real: &[Vec<f64>], e: &[f64]) -> (f64, f64, f64) {
    let m = j_real.len();
    let (values, vectors) =
        vjoint_analysis::spectrum::symmetric_eigen(&vjoint_analysis::spectrum::gram(j_real));
    let sigma_min = values.first().copied().unwrap_or(0.0).max(0.0).sqrt();
    let mut lost = vec![0.0; m];
    for (k, &v) in values.iter().enumerate() {
        if k > 0 && v.max(0.0).sqrt() >= LOST_DIRECTION_SIGMA {
            break;
        }
        let along: f64 = (0..m).map(|i| vectors[i][k] * e[i]).sum();
        for (i, l) in lost.iter_mut().enumerate() {
            *l += along * vectors[i][k];
        }
    }
    let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
    let lost_norm = norm(&mut lost.iter().copied());
    let other_norm = norm(&mut e.iter().zip(&lost).map(|(a, b)| a - b));
    (sigma_min, lost_norm, other_norm)
}

/// Singular values of `J_r` below this count as lost directions.
pub const LOST_DIRECTION_SIGMA: f64 = 0.02;

/// Rates above this (rad/s) mean the run has run away.
pub const RUNAWAY_RATE: f64 = 100.0;
/// A position error above this (m) means the run has run away.
pub const RUNAWAY_ERROR: f64 = 0.5;

/// A run that could not start (an invalid plant option, or a model that does not fit the
/// robot): no records, diverged at 0 with the reason.
fn failed_run<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    controller_name: &str,
    scenario: &Scenario,
    options: PlantOptions,
    model_error: Option<ModelError>,
    reason: String,
) -> Run
where
    R: Robot<N, D, M>,
{
    let info = robot.info();
    Run {
        scenario: scenario.name.clone(),
        controller: controller_name.to_string(),
        realistic: !options.is_ideal(),
        joint_names: real_joint_names(info),
        task_rows: info.task_rows.iter().map(|s| s.to_string()).collect(),
        real_index: info.real_index.to_vec(),
        records: Vec::new(),
        outcome: Outcome::Diverged { t: 0.0, reason },
        plant_model: PlantModel::Reference,
        model_error,
        limits_crossed: Vec::new(),
    }
}

fn real_joint_names<const N: usize, const D: usize, const M: usize>(
    info: &vjoint_runtime::RobotInfo<N, D, M>,
) -> Vec<String> {
    info.real_index
        .iter()
        .map(|&c| info.joint_names[c].to_string())
        .collect()
}

/// The plant of a run and the code that integrates it: the generated forward dynamics of the
/// real arm if `asked` for, compiled, and without model error (its parameters are compiled
/// in); else the faer reference of `model`, perturbed by `model_error` if given.
///
/// # Errors
/// An invalid model error, or a model the reference plant cannot take (the reason).
fn build_plant<const N: usize>(
    model: &vjoint_model::Model,
    asked: PlantModel,
    model_error: Option<ModelError>,
) -> Result<(Box<dyn Plant<N>>, PlantModel), String> {
    let generated = match (asked, model_error) {
        (PlantModel::Generated, None) => crate::robots::generated_plant::<N>(model).map(|(p, _)| p),
        _ => None,
    };
    if let Some(p) = generated {
        return Ok((p, PlantModel::Generated));
    }
    let perturbed = match model_error.map(|e| vjoint_sim::perturb(model, &e)) {
        None => None,
        Some(Ok(m)) => Some(m),
        Some(Err(e)) => return Err(format!("invalid plant option: {e}")),
    };
    let plant =
        ReferencePlant::<N>::new(perturbed.as_ref().unwrap_or(model)).map_err(|e| e.to_string())?;
    Ok((Box::new(plant), PlantModel::Reference))
}

/// Simulate `controller` on `scenario` with the robot's generated kernels in the controller
/// and, as the plant, the faer reference of `model` (default) or the generated forward
/// dynamics of the real arm (`options.model`, see [`PlantModel`]); with
/// `options.model_error`, the reference of the perturbed model (`vjoint_sim::perturb`) while
/// the controller keeps the nominal kernels. An invalid model error ends the run before its
/// first step, the reason in [`Run::outcome`].
#[allow(clippy::too_many_arguments)]
pub fn simulate<R, C, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &vjoint_model::Model,
    controller_name: &str,
    controller: &C,
    scenario: &Scenario,
    options: PlantOptions,
) -> Run
where
    R: Robot<N, D, M>,
    C: Controller<N, D, M>,
    C::Workspace: VirtualView,
{
    let info = robot.info();
    let mut q0 = [0.0; N];
    for (o, &x) in q0.iter_mut().zip(&scenario.q0) {
        *o = x;
    }
    let model_error = options.model_error.filter(|e| !e.is_none());
    let (plant, plant_model) = match build_plant::<N>(model, options.model, model_error) {
        Ok(built) => built,
        Err(reason) => {
            return failed_run(
                robot,
                controller_name,
                scenario,
                options,
                model_error,
                reason,
            );
        }
    };
    let mut sim = Simulator::new(plant, q0).with_limits(JointLimits {
        lower: info.position_lower,
        upper: info.position_upper,
        velocity: info.velocity_limit,
    });
    let mut limits_crossed: Vec<LimitCrossing> = Vec::new();
    if let Some(noise) = options.noise {
        sim = sim.with_noise(noise);
    }
    sim.delay_steps = options.delay_steps;
    sim.friction = [options.friction; N];
    let gains = TaskGains::uniform(info, 1.0, 1.0);
    let mut ws = controller.workspace();
    let steps = (scenario.duration() / sim.dt).round() as usize;
    let mut records = Vec::with_capacity(steps);
    let mut outcome = Outcome::Completed;
    for _ in 0..steps {
        let t = sim.t;
        let measured = sim.measure();
        let target = scenario.target(t);
        let out = controller.step(robot, &mut ws, &measured, &target);

        let truth = sim.state();
        for x in sim.crossings() {
            if !limits_crossed
                .iter()
                .any(|y| y.joint == x.joint && y.kind == x.kind)
            {
                limits_crossed.push(x);
            }
        }
        let pose = sim.plant.pose(&truth.q);
        let error = gains.pose_error(&pose, &target);
        let jac = robot.jacobian(&truth.q);
        let real: Vec<Vec<f64>> = jac
            .iter()
            .map(|row| info.real_index.iter().map(|&c| row[c]).collect())
            .collect();
        let (sigma_min, lost, other) = split_error(&real, &error);
        let det = if M == N { determinant(&real) } else { f64::NAN };
        records.push(Record {
            t,
            desired: target.position,
            actual: [pose[0][3], pose[1][3], pose[2][3]],
            error: error.to_vec(),
            q: truth.q.to_vec(),
            qd: truth.qd.to_vec(),
            tau: out.command.to_vec(),
            det,
            sigma_min,
            lost_error: lost,
            other_error: other,
            virtual_q: ws.virtual_positions(),
            saturated: out.any_saturated(),
            fault: out.fault.is_some(),
        });

        let perr = (0..3)
            .map(|i| (target.position[i] - pose[i][3]).powi(2))
            .sum::<f64>()
            .sqrt();
        let rate = truth.qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !perr.is_finite() || !rate.is_finite() {
            outcome = Outcome::Diverged {
                t,
                reason: "the state became non-finite".into(),
            };
            break;
        }
        if perr > RUNAWAY_ERROR {
            outcome = Outcome::Diverged {
                t,
                reason: format!("position error {perr:.2} m > {RUNAWAY_ERROR} m"),
            };
            break;
        }
        if rate > RUNAWAY_RATE {
            outcome = Outcome::Diverged {
                t,
                reason: format!("joint rate {rate:.0} rad/s > {RUNAWAY_RATE} rad/s"),
            };
            break;
        }
        if let Err(e) = sim.step(&out.command) {
            outcome = Outcome::Diverged {
                t,
                reason: e.to_string(),
            };
            break;
        }
    }
    Run {
        scenario: scenario.name.clone(),
        controller: controller_name.to_string(),
        realistic: !options.is_ideal(),
        joint_names: real_joint_names(info),
        task_rows: info.task_rows.iter().map(|s| s.to_string()).collect(),
        real_index: info.real_index.to_vec(),
        records,
        outcome,
        plant_model,
        model_error,
        limits_crossed,
    }
}

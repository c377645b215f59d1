//! Scenarios from Python: the shipped ones by name or a scenario file; their targets, start,
//! duration and controllers; runs on vjoint's own plant; and the summary (`vjoint simulate`'s
//! table) of a run integrated elsewhere (MuJoCo), from its joint trajectories.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vjoint_experiments::report::{self, Summary};
use vjoint_experiments::run::determinant;
use vjoint_experiments::run::{
    Outcome, PlantModel, RUNAWAY_ERROR, RUNAWAY_RATE, Record, Run, split_error,
};
use vjoint_experiments::scenarios::{self, Scenario as Inner};
use vjoint_experiments::{PlantChoice, RunOptions};
use vjoint_model::ChainJoint;

use crate::spec::Spec;
use crate::{Controller, Robot, SpecError};

/// A scenario: an arm, its start, the task path, the controllers that run it.
#[pyclass(module = "vjoint", frozen)]
pub struct Scenario {
    pub(crate) inner: Inner,
}

fn model_error(e: vjoint_model::SpecError) -> PyErr {
    let mut lines: Vec<String> = e.errors.iter().map(|d| d.to_string()).collect();
    lines.extend(e.warnings.iter().map(|d| d.to_string()));
    SpecError::new_err(lines.join("\n"))
}

fn pose_rows(pose: &[[f64; 4]; 4]) -> Vec<f64> {
    pose.iter().flatten().copied().collect()
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", &s.scenario)?;
    d.set_item("controller", &s.controller)?;
    d.set_item("realistic", s.realistic)?;
    d.set_item("status", &s.status)?;
    d.set_item("completed", s.completed)?;
    d.set_item("limits_crossed", s.limits_crossed.clone())?;
    d.set_item("passed", s.passed)?;
    d.set_item("max_error_mm", s.max_error_mm.to_vec())?;
    d.set_item("rms_error_mm", s.rms_error_mm.to_vec())?;
    d.set_item("max_orientation_error_mrad", s.max_orientation_error_mrad)?;
    d.set_item("lost_direction_error", s.lost_direction_error)?;
    d.set_item("other_directions_error", s.other_directions_error)?;
    d.set_item("peak_rate", s.peak_rate.clone())?;
    d.set_item("peak_acceleration", s.peak_acceleration)?;
    d.set_item("peak_torque", s.peak_torque)?;
    d.set_item("saturated_fraction", s.saturated_fraction)?;
    d.set_item("faults", s.faults)?;
    d.set_item("min_sigma", s.min_sigma)?;
    d.set_item("min_abs_det", s.min_abs_det)?;
    d.set_item("max_virtual", s.max_virtual)?;
    d.set_item("model_error_seed", s.model_error_seed)?;
    d.set_item("peak_rate_max", s.peak_rate_max.clone())?;
    d.set_item("table", report::table(std::slice::from_ref(s)))?;
    Ok(d)
}

/// A run as a dict: its summary and the records as arrays (`t` (T,), `q`, `qd`, `tau` (T, n),
/// `desired`, `actual` (T, 3), `error` (T, m), `sigma_min` (T,), `saturated`, `fault` (T,)).
pub fn run_dict<'py>(py: Python<'py>, run: &Run) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let summary = report::summarize(run);
    d.set_item("summary", summary_dict(py, &summary)?)?;
    d.set_item("controller", &run.controller)?;
    let rows = run.records.len();
    let col = |f: &dyn Fn(&Record) -> f64| -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, run.records.iter().map(f).collect())
    };
    let mat = |f: &dyn Fn(&Record) -> Vec<f64>, width: usize| -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = run.records.iter().flat_map(f).collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([rows, width])?
            .into_any())
    };
    let n = run.joint_names.len();
    let m = run.task_rows.len();
    d.set_item("t", col(&|r| r.t))?;
    d.set_item("q", mat(&|r| r.q.clone(), n)?)?;
    d.set_item("qd", mat(&|r| r.qd.clone(), n)?)?;
    d.set_item("tau", mat(&|r| r.tau.clone(), n)?)?;
    d.set_item("desired", mat(&|r| r.desired.to_vec(), 3)?)?;
    d.set_item("actual", mat(&|r| r.actual.to_vec(), 3)?)?;
    d.set_item("error", mat(&|r| r.error.clone(), m)?)?;
    d.set_item("sigma_min", col(&|r| r.sigma_min))?;
    d.set_item(
        "saturated",
        PyArray1::from_vec(py, run.records.iter().map(|r| r.saturated).collect()),
    )?;
    d.set_item(
        "fault",
        PyArray1::from_vec(py, run.records.iter().map(|r| r.fault).collect()),
    )?;
    Ok(d)
}

#[pymethods]
impl Scenario {
    /// A shipped scenario by name (`wrist`, `combined`, `planar2`, `yardstick`, `ur5e_wrist`,
    /// `panda_elbow`) or a scenario file (`FILE.toml`), as `vjoint simulate` takes it.
    #[new]
    fn new(name_or_file: &str) -> PyResult<Self> {
        let inner = scenarios::resolve(name_or_file).map_err(model_error)?;
        Ok(Scenario { inner })
    }
    /// Short name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// One-line title.
    #[getter]
    fn title(&self) -> String {
        self.inner.title.clone()
    }
    /// What it shows.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }
    /// The arm's spec.
    #[getter]
    fn spec(&self) -> Spec {
        let text = vjoint_generated::SPECS
            .iter()
            .find(|(p, _)| self.inner.spec_file.ends_with(p))
            .map(|(_, t)| t.to_string())
            .or_else(|| std::fs::read_to_string(&self.inner.spec_file).ok())
            .unwrap_or_default();
        Spec::from_model(self.inner.model.clone(), text, self.inner.spec_file.clone())
    }
    /// Start configuration of the real joints (n,).
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.q0)
    }
    /// Simulated time (s): the path and the settling time after it.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// Control period and integration step of vjoint's plant (s).
    #[getter]
    fn dt(&self) -> f64 {
        vjoint_experiments::controllers::DT
    }
    /// The controllers the scenario runs, in order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner
            .controllers
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }
    /// The target at time `t`: `(pose (4, 4), velocity (6,), acceleration (6,))`.
    #[allow(clippy::type_complexity)]
    fn target<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let target = self.inner.target(t);
        let mut pose = [[0.0; 4]; 4];
        for i in 0..3 {
            pose[i][..3].copy_from_slice(&target.rotation[i]);
            pose[i][3] = target.position[i];
        }
        pose[3][3] = 1.0;
        Ok((
            PyArray1::from_vec(py, pose_rows(&pose))
                .reshape([4, 4])?
                .into_any(),
            PyArray1::from_slice(py, &target.velocity),
            PyArray1::from_slice(py, &target.acceleration),
        ))
    }
    /// The controller `name` on `robot` with this scenario's gain overrides.
    fn controller(&self, robot: &Robot, name: &str) -> PyResult<Controller> {
        let gains = self
            .inner
            .controllers
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.gains.clone())
            .unwrap_or_default();
        Controller::with_gains(robot, name, &gains)
    }

    /// Run the scenario on vjoint's own plant (RK4), exactly as `vjoint simulate` does
    /// (`vjoint_experiments::run_scenario`): one dict per run (see `run_dict`).
    /// `controllers`: names (default the scenario's own, with its gain overrides); `plant`:
    /// `"ideal"`, `"realistic"`, `"both"`, `"model-error"` (default the scenario's);
    /// `plant_model`: `"reference"` or `"generated"` (default the scenario's).
    #[pyo3(signature = (controllers = None, plant = None, plant_model = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        controllers: Option<Vec<String>>,
        plant: Option<&str>,
        plant_model: Option<&str>,
    ) -> PyResult<Bound<'py, PyList>> {
        let plants = match plant {
            None => None,
            Some("ideal") => Some(PlantChoice::Ideal),
            Some("realistic") => Some(PlantChoice::Realistic),
            Some("both") => Some(PlantChoice::Both),
            Some("model-error") => Some(PlantChoice::ModelError),
            Some(other) => {
                return Err(SpecError::new_err(format!(
                    "plant: {other:?} is not one of \"ideal\", \"realistic\", \"both\", \"model-error\""
                )));
            }
        };
        let plant_model = match plant_model {
            None => None,
            Some("reference") => Some(PlantModel::Reference),
            Some("generated") => Some(PlantModel::Generated),
            Some(other) => {
                return Err(SpecError::new_err(format!(
                    "plant_model: {other:?} is not one of \"reference\", \"generated\""
                )));
            }
        };
        let options = RunOptions {
            controllers: controllers.unwrap_or_default(),
            plants,
            plant_model,
        };
        let runs = py
            .detach(|| vjoint_experiments::run_scenario(&self.inner, &options))
            .map_err(|e| SpecError::new_err(e.to_string()))?;
        let out = PyList::empty(py);
        for run in &runs {
            out.append(run_dict(py, run)?)?;
        }
        Ok(out)
    }

    /// The summary (`vjoint simulate`'s table row and its figures) of a run of `controller`
    /// integrated elsewhere: the true joint positions and rates `q`, `qd` (T, n) and the
    /// commands `tau` (T, n) at the control instants `k dt`, with per-step `saturated` and
    /// `fault` flags (T,) bool. The same runaway checks end it early.
    #[pyo3(signature = (controller, q, qd, tau, saturated, fault, plant = "mujoco"))]
    #[allow(clippy::too_many_arguments)]
    fn summarize<'py>(
        &self,
        py: Python<'py>,
        controller: &str,
        q: PyReadonlyArray2<'py, f64>,
        qd: PyReadonlyArray2<'py, f64>,
        tau: PyReadonlyArray2<'py, f64>,
        saturated: PyReadonlyArray1<'py, bool>,
        fault: PyReadonlyArray1<'py, bool>,
        plant: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let run = self.external_run(controller, &q, &qd, &tau, &saturated, &fault)?;
        let mut summary = report::summarize(&run);
        if !plant.is_empty() {
            summary.status = format!("{} [{plant}]", summary.status);
        }
        summary_dict(py, &summary)
    }
}

impl Scenario {
    fn external_run(
        &self,
        controller: &str,
        q: &PyReadonlyArray2<'_, f64>,
        qd: &PyReadonlyArray2<'_, f64>,
        tau: &PyReadonlyArray2<'_, f64>,
        saturated: &PyReadonlyArray1<'_, bool>,
        fault: &PyReadonlyArray1<'_, bool>,
    ) -> PyResult<Run> {
        let model = &self.inner.model;
        let n = model.n_real();
        let (q, qd, tau) = (q.as_array(), qd.as_array(), tau.as_array());
        let (saturated, fault) = (saturated.as_array(), fault.as_array());
        let steps = q.shape()[0];
        for (name, shape) in [("q", q.shape()), ("qd", qd.shape()), ("tau", tau.shape())] {
            if shape != [steps, n] {
                return Err(SpecError::new_err(format!(
                    "{name}: expected shape ({steps}, {n}), got {shape:?}"
                )));
            }
        }
        if saturated.len() != steps || fault.len() != steps {
            return Err(SpecError::new_err(format!(
                "saturated, fault: expected shape ({steps},), got ({},) and ({},)",
                saturated.len(),
                fault.len()
            )));
        }
        let real_cols: Vec<usize> = model
            .chain
            .iter()
            .enumerate()
            .filter(|(_, j)| matches!(j, ChainJoint::Real(_)))
            .map(|(k, _)| k)
            .collect();
        let twist: Vec<usize> = model.task_rows.iter().map(|r| r.index()).collect();
        let mut records = Vec::with_capacity(steps);
        let mut outcome = Outcome::Completed;
        let dt = vjoint_experiments::controllers::DT;
        for k in 0..steps {
            let t = k as f64 * dt;
            let qk: Vec<f64> = q.row(k).to_vec();
            let aug = model.augment(&qk, 0.0);
            let pose = vjoint_reference::to_rows(&vjoint_reference::pose(model, &aug));
            let target = self.inner.target(t);
            let mut r = [[0.0; 3]; 3];
            let mut e6 = [0.0; 6];
            for i in 0..3 {
                r[i].copy_from_slice(&pose[i][..3]);
                e6[i] = target.position[i] - pose[i][3];
            }
            let eo = vjoint_runtime::linalg::orientation_error(&target.rotation, &r);
            e6[3..].copy_from_slice(&eo);
            let error: Vec<f64> = twist.iter().map(|&i| e6[i]).collect();
            let jac = vjoint_reference::to_rows(&vjoint_reference::task_jacobian(model, &aug));
            let real: Vec<Vec<f64>> = jac
                .iter()
                .map(|row| real_cols.iter().map(|&c| row[c]).collect())
                .collect();
            let (sigma_min, lost, other) = split_error(&real, &error);
            let det = if real.len() == n {
                determinant(&real)
            } else {
                f64::NAN
            };
            let qdk: Vec<f64> = qd.row(k).to_vec();
            records.push(Record {
                t,
                desired: target.position,
                actual: [pose[0][3], pose[1][3], pose[2][3]],
                error,
                q: qk,
                qd: qdk.clone(),
                tau: tau.row(k).to_vec(),
                det,
                sigma_min,
                lost_error: lost,
                other_error: other,
                virtual_q: None,
                saturated: saturated[k],
                fault: fault[k],
            });
            let perr = (0..3).map(|i| e6[i] * e6[i]).sum::<f64>().sqrt();
            let rate = qdk.iter().fold(0.0f64, |m, v| m.max(v.abs()));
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
        }
        Ok(Run {
            scenario: self.inner.name.clone(),
            controller: controller.to_string(),
            realistic: false,
            joint_names: model.joints.iter().map(|j| j.name.clone()).collect(),
            task_rows: model
                .task_rows
                .iter()
                .map(|r| r.name().to_string())
                .collect(),
            real_index: real_cols,
            records,
            outcome,
            plant_model: PlantModel::Reference,
            model_error: None,
            limits_crossed: Vec::new(),
        })
    }
}

fn summary_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Summary> {
    fn get<'py, T: for<'a> pyo3::FromPyObject<'a, 'py>>(
        d: &Bound<'py, PyDict>,
        k: &str,
    ) -> PyResult<T> {
        match d.get_item(k)? {
            Some(v) => v.extract::<T>().map_err(|_| {
                SpecError::new_err(format!("table: summary field {k:?} has the wrong type"))
            }),
            None => Err(SpecError::new_err(format!(
                "table: summary field {k:?} is missing"
            ))),
        }
    }
    Ok(Summary {
        scenario: get(d, "scenario")?,
        controller: get(d, "controller")?,
        realistic: get(d, "realistic")?,
        model_error_seed: get(d, "model_error_seed")?,
        status: get(d, "status")?,
        completed: get(d, "completed")?,
        limits_crossed: get(d, "limits_crossed")?,
        passed: get(d, "passed")?,
        max_error_mm: get(d, "max_error_mm")?,
        rms_error_mm: get(d, "rms_error_mm")?,
        max_orientation_error_mrad: get(d, "max_orientation_error_mrad")?,
        lost_direction_error: get(d, "lost_direction_error")?,
        other_directions_error: get(d, "other_directions_error")?,
        peak_rate: get(d, "peak_rate")?,
        peak_rate_max: get(d, "peak_rate_max")?,
        peak_acceleration: get(d, "peak_acceleration")?,
        peak_torque: get(d, "peak_torque")?,
        saturated_fraction: get(d, "saturated_fraction")?,
        faults: get(d, "faults")?,
        min_sigma: get(d, "min_sigma")?,
        min_abs_det: get(d, "min_abs_det")?,
        max_virtual: get(d, "max_virtual")?,
    })
}

/// The table `vjoint simulate` prints, for a list of summaries (from `Scenario.run` or
/// `Scenario.summarize`).
#[pyfunction]
pub fn table(summaries: Vec<Bound<'_, PyDict>>) -> PyResult<String> {
    let rows = summaries
        .iter()
        .map(summary_from_dict)
        .collect::<PyResult<Vec<_>>>()?;
    Ok(report::table(&rows))
}

//! # vjoint (Python)
//!
//! The Python module `vjoint._vjoint`, re-exported by the package `vjoint`: robot specs (load,
//! import, check, suggest, generate, MJCF export), robots on the reference or the generated
//! kernels (single and batch forms), the controllers, and scenario runs. Every number comes
//! from the same Rust code the CLI runs.
//!
//! Errors are Python exceptions carrying the CLI's one-line messages: [`SpecError`] (a
//! `ValueError`) for bad specs and arguments, [`KernelError`] (an `ArithmeticError`) for a
//! failed factorisation (a singular task Jacobian, say). Nothing here panics on any input: every
//! size is checked before a kernel runs.
#![warn(missing_docs)]
// Matrix code indexes by row and column on purpose (as in the other crates).
#![allow(clippy::needless_range_loop)]

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyArithmeticError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

mod arrays;
mod controller;
mod kernels;
mod robot;
mod scenario;
mod spec;

use arrays::{MAX_ROW, batch, batch_row, matrix4, vector};

use kernels::{Kernel, extra_inputs, output_shape};
use robot::DynRobot;
pub use spec::Spec;

create_exception!(
    vjoint,
    SpecError,
    PyValueError,
    "A rejected spec, scenario or argument (the CLI's one-line message, exit status 2 there)."
);
create_exception!(
    vjoint,
    KernelError,
    PyArithmeticError,
    "A kernel that could not produce its result: a singular task Jacobian (Lambda), a mass matrix that is not positive definite, a NaN input."
);

fn kernel_error(e: vjoint_runtime::KernelError) -> PyErr {
    KernelError::new_err(e.to_string())
}

/// A robot: the kernels of one spec, generated (the shipped robots) or the faer reference.
///
/// `q` holds the real joint positions (`n`, virtual joints at zero); `qd`, `qdd`, `tau` are
/// augmented, chain order (`dof`). Each kernel has a batch form `<name>_batch` over an `(N, n)`
/// array of configurations (and `(N, dof)` arrays for the others).
#[pyclass(module = "vjoint", frozen)]
pub struct Robot {
    inner: Box<dyn DynRobot>,
    spec: Spec,
}

impl Robot {
    fn single<'py>(
        &self,
        py: Python<'py>,
        kernel: Kernel,
        q: &Bound<'py, PyAny>,
        extra: &[&Bound<'py, PyAny>],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let dims = self.inner.dims();
        let (n, dof, _) = dims;
        let q = vector(q, "q", n)?;
        let names = extra_inputs(kernel);
        let mut bufs = [[0.0; MAX_ROW]; 2];
        for (k, obj) in extra.iter().enumerate() {
            bufs[k] = vector(obj, names[k], dof)?;
        }
        let shape = output_shape(kernel, dims);
        let size: usize = shape.iter().product();
        let mut out = [0.0; MAX_ROW * MAX_ROW];
        let inputs: [&[f64]; 2] = [&bufs[0][..dof], &bufs[1][..dof]];
        self.inner
            .evaluate(kernel, &q[..n], &inputs[..names.len()], &mut out[..size])
            .map_err(kernel_error)?;
        arrays::new_array(py, shape, &out[..size])
    }

    fn batched<'py>(
        &self,
        py: Python<'py>,
        kernel: Kernel,
        q: &Bound<'py, PyAny>,
        extra: &[&Bound<'py, PyAny>],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let dims = self.inner.dims();
        let (n, dof, _) = dims;
        let qs = batch(q, "q", None, n)?;
        let rows = qs.shape()[0];
        let names = extra_inputs(kernel);
        let mut others = Vec::with_capacity(extra.len());
        for (k, obj) in extra.iter().enumerate() {
            others.push(batch(obj, names[k], Some(rows), dof)?);
        }
        let shape = output_shape(kernel, dims);
        let size: usize = shape.iter().product();
        let mut full = vec![rows];
        full.extend(&shape);
        let out = PyArrayDyn::<f64>::zeros(py, full, false);
        {
            let qs = qs.try_readonly()?;
            let qv = qs.as_array();
            let others: Vec<_> = others
                .iter()
                .map(|a| a.try_readonly())
                .collect::<Result<_, _>>()?;
            let views: Vec<_> = others.iter().map(|a| a.as_array()).collect();
            let mut rw = out.try_readwrite()?;
            let slice = rw.as_slice_mut()?;
            // The generated batch kernels where the robot has them (bit for bit the loop below;
            // the robots of `vjoint_generated::BATCH_ROBOTS`, the PUMA 560 arms).
            let q_flat: Vec<f64> = qv.iter().copied().collect();
            let extra_flat: Vec<Vec<f64>> =
                views.iter().map(|v| v.iter().copied().collect()).collect();
            let extra_refs: Vec<&[f64]> = extra_flat.iter().map(Vec::as_slice).collect();
            let status = self.inner.batch(kernel, &q_flat, &extra_refs, slice);
            if let Some((k, Err(e))) = status
                .iter()
                .flatten()
                .enumerate()
                .find(|(_, s)| s.is_err())
            {
                return Err(KernelError::new_err(format!("row {k}: {e}")));
            }
            let rest = if status.is_some() { 0 } else { rows };
            for (k, chunk) in slice.chunks_exact_mut(size.max(1)).enumerate().take(rest) {
                let q = batch_row(&qv, k);
                let mut bufs = [[0.0; MAX_ROW]; 2];
                for (b, v) in bufs.iter_mut().zip(&views) {
                    *b = batch_row(v, k);
                }
                let inputs: [&[f64]; 2] = [&bufs[0][..dof], &bufs[1][..dof]];
                self.inner
                    .evaluate(kernel, &q[..n], &inputs[..names.len()], chunk)
                    .map_err(|e| KernelError::new_err(format!("row {k}: {e}")))?;
            }
        }
        Ok(out)
    }
}

#[pymethods]
impl Robot {
    /// The robot of `spec`: `backend="generated"` (its compiled kernels; the shipped robots
    /// only), `"reference"` (the faer reference) or `"auto"` (generated when compiled).
    #[new]
    #[pyo3(signature = (spec, backend = "auto"))]
    fn new(spec: &Spec, backend: &str) -> PyResult<Self> {
        let model = &spec.model;
        let inner = match backend {
            "generated" => robot::generated_robot(model).ok_or_else(|| {
                SpecError::new_err(format!(
                    "backend: {} is not among the compiled robots ({}); use backend=\"reference\"",
                    model.name,
                    vjoint_generated::SPECS
                        .iter()
                        .map(|(p, _)| p.rsplit('/').next().unwrap_or(p).trim_end_matches(".toml"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?,
            "reference" => robot::reference_robot(model).map_err(SpecError::new_err)?,
            "auto" => match robot::generated_robot(model) {
                Some(r) => r,
                None => robot::reference_robot(model).map_err(SpecError::new_err)?,
            },
            other => {
                return Err(SpecError::new_err(format!(
                    "backend: {other:?} is not one of \"auto\", \"generated\", \"reference\""
                )));
            }
        };
        Ok(Robot {
            inner,
            spec: spec.clone(),
        })
    }

    /// `generated (name)` or `reference`.
    #[getter]
    fn kernels(&self) -> String {
        self.inner.kernels()
    }
    /// The spec.
    #[getter]
    fn spec(&self) -> Spec {
        self.spec.clone()
    }
    /// Number of real joints.
    #[getter]
    fn n(&self) -> usize {
        self.inner.dims().0
    }
    /// Chain length (real + virtual joints).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dims().1
    }
    /// Number of task rows.
    #[getter]
    fn m(&self) -> usize {
        self.inner.dims().2
    }

    /// Control-point pose (4, 4), base frame.
    fn pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::Pose, q, &[])
    }
    /// Task Jacobian (m, dof), rows `[v; w]` restricted to the task rows.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::Jacobian, q, &[])
    }
    /// Augmented mass matrix (dof, dof).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::MassMatrix, q, &[])
    }
    /// Gravity torques (dof,): the torques that hold the arm still.
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::Gravity, q, &[])
    }
    /// Coriolis/centrifugal torques b(q, qd) (dof,).
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::Bias, q, &[qd])
    }
    /// `Jdot qd` on the task rows (m,).
    fn jdot_qdot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::JdotQdot, q, &[qd])
    }
    /// `Lambda = (J M^-1 J^T)^-1` (m, m); `KernelError` where the task Jacobian lost rank.
    fn operational_space_inertia<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::Lambda, q, &[])
    }
    /// `tau = M qdd + b + g` (dof,).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::InverseDynamics, q, &[qd, qdd])
    }
    /// `qdd = M^-1 (tau - b - g)` (dof,).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::ForwardDynamics, q, &[qd, tau])
    }
    /// `M^-1` (dof, dof).
    fn mass_matrix_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.single(py, Kernel::MassMatrixInverse, q, &[])
    }

    /// [`pose`] over an (N, n) array: (N, 4, 4).
    fn pose_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::Pose, q, &[])
    }
    /// `jacobian` over an (N, n) array: (N, m, dof).
    fn jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::Jacobian, q, &[])
    }
    /// `mass_matrix` over an (N, n) array: (N, dof, dof).
    fn mass_matrix_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::MassMatrix, q, &[])
    }
    /// `gravity` over an (N, n) array: (N, dof).
    fn gravity_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::Gravity, q, &[])
    }
    /// `bias` over (N, n) and (N, dof) arrays: (N, dof).
    fn bias_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::Bias, q, &[qd])
    }
    /// `jdot_qdot` over (N, n) and (N, dof) arrays: (N, m).
    fn jdot_qdot_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::JdotQdot, q, &[qd])
    }
    /// `operational_space_inertia` over an (N, n) array: (N, m, m).
    fn operational_space_inertia_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::Lambda, q, &[])
    }
    /// `inverse_dynamics` over (N, n), (N, dof), (N, dof) arrays: (N, dof).
    fn inverse_dynamics_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::InverseDynamics, q, &[qd, qdd])
    }
    /// `forward_dynamics` over (N, n), (N, dof), (N, dof) arrays: (N, dof).
    fn forward_dynamics_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::ForwardDynamics, q, &[qd, tau])
    }
    /// `mass_matrix_inverse` over an (N, n) array: (N, dof, dof).
    fn mass_matrix_inverse_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.batched(py, Kernel::MassMatrixInverse, q, &[])
    }

    /// The full six-row geometric Jacobian `[v; w]` (6, dof) of the control point, from the
    /// faer reference whatever the backend (for comparisons with other engines).
    fn full_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let model = &self.spec.model;
        let n = model.n_real();
        let q = vector(q, "q", n)?;
        let j = vjoint_reference::jacobian(model, &model.augment(&q[..n], 0.0));
        let rows = vjoint_reference::to_rows(&j);
        let flat: Vec<f64> = rows.into_iter().flatten().collect();
        PyArray1::from_vec(py, flat).reshape(vec![6, model.dof()])
    }

    /// Seconds per call of `kernel` (`"pose"`, `"jacobian"`, `"mass_matrix"`, `"gravity"`)
    /// timed inside Rust over `iterations` calls: what a Python call costs above it is the
    /// binding's overhead (python/examples/overhead.py).
    fn time_in_rust(&self, kernel: &str, q: &Bound<'_, PyAny>, iterations: usize) -> PyResult<f64> {
        let kernel = match kernel {
            "pose" => Kernel::Pose,
            "jacobian" => Kernel::Jacobian,
            "mass_matrix" => Kernel::MassMatrix,
            "gravity" => Kernel::Gravity,
            other => {
                return Err(SpecError::new_err(format!(
                    "time_in_rust: kernel {other:?} is not one of pose, jacobian, mass_matrix, gravity"
                )));
            }
        };
        let dims = self.inner.dims();
        let q = vector(q, "q", dims.0)?;
        let size: usize = output_shape(kernel, dims).iter().product();
        let mut out = [0.0; MAX_ROW * MAX_ROW];
        let start = std::time::Instant::now();
        for _ in 0..iterations {
            let q = std::hint::black_box(&q[..dims.0]);
            let _ = self.inner.evaluate(kernel, q, &[], &mut out[..size]);
            std::hint::black_box(&out);
        }
        Ok(start.elapsed().as_secs_f64() / iterations.max(1) as f64)
    }

    fn __repr__(&self) -> String {
        let (n, d, m) = self.inner.dims();
        format!(
            "Robot({:?}, kernels={:?}, n={n}, dof={d}, m={m})",
            self.spec.model.name,
            self.inner.kernels()
        )
    }
}

/// A controller on a robot, as `vjoint simulate` configures it (same defaults; gains
/// overridden by keyword). `step(q, qd, target)` returns the joint torques of one 1 ms period
/// (rate controllers run behind the scenarios' joint velocity loop); the workspace (virtual
/// state, integrators, inner-loop references) lives in the object.
#[pyclass(module = "vjoint")]
pub struct Controller {
    inner: Box<dyn controller::DynController>,
    name: String,
    n: usize,
}

#[pymethods]
impl Controller {
    /// `Controller(robot, name, **gains)`; `name` one of `vjoint.CONTROLLERS`, the gains those
    /// `vjoint.controller_defaults(name)` lists.
    #[new]
    #[pyo3(signature = (robot, name, **gains))]
    fn new(robot: &Robot, name: &str, gains: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let g = spec::parse_gains(name, gains)?;
        Controller::with_gains(robot, name, &g)
    }

    /// One control period: `q`, `qd` (n,) of the real arm, `target` the desired pose (4, 4);
    /// optional feed-forward `velocity` and `acceleration` (6,) twists `[v; w]`, desired
    /// `wrench` (6,) on force rows and the `measured_wrench` (6,). Returns the torques (n,).
    #[pyo3(signature = (q, qd, target, velocity = None, acceleration = None, wrench = None, measured_wrench = None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        target: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        measured_wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n;
        let q = vector(q, "q", n)?;
        let qd = vector(qd, "qd", n)?;
        let pose = matrix4(target, "target")?;
        let mut t = vjoint_runtime::TaskTarget::hold(&pose);
        let six = |o: Option<&Bound<'py, PyAny>>, name: &str| -> PyResult<[f64; 6]> {
            match o {
                Some(o) => Ok(arrays::array(&vector(o, name, 6)?)),
                None => Ok([0.0; 6]),
            }
        };
        t.velocity = six(velocity, "velocity")?;
        t.acceleration = six(acceleration, "acceleration")?;
        t.wrench = six(wrench, "wrench")?;
        let measured = six(measured_wrench, "measured_wrench")?;
        self.inner.step(&q[..n], &qd[..n], &t, &measured);
        Ok(PyArray1::from_slice(py, self.inner.command()))
    }

    /// Seconds per `step` timed inside Rust over `iterations` steps at one state (the
    /// workspace evolves as in a loop), for the binding's overhead.
    fn time_step_in_rust(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        iterations: usize,
    ) -> PyResult<f64> {
        let n = self.n;
        let q = vector(q, "q", n)?;
        let qd = vector(qd, "qd", n)?;
        let t = vjoint_runtime::TaskTarget::hold(&matrix4(target, "target")?);
        let start = std::time::Instant::now();
        for _ in 0..iterations {
            self.inner
                .step(std::hint::black_box(&q[..n]), &qd[..n], &t, &[0.0; 6]);
            std::hint::black_box(self.inner.command());
        }
        Ok(start.elapsed().as_secs_f64() / iterations.max(1) as f64)
    }

    /// The last command before saturation (n,).
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.raw())
    }
    /// The last command (n,).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.command())
    }
    /// Per joint: whether the last command was clipped to its effort limit (n,) bool.
    #[getter]
    fn saturated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, self.inner.saturated())
    }
    /// Why the last step could not produce its nominal command (`None`: it did); the command
    /// was then the safe output.
    #[getter]
    fn fault(&self) -> Option<String> {
        self.inner.fault().map(|f| match f {
            vjoint_runtime::Fault::NonFiniteInput => "non-finite input".to_string(),
            vjoint_runtime::Fault::Kernel(e) => format!("kernel: {e}"),
            vjoint_runtime::Fault::NonFiniteOutput => "non-finite output".to_string(),
        })
    }
    /// `"torque"` (every controller here ends in joint torques; the rate controllers through
    /// the joint velocity loop) or `"velocity"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner.kind() {
            vjoint_runtime::CommandKind::Torque => "torque",
            vjoint_runtime::CommandKind::Velocity => "velocity",
        }
    }
    /// The controller's name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }
    /// A fresh workspace: virtual state, integrators and inner-loop references at zero.
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn __repr__(&self) -> String {
        format!("Controller({:?}, n={})", self.name, self.n)
    }
}

impl Controller {
    /// The controller `name` on `robot` with the gain overrides `g`.
    pub(crate) fn with_gains(
        robot: &Robot,
        name: &str,
        g: &vjoint_experiments::controllers::Gains,
    ) -> PyResult<Self> {
        let inner = robot
            .inner
            .controller(name, g)
            .map_err(SpecError::new_err)?;
        Ok(Controller {
            inner,
            name: name.to_string(),
            n: robot.inner.dims().0,
        })
    }
}

/// The gain names of controller `name` and their defaults (`None`: see the docstring of
/// `Controller`; `damped_joints`: the last three joints of a six-joint arm).
#[pyfunction]
fn controller_defaults<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    spec::defaults(py, name)
}

/// The module.
#[pymodule]
fn _vjoint(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("KernelError", py.get_type::<KernelError>())?;
    m.add_class::<Spec>()?;
    m.add_class::<Robot>()?;
    m.add_class::<Controller>()?;
    m.add("CONTROLLERS", PyList::new(py, controller::NAMES)?)?;
    m.add_function(wrap_pyfunction!(controller_defaults, m)?)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_function(wrap_pyfunction!(scenario::table, m)?)?;
    spec::register(m)?;
    Ok(())
}

//! Specs from Python: load, parse, import, the shipped ones; `check`, `suggest`, `generate`,
//! `export_mjcf`; and the controller gains given as keywords.

use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vjoint_experiments::controllers::{self, Gains, IntegralGains};
use vjoint_model::{Model, SpecError as ModelSpecError};

use crate::SpecError;

/// A validated robot spec: the model every other stage reads, with its TOML text.
#[pyclass(module = "vjoint", frozen)]
#[derive(Clone)]
pub struct Spec {
    pub(crate) model: Model,
    toml: String,
    file: String,
    warnings: Vec<String>,
}

/// The CLI's lines for a rejected spec (errors, then warnings), as one message.
fn spec_error(e: ModelSpecError) -> PyErr {
    let mut lines: Vec<String> = e.errors.iter().map(|d| d.to_string()).collect();
    lines.extend(e.warnings.iter().map(|d| d.to_string()));
    SpecError::new_err(lines.join("\n"))
}

impl Spec {
    /// A spec of an already validated model (a scenario's arm), with its text if known.
    pub(crate) fn from_model(model: Model, toml: String, file: String) -> Spec {
        Spec {
            model,
            toml,
            file,
            warnings: Vec::new(),
        }
    }
}

fn from_text(text: &str, file: &str) -> PyResult<Spec> {
    let checked = vjoint_model::from_toml_str(text, file).map_err(spec_error)?;
    Ok(Spec {
        model: checked.model,
        toml: text.to_string(),
        file: file.to_string(),
        warnings: checked.warnings.iter().map(|w| w.to_string()).collect(),
    })
}

/// Read and validate a spec file (TOML).
#[pyfunction]
fn load_spec(path: std::path::PathBuf) -> PyResult<Spec> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| SpecError::new_err(format!("{file}: error: cannot read the spec: {e}")))?;
    from_text(&text, &file)
}

/// Validate a spec given as TOML text (`file` names it in messages).
#[pyfunction]
#[pyo3(signature = (text, file = "<string>"))]
fn spec_from_toml(text: &str, file: &str) -> PyResult<Spec> {
    from_text(text, file)
}

/// The names of the shipped specs (`shipped_spec` takes them).
#[pyfunction]
fn shipped_specs() -> Vec<String> {
    vjoint_generated::SPECS
        .iter()
        .map(|(p, _)| shipped_name(p).to_string())
        .collect()
}

fn shipped_name(path: &str) -> &str {
    path.rsplit('/')
        .next()
        .unwrap_or(path)
        .trim_end_matches(".toml")
}

/// A shipped spec by name (`puma560`, `ur5e_plain`, ...): the specs the generated kernels were
/// built from, bundled in the package.
#[pyfunction]
fn shipped_spec(name: &str) -> PyResult<Spec> {
    match vjoint_generated::SPECS
        .iter()
        .find(|(p, _)| shipped_name(p) == name)
    {
        Some((path, text)) => from_text(text, path),
        None => Err(SpecError::new_err(format!(
            "shipped_spec: no shipped spec {name:?}; the shipped specs are {}",
            shipped_specs().join(", ")
        ))),
    }
}

/// Import a URDF file as a spec with URDF-style placements (as `vjoint import`): the movable
/// joints from `base` (default: the root) to `tip` (default: the single leaf).
#[pyfunction]
#[pyo3(signature = (path, base = None, tip = None, name = None))]
fn import_urdf(
    path: std::path::PathBuf,
    base: Option<String>,
    tip: Option<String>,
    name: Option<String>,
) -> PyResult<Spec> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| SpecError::new_err(format!("{file}: error: cannot read: {e}")))?;
    let opts = vjoint_urdf::ImportOptions { base, tip, name };
    let imported =
        vjoint_urdf::import(&text, &file, &opts).map_err(|e| SpecError::new_err(e.to_string()))?;
    from_text(&imported.spec_toml, &format!("{file} (imported)"))
}

#[pymethods]
impl Spec {
    /// Robot name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }
    /// The TOML text.
    #[getter]
    fn toml(&self) -> String {
        self.toml.clone()
    }
    /// Where the spec came from (file path or label).
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }
    /// The validation warnings, one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
    /// Number of real joints.
    #[getter]
    fn n_real(&self) -> usize {
        self.model.n_real()
    }
    /// Number of virtual joints.
    #[getter]
    fn n_virtual(&self) -> usize {
        self.model.n_virtual()
    }
    /// Chain length (real + virtual).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }
    /// The task rows (`x y z rx ry rz` keywords), task order.
    #[getter]
    fn task_rows(&self) -> Vec<&'static str> {
        self.model.task_rows.iter().map(|r| r.name()).collect()
    }
    /// The chain joints' names, chain order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .chain
            .iter()
            .map(|&j| self.model.joint_name(j).to_string())
            .collect()
    }
    /// Per chain joint: whether it is virtual.
    #[getter]
    fn is_virtual(&self) -> Vec<bool> {
        self.model
            .chain
            .iter()
            .map(|j| matches!(j, vjoint_model::ChainJoint::Virtual(_)))
            .collect()
    }
    /// Effort limit per real joint (`inf`: none).
    #[getter]
    fn effort_limit(&self) -> Vec<f64> {
        self.model
            .joints
            .iter()
            .map(|j| j.limits.effort.unwrap_or(f64::INFINITY))
            .collect()
    }
    /// The same spec without its virtual joints (the real arm), named `<name>_plain` as its
    /// compiled counterpart is.
    fn real_arm(&self) -> Spec {
        Spec {
            model: vjoint_experiments::robots::real_arm(&self.model),
            toml: String::new(),
            file: format!("{} (real arm)", self.file),
            warnings: Vec::new(),
        }
    }

    /// What `vjoint check` reports: a dict with `text` (its standard output), `warnings` (its
    /// coverage warnings) and `families` (the real arm's singular families: `label`,
    /// `condition`, `joints`, `loss`, `covered`, `points` with `q`, `sigma`, `lost_axis`).
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (text, warnings) = vjoint::cli::check::report(&self.model, Path::new(&self.file));
        let coverage = vjoint_analysis::coverage::check_rank_coverage(&self.model, 24);
        let out = PyDict::new(py);
        out.set_item("text", text)?;
        out.set_item("warnings", warnings)?;
        let families = PyList::empty(py);
        for fc in &coverage.families {
            let f = &fc.family;
            let d = PyDict::new(py);
            d.set_item("label", &f.label)?;
            d.set_item("condition", &f.condition)?;
            let joints: Vec<&str> = f
                .joints
                .iter()
                .map(|&i| self.model.joints[i].name.as_str())
                .collect();
            d.set_item("joints", joints)?;
            d.set_item(
                "loss",
                match f.loss {
                    vjoint_analysis::singular::Loss::Position => "position",
                    vjoint_analysis::singular::Loss::Orientation => "orientation",
                },
            )?;
            d.set_item("covered", fc.covered)?;
            d.set_item("augmented_sigma", fc.augmented_sigma.clone())?;
            let points = PyList::empty(py);
            for p in &f.points {
                let pd = PyDict::new(py);
                pd.set_item("q", numpy::PyArray1::from_slice(py, &p.q))?;
                pd.set_item("sigma", p.sigma)?;
                pd.set_item("lost_axis", p.lost_axis.to_vec())?;
                points.append(pd)?;
            }
            d.set_item("points", points)?;
            families.append(d)?;
        }
        out.set_item("families", families)?;
        Ok(out)
    }

    /// What `vjoint suggest` writes: the augmented spec (TOML text) with the fewest virtual
    /// joints restoring full rank at every singular family.
    fn suggest(&self) -> PyResult<String> {
        if self.toml.is_empty() {
            return Err(SpecError::new_err(format!(
                "{}: suggest needs the spec's TOML text (load the spec from a file or text)",
                self.file
            )));
        }
        let analysis = vjoint_analysis::singular::analyse(
            &self.model,
            &vjoint_analysis::singular::SearchOptions::default(),
        );
        let proposal =
            vjoint_analysis::suggest::suggest(&self.model, &self.toml, &self.file, analysis)
                .map_err(SpecError::new_err)?;
        if !proposal.covered.iter().all(|&c| c) {
            return Err(SpecError::new_err(format!(
                "{}: error: suggest: the proposed layout leaves a family rank deficient",
                self.file
            )));
        }
        Ok(proposal.spec)
    }

    /// What `vjoint generate` writes: `(source, op_counts)`, the Rust source of the
    /// specialised kernels and the operations per kernel after sharing (a dict of dicts:
    /// `add`, `mul`, `div`, `sqrt`, `sin_cos`, `neg`).
    #[pyo3(signature = (kernel_path = None))]
    fn generate<'py>(
        &self,
        py: Python<'py>,
        kernel_path: Option<String>,
    ) -> PyResult<(String, Bound<'py, PyDict>)> {
        let opts = vjoint_codegen::generate::GenerateOptions {
            spec_name: self.file.clone(),
            kernel_path: kernel_path
                .unwrap_or_else(|| vjoint_codegen::generate::DEFAULT_KERNEL_PATH.to_string()),
            ..Default::default()
        };
        let generated = vjoint_codegen::generate::generate_with(&self.model, &opts)
            .map_err(|e| SpecError::new_err(e.to_string()))?;
        let counts = PyDict::new(py);
        let entries = generated
            .op_counts
            .iter()
            .map(|(k, c)| (k.name(), c))
            .chain(generated.step_op_counts.iter().map(|(n, c)| (*n, c)));
        for (name, c) in entries {
            let d = PyDict::new(py);
            d.set_item("add", c.add)?;
            d.set_item("mul", c.mul)?;
            d.set_item("div", c.div)?;
            d.set_item("sqrt", c.sqrt)?;
            d.set_item("sin_cos", c.sin_cos)?;
            d.set_item("neg", c.neg)?;
            d.set_item("text", c.to_string())?;
            counts.set_item(name, d)?;
        }
        Ok((generated.source, counts))
    }

    /// What `vjoint export SPEC --mjcf` writes: the real arm as a MuJoCo model (MJCF text).
    fn export_mjcf(&self) -> PyResult<String> {
        vjoint_mjcf::export(&self.model)
            .map_err(|e| SpecError::new_err(format!("{}: {e}", self.file)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Spec({:?}, n_real={}, n_virtual={}, task_rows={:?})",
            self.model.name,
            self.model.n_real(),
            self.model.n_virtual(),
            self.task_rows()
        )
    }
}

fn scalar(name: &str, key: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    let v: f64 = value
        .extract()
        .map_err(|_| SpecError::new_err(format!("{name}: gain {key}: expected a number")))?;
    if !v.is_finite() || v < 0.0 {
        return Err(SpecError::new_err(format!(
            "{name}: gain {key}: {v} is not a finite number >= 0"
        )));
    }
    Ok(v)
}

/// Gains given as keywords, checked against the names the controller takes.
pub fn parse_gains(name: &str, gains: Option<&Bound<'_, PyDict>>) -> PyResult<Gains> {
    let mut g = Gains::default();
    let Some(gains) = gains else {
        return Ok(g);
    };
    let allowed = controllers::gain_names(name);
    for (key, value) in gains.iter() {
        let key: String = key.extract()?;
        if !allowed.contains(&key.as_str()) {
            return Err(SpecError::new_err(format!(
                "{name}: unknown gain {key:?}; it takes {}",
                if allowed.is_empty() {
                    "none".to_string()
                } else {
                    allowed.join(", ")
                }
            )));
        }
        match key.as_str() {
            "kp" => g.kp = Some(scalar(name, &key, &value)?),
            "kv" => g.kv = Some(scalar(name, &key, &value)?),
            "k_rate" => g.k_rate = Some(scalar(name, &key, &value)?),
            "velocity_loop" => g.velocity_loop = Some(scalar(name, &key, &value)?),
            "null_space_damping" => g.null_space_damping = Some(scalar(name, &key, &value)?),
            "virtual_return" => g.virtual_return = Some(scalar(name, &key, &value)?),
            "damping" => g.damping = Some(scalar(name, &key, &value)?),
            "lambda_max" => g.lambda_max = Some(scalar(name, &key, &value)?),
            "epsilon" => g.epsilon = Some(scalar(name, &key, &value)?),
            "threshold" => g.threshold = Some(scalar(name, &key, &value)?),
            "damped_joints" => {
                g.damped_joints = Some(value.extract().map_err(|_| {
                    SpecError::new_err(format!(
                        "{name}: gain damped_joints: expected a list of joint indices"
                    ))
                })?)
            }
            "integral" => {
                let d = value.cast::<PyDict>().map_err(|_| {
                    SpecError::new_err(format!(
                        "{name}: gain integral: expected a dict with ki, max_acceleration and optionally lost_sigma"
                    ))
                })?;
                let get = |k: &str| -> PyResult<Option<f64>> {
                    match d.get_item(k)? {
                        Some(v) => Ok(Some(scalar(name, &format!("integral.{k}"), &v)?)),
                        None => Ok(None),
                    }
                };
                let missing =
                    |k: &str| SpecError::new_err(format!("{name}: gain integral: {k} is missing"));
                g.integral = Some(IntegralGains {
                    ki: get("ki")?.ok_or_else(|| missing("ki"))?,
                    max_acceleration: get("max_acceleration")?
                        .ok_or_else(|| missing("max_acceleration"))?,
                    lost_sigma: get("lost_sigma")?,
                });
            }
            _ => unreachable_gain(name, &key)?,
        }
    }
    Ok(g)
}

fn unreachable_gain(name: &str, key: &str) -> PyResult<()> {
    Err(SpecError::new_err(format!(
        "{name}: gain {key:?} is not handled by the Python package"
    )))
}

/// The defaults of controller `name`'s gains.
pub fn defaults<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    if !crate::controller::NAMES.contains(&name) {
        return Err(SpecError::new_err(format!(
            "controller: unknown name {name:?}; expected one of {}",
            crate::controller::NAMES.join(", ")
        )));
    }
    let d = PyDict::new(py);
    for key in controllers::gain_names(name) {
        let value = controllers::default_gain(name, key);
        d.set_item(*key, value)?;
    }
    Ok(d)
}

/// Add the spec functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(load_spec, m)?)?;
    m.add_function(wrap_pyfunction!(spec_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_specs, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_spec, m)?)?;
    m.add_function(wrap_pyfunction!(import_urdf, m)?)?;
    Ok(())
}

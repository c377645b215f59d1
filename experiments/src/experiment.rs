//! The one entry point from a parsed scenario to its runs: [`run_scenario`] chooses the
//! controllers (the scenario's list, or the ones asked for with the scenario's gain overrides),
//! the plants (the scenario's default, or the one asked for, once per model-error seed) and the
//! code that integrates the arm, then runs every controller on every plant. The command line
//! (`vjoint simulate`, `vjoint demo`) and the Python package call exactly this.

use crate::controllers::run_specs;
use crate::gains::{ControllerSpec, NAMES};
use crate::plant::{PlantModel, PlantOptions, PlantRuns};
use crate::run::Run;
use crate::scenario::Scenario;

/// Which plants to run (`--plant`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantChoice {
    /// A perfect plant.
    Ideal,
    /// The scenario's plant: by default sensor noise, a 1 ms command delay and viscous
    /// friction, once per model-error seed if the scenario has model error.
    Realistic,
    /// Both, the perfect one first.
    Both,
    /// An otherwise ideal plant with the scenario's model error (one run per seed), or, if
    /// it has none, masses, inertias and rotor inertias off by up to 10 % and centres of mass
    /// by up to 5 mm with the seeds [`MODEL_ERROR_SEEDS`]; the controller keeps the nominal
    /// kernels. Always on the reference plant.
    ModelError,
}

impl From<PlantRuns> for PlantChoice {
    fn from(runs: PlantRuns) -> PlantChoice {
        match runs {
            PlantRuns::Ideal => PlantChoice::Ideal,
            PlantRuns::Realistic => PlantChoice::Realistic,
            PlantRuns::Both => PlantChoice::Both,
        }
    }
}

/// The seeds of [`PlantChoice::ModelError`] for a scenario without model error of its own.
pub const MODEL_ERROR_SEEDS: [u64; 3] = [1, 2, 3];

/// What to run of a scenario; the default runs what the scenario says.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// The controllers to run, by name, in this order, each with the scenario's gain overrides
    /// if the scenario lists it (else the default gains); empty: the scenario's list.
    pub controllers: Vec<String>,
    /// Which plants; `None`: the scenario's `[plant] runs`.
    pub plants: Option<PlantChoice>,
    /// The code that integrates the arm; `None`: the scenario's `[plant] model`. An arm
    /// without a generated plant runs on the reference (each run records which one ran).
    pub plant_model: Option<PlantModel>,
}

/// Why a scenario could not run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunError {
    /// A controller name of [`RunOptions::controllers`] that is not in the registry.
    UnknownController(String),
    /// The scenario cannot run as given: a controller it lists is not in the registry (a
    /// scenario built by hand, not parsed), or its spec has dimensions the reference kernels
    /// are not built for.
    Scenario(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::UnknownController(name) => write!(
                f,
                "unknown controller {name:?} (known: {})",
                NAMES.join(", ")
            ),
            RunError::Scenario(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for RunError {}

/// Run `scenario` as `options` say: every chosen controller on every chosen plant (plants
/// outer, controllers inner, both in order), on the scenario's kernels (generated if its spec
/// is compiled, else the reference, [`Scenario::kernels`]).
///
/// ```
/// use vjoint_experiments::{PlantChoice, RunOptions, run_scenario, scenarios};
///
/// let scenario = scenarios::shipped("planar2").expect("a shipped scenario");
/// let options = RunOptions {
///     controllers: vec!["virtual-osc".into(), "dls".into()],
///     plants: Some(PlantChoice::Ideal),
///     ..RunOptions::default()
/// };
/// let runs = run_scenario(&scenario, &options).expect("known controllers");
/// let names: Vec<&str> = runs.iter().map(|r| r.controller.as_str()).collect();
/// assert_eq!(names, ["virtual-osc", "dls"]);
/// assert!(runs.iter().all(|r| !r.realistic && r.model_error.is_none()));
///
/// let bad = RunOptions { controllers: vec!["pid".into()], ..RunOptions::default() };
/// assert!(matches!(
///     run_scenario(&scenario, &bad),
///     Err(vjoint_experiments::RunError::UnknownController(name)) if name == "pid"
/// ));
/// ```
///
/// # Errors
/// [`RunError::UnknownController`] for a name in `options.controllers` not in the registry
/// ([`crate::gains::NAMES`]); [`RunError::Scenario`] for a scenario that cannot run.
pub fn run_scenario(scenario: &Scenario, options: &RunOptions) -> Result<Vec<Run>, RunError> {
    let controllers = selected_controllers(scenario, &options.controllers)?;
    let choice = options
        .plants
        .unwrap_or_else(|| PlantChoice::from(scenario.plant.runs));
    let model = options.plant_model.unwrap_or(scenario.plant.model);
    let plants = plant_options(scenario, choice, model);
    run_specs(scenario, &controllers, &plants)
        .map(|(runs, _)| runs)
        .map_err(RunError::Scenario)
}

/// The controllers to run: `names` (each with the scenario's overrides if it lists it), or
/// the scenario's list if `names` is empty.
///
/// # Errors
/// The first name not in the registry.
pub fn selected_controllers(
    scenario: &Scenario,
    names: &[String],
) -> Result<Vec<ControllerSpec>, RunError> {
    if names.is_empty() {
        return Ok(scenario.controllers.clone());
    }
    names
        .iter()
        .map(|n| {
            if !NAMES.contains(&n.as_str()) {
                return Err(RunError::UnknownController(n.clone()));
            }
            Ok(scenario
                .controllers
                .iter()
                .find(|c| &c.name == n)
                .cloned()
                .unwrap_or_else(|| ControllerSpec::named(n)))
        })
        .collect()
}

/// The plants of `choice` for `scenario`, integrated by `model`: the scenario's plant once
/// per model-error seed if it has model error.
pub fn plant_options(
    scenario: &Scenario,
    choice: PlantChoice,
    model: PlantModel,
) -> Vec<PlantOptions> {
    let ideal = PlantOptions::IDEAL.with_model(model);
    let real = scenario.plant.realistic.with_model(model);
    let errors = scenario.plant.model_errors();
    let with_errors = |base: PlantOptions| -> Vec<PlantOptions> {
        if errors.is_empty() {
            vec![base]
        } else {
            errors.iter().map(|&e| base.with_model_error(e)).collect()
        }
    };
    match choice {
        PlantChoice::Ideal => vec![ideal],
        PlantChoice::Realistic => with_errors(real),
        PlantChoice::Both => {
            let mut v = vec![ideal];
            v.extend(with_errors(real));
            v
        }
        PlantChoice::ModelError => {
            if errors.is_empty() {
                MODEL_ERROR_SEEDS
                    .iter()
                    .map(|&seed| PlantOptions::model_error(seed).with_model(model))
                    .collect()
            } else {
                errors.iter().map(|&e| ideal.with_model_error(e)).collect()
            }
        }
    }
}

//! `vjoint simulate SCENARIO [--controller NAME]... [--out DIR] [--json] [--plant P]
//! [--plant-model reference|generated|both]`, where SCENARIO is a shipped name or a scenario
//! file, and the flagship demo that `vjoint` runs without arguments.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::CliError;
use crate::experiments::controllers::{self, ControllerSpec};
use crate::experiments::report::{Summary, summarize, table};
use crate::experiments::robots::Kernels;
use crate::experiments::run::{PlantModel, PlantOptions, Run};
use crate::experiments::scenarios::{self, PlantRuns, Scenario};

/// Which plants to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantChoice {
    /// A perfect plant.
    Ideal,
    /// The scenario's plant: by default sensor noise, a 1 ms command delay and viscous
    /// friction.
    Realistic,
    /// Both, one after the other.
    Both,
    /// An otherwise ideal plant whose masses, inertias and rotor inertias are off by up to
    /// 10 % and centres of mass by up to 5 mm, three seeds (1, 2, 3) one after the other; the
    /// controller keeps the nominal kernels. Always on the reference plant.
    ModelError,
}

/// The seeds of `--plant model-error`.
pub const MODEL_ERROR_SEEDS: [u64; 3] = [1, 2, 3];

/// Which code integrates the simulated arm (`--plant-model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantModelChoice {
    /// The faer reference, independent of the controller's generated kernels (default).
    Reference,
    /// The generated forward dynamics of the arm without virtual joints (arms whose plain
    /// counterpart is compiled, such as the PUMA; the others run on the reference).
    Generated,
    /// Both, one after the other, with the wall time of each and the speed-up.
    Both,
}

impl PlantModelChoice {
    fn models(self) -> Vec<PlantModel> {
        match self {
            PlantModelChoice::Reference => vec![PlantModel::Reference],
            PlantModelChoice::Generated => vec![PlantModel::Generated],
            PlantModelChoice::Both => vec![PlantModel::Reference, PlantModel::Generated],
        }
    }
}

/// Arguments of `vjoint simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario: a shipped one (wrist, combined, planar2, yardstick, ur5e_wrist,
    /// panda_elbow) or a scenario file
    /// (FILE.toml; format in experiments/scenarios/example.toml).
    pub scenario: String,
    /// Controller(s) to run (repeat the flag); default the scenario's list (all six unless it
    /// says otherwise: virtual-osc, virtual-rrc, plain-osc, dls, dls-adaptive, sdr). A
    /// controller the scenario lists runs with its gain overrides.
    #[arg(long = "controller", value_name = "NAME")]
    pub controllers: Vec<String>,
    /// Write CSV time series and plots (SVG and PNG) here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plant: ideal, realistic (the scenario's plant: noise, delay, friction, its model error
    /// if it has one), both, or model-error (an otherwise ideal plant with the scenario's
    /// model error, or 10 % inertial error and 5 mm COM shifts, seeds 1, 2, 3); default the
    /// scenario's `[plant] runs` (both).
    #[arg(long, value_enum)]
    pub plant: Option<PlantChoice>,
    /// Code that integrates the arm: the faer reference (independent of the controller's
    /// kernels), the generated forward dynamics (faster; arms whose plain counterpart is
    /// compiled, the others stay on the reference) or both, timed; default the scenario's
    /// `[plant] model` (reference). With `both`, `--out` gets the reference runs.
    #[arg(long, value_enum)]
    pub plant_model: Option<PlantModelChoice>,
}

/// The plants of `choice` for `scenario`, integrated by `model`: the scenario's plant once
/// per model-error seed if it has model error.
fn plants(scenario: &Scenario, choice: PlantChoice, model: PlantModel) -> Vec<PlantOptions> {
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

fn default_plants(scenario: &Scenario) -> PlantChoice {
    match scenario.plant.runs {
        PlantRuns::Ideal => PlantChoice::Ideal,
        PlantRuns::Realistic => PlantChoice::Realistic,
        PlantRuns::Both => PlantChoice::Both,
    }
}

/// The line that says which kernels the controllers ran on, when they are not generated.
fn kernels_note(scenario: &Scenario, kernels: Kernels) -> Option<String> {
    match kernels {
        Kernels::Generated(_) => None,
        Kernels::Reference => Some(format!(
            "note: {} ({}) is not among the compiled robots: the controllers run on the reference kernels (vjoint_sim::ReferenceRobot, the faer reference), much slower than generated ones",
            scenario.model.name, scenario.spec_file
        )),
    }
}

/// Run one scenario with the given controllers and plants: the runs and the kernels they
/// used.
pub fn run_scenario(
    scenario: &Scenario,
    specs: &[ControllerSpec],
    plants: &[PlantOptions],
) -> Result<(Vec<Run>, Kernels), CliError> {
    controllers::run_scenario(scenario, specs, plants)
        .map_err(|m| CliError::bad_input(format!("{}: error: {m}", scenario.file)))
}

/// The controllers to run: `names` (each with the scenario's overrides if it lists it), or
/// the scenario's list.
fn selected(scenario: &Scenario, names: &[String]) -> Result<Vec<ControllerSpec>, CliError> {
    if names.is_empty() {
        return Ok(scenario.controllers.clone());
    }
    names
        .iter()
        .map(|n| {
            if !controllers::NAMES.contains(&n.as_str()) {
                return Err(CliError::bad_input(format!(
                    "--controller: unknown controller {n:?} (known: {})",
                    controllers::NAMES.join(", ")
                )));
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

/// Run `vjoint simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let scenario = scenarios::resolve(&args.scenario)?;
    let specs = selected(&scenario, &args.controllers)?;
    let models = match args.plant_model {
        Some(choice) => choice.models(),
        None => vec![scenario.plant.model],
    };
    let choice = args.plant.unwrap_or(default_plants(&scenario));
    // Per plant model: what actually ran, the summaries and the wall time of the runs.
    let mut results: Vec<(PlantModel, Vec<Summary>, f64)> = Vec::new();
    let mut kernels = scenario.kernels;
    for (i, &model) in models.iter().enumerate() {
        let options = plants(&scenario, choice, model);
        let start = std::time::Instant::now();
        let (runs, k) = run_scenario(&scenario, &specs, &options)?;
        kernels = k;
        let wall = start.elapsed().as_secs_f64();
        if i == 0
            && let Some(dir) = &args.out
        {
            crate::experiments::output::write_all(dir, &scenario, &runs)
                .map_err(|e| CliError::failure(format!("{}: {e}", dir.display())))?;
        }
        // An arm without a generated plant falls back: report what ran (model error always
        // runs on the reference plant and says so below).
        let ran = runs
            .iter()
            .find(|r| r.model_error.is_none())
            .map_or(model, |r| r.plant_model);
        if ran != model {
            eprintln!(
                "note: {} has no generated plant (no compiled kernels of its arm without virtual joints); the {} plant ran instead",
                scenario.name,
                ran.name()
            );
        }
        if let Some(e) = runs.iter().find_map(|r| r.model_error) {
            let mut seeds: Vec<u64> = runs
                .iter()
                .filter_map(|r| r.model_error.map(|e| e.seed))
                .collect();
            seeds.dedup();
            eprintln!(
                "note: model error (masses {} %, inertias {} %, rotor inertias {} %, COM shifts up to {} mm) on the reference plant, the controllers on the nominal kernels; rows in seed order {seeds:?} (plant column `+me<seed>`), {} per seed",
                100.0 * e.mass,
                100.0 * e.inertia,
                100.0 * e.rotor_inertia,
                1e3 * e.com,
                specs.len()
            );
        }
        results.push((ran, runs.iter().map(summarize).collect(), wall));
    }
    let note = kernels_note(&scenario, kernels);
    if args.json {
        if let Some(n) = &note {
            eprintln!("{n}");
        }
        let json = if let [(_, summaries, _)] = results.as_slice() {
            serde_json::to_string_pretty(summaries)
        } else {
            let obj: serde_json::Map<String, serde_json::Value> = results
                .iter()
                .map(|(m, s, wall)| {
                    (
                        m.name().to_string(),
                        serde_json::json!({ "wall_time_s": wall, "runs": s }),
                    )
                })
                .collect();
            serde_json::to_string_pretty(&obj)
        }
        .map_err(|e| CliError::failure(format!("cannot write JSON: {e}")))?;
        println!("{json}");
    } else {
        println!("{}: {}", scenario.name, scenario.title);
        println!("  {}", scenario.description);
        if let Some(n) = &note {
            println!("{n}");
        }
        for (model, summaries, wall) in &results {
            if results.len() > 1 || *model != PlantModel::Reference {
                println!(
                    "plant: {} ({} runs in {wall:.2} s)",
                    model.name(),
                    summaries.len()
                );
            }
            print!("{}", table(summaries));
        }
        if let [(a, _, ta), (b, _, tb)] = results.as_slice() {
            println!(
                "wall time of the runs: {} plant {ta:.2} s, {} plant {tb:.2} s ({:.1}x)",
                a.name(),
                b.name(),
                ta / tb
            );
        }
    }
    Ok(())
}

/// The flagship demo: every shipped scenario, every controller, both plants; the table on
/// stdout, the CSV files, plots and `summary.json` in `out`.
pub fn demo(out: &std::path::Path) -> Result<(), CliError> {
    let start = std::time::Instant::now();
    let mut all = Vec::new();
    for name in scenarios::NAMES {
        let scenario = scenarios::shipped(name)?;
        let options = plants(&scenario, PlantChoice::Both, scenario.plant.model);
        let (runs, kernels) = run_scenario(&scenario, &scenario.controllers, &options)?;
        crate::experiments::output::write_all(out, &scenario, &runs)
            .map_err(|e| CliError::failure(format!("{}: {e}", out.display())))?;
        println!("{}: {}", scenario.name, scenario.title);
        println!("  {}", scenario.description);
        if let Some(n) = kernels_note(&scenario, kernels) {
            println!("{n}");
        }
        let summaries: Vec<Summary> = runs.iter().map(summarize).collect();
        print!("{}", table(&summaries));
        println!();
        all.extend(summaries);
    }
    let json = serde_json::to_string_pretty(&all)
        .map_err(|e| CliError::failure(format!("cannot write JSON: {e}")))?;
    std::fs::write(out.join("summary.json"), json)
        .map_err(|e| CliError::failure(format!("{}: {e}", out.display())))?;
    println!(
        "{} runs in {:.1} s; CSV, SVG and PNG files and summary.json in {}/",
        all.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    println!(
        "Columns: max |e| per axis and RMS of the position error; lost dir / others: task error in the real arm's lost directions vs the rest while sigma_min(J_real) < 0.02 (m and rad mixed, as the task rows are); peak rate (joint); peak joint acceleration (rad/s^2); peak torque (N m); share of steps with a saturated command."
    );
    Ok(())
}

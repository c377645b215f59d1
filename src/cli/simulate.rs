//! `vjoint simulate SCENARIO [--controller NAME]... [--out DIR] [--json] [--plant P]
//! [--plant-model reference|generated|both]`, where SCENARIO is a shipped name or a scenario
//! file, and the flagship demo that `vjoint` runs without arguments.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::CliError;
use crate::experiments::report::{Summary, summarize, table};
use crate::experiments::robots::Kernels;
use crate::experiments::run::{PlantModel, Run};
use crate::experiments::scenarios;
use crate::experiments::{self as ex, RunError, RunOptions, Scenario};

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

impl From<PlantChoice> for ex::PlantChoice {
    fn from(choice: PlantChoice) -> ex::PlantChoice {
        match choice {
            PlantChoice::Ideal => ex::PlantChoice::Ideal,
            PlantChoice::Realistic => ex::PlantChoice::Realistic,
            PlantChoice::Both => ex::PlantChoice::Both,
            PlantChoice::ModelError => ex::PlantChoice::ModelError,
        }
    }
}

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

/// Run `scenario` as `options` say ([`ex::run_scenario`]); its failures as one line.
fn run_scenario(scenario: &Scenario, options: &RunOptions) -> Result<Vec<Run>, CliError> {
    ex::run_scenario(scenario, options).map_err(|e| match e {
        RunError::UnknownController(_) => CliError::bad_input(format!("--controller: {e}")),
        RunError::Scenario(_) => CliError::bad_input(format!("{}: error: {e}", scenario.file)),
    })
}

/// Run `vjoint simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let scenario = scenarios::resolve(&args.scenario)?;
    let models = match args.plant_model {
        Some(choice) => choice.models(),
        None => vec![scenario.plant.model],
    };
    // Per plant model: what actually ran, the summaries and the wall time of the runs.
    let mut results: Vec<(PlantModel, Vec<Summary>, f64)> = Vec::new();
    for (i, &model) in models.iter().enumerate() {
        let options = RunOptions {
            controllers: args.controllers.clone(),
            plants: args.plant.map(ex::PlantChoice::from),
            plant_model: Some(model),
        };
        let start = std::time::Instant::now();
        let runs = run_scenario(&scenario, &options)?;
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
            let per_seed = runs
                .iter()
                .filter(|r| r.model_error.map(|e| e.seed) == seeds.first().copied())
                .count();
            eprintln!(
                "note: model error (masses {} %, inertias {} %, rotor inertias {} %, COM shifts up to {} mm) on the reference plant, the controllers on the nominal kernels; rows in seed order {seeds:?} (plant column `+me<seed>`), {} per seed",
                100.0 * e.mass,
                100.0 * e.inertia,
                100.0 * e.rotor_inertia,
                1e3 * e.com,
                per_seed
            );
        }
        results.push((ran, runs.iter().map(summarize).collect(), wall));
    }
    let note = kernels_note(&scenario, scenario.kernels);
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
        let options = RunOptions {
            plants: Some(ex::PlantChoice::Both),
            ..RunOptions::default()
        };
        let runs = run_scenario(&scenario, &options)?;
        crate::experiments::output::write_all(out, &scenario, &runs)
            .map_err(|e| CliError::failure(format!("{}: {e}", out.display())))?;
        println!("{}: {}", scenario.name, scenario.title);
        println!("  {}", scenario.description);
        if let Some(n) = kernels_note(&scenario, scenario.kernels) {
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

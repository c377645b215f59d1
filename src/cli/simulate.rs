//! `vjoint simulate SCENARIO [--controller NAME]... [--out DIR] [--json] [--plant P]
//! [--plant-model reference|generated|both]`, and the flagship demo that `vjoint` runs without
//! arguments.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::CliError;
use crate::experiments::controllers::{self, run_named};
use crate::experiments::report::{Summary, summarize, table};
use crate::experiments::run::{PlantModel, PlantOptions, Run};
use crate::experiments::scenarios::{self, Arm, Scenario};

/// Which plants to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantChoice {
    /// A perfect plant.
    Ideal,
    /// Sensor noise, a 1 ms command delay and viscous friction.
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
    /// The generated forward dynamics of the arm without virtual joints (PUMA scenarios;
    /// the planar arm has none and runs on the reference).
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
    /// Scenario: wrist, combined, planar2 or yardstick.
    pub scenario: String,
    /// Controller(s) to run (repeat the flag); default all: virtual-osc, virtual-rrc,
    /// plain-osc, dls, dls-adaptive, sdr.
    #[arg(long = "controller", value_name = "NAME")]
    pub controllers: Vec<String>,
    /// Write CSV time series and plots (SVG and PNG) here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plant: ideal, realistic (noise, delay, friction), both, or model-error (10 % inertial
    /// error and 5 mm COM shifts, three seeds).
    #[arg(long, value_enum, default_value_t = PlantChoice::Both)]
    pub plant: PlantChoice,
    /// Code that integrates the arm: the faer reference (independent of the controller's
    /// kernels), the generated forward dynamics (faster; PUMA scenarios only, the planar arm
    /// stays on the reference) or both, timed. With `both`, `--out` gets the reference runs.
    #[arg(long, value_enum, default_value_t = PlantModelChoice::Reference)]
    pub plant_model: PlantModelChoice,
}

/// A shipped robot's model, from the spec compiled into the program (so that it runs from any
/// directory) and checked as any spec is.
fn shipped_model(name: &str) -> Result<vjoint_model::Model, CliError> {
    let (file, src) = match name {
        "puma560" => (
            "generated/robots/puma560.toml",
            include_str!("../../generated/robots/puma560.toml"),
        ),
        "planar2" => (
            "generated/robots/planar2.toml",
            include_str!("../../generated/robots/planar2.toml"),
        ),
        other => return Err(CliError::failure(format!("no shipped spec for {other:?}"))),
    };
    Ok(vjoint_model::from_toml_str(src, file)?.model)
}

/// Run one scenario with the given controllers and plants.
pub fn run_scenario(
    scenario: &Scenario,
    names: &[String],
    plants: &[PlantOptions],
) -> Result<Vec<Run>, CliError> {
    let mut runs = Vec::new();
    for &plant in plants {
        for name in names {
            let run = match scenario.arm {
                Arm::Puma560 => {
                    let model = shipped_model("puma560")?;
                    run_named(
                        &vjoint_generated::puma560::Puma560,
                        &model,
                        name,
                        scenario,
                        plant,
                    )
                }
                Arm::Planar2 => {
                    let model = shipped_model("planar2")?;
                    run_named(
                        &vjoint_generated::planar2::Planar2,
                        &model,
                        name,
                        scenario,
                        plant,
                    )
                }
            };
            runs.push(run.ok_or_else(|| {
                CliError::bad_input(format!(
                    "--controller: unknown controller {name:?} (known: {})",
                    controllers::NAMES.join(", ")
                ))
            })?);
        }
    }
    Ok(runs)
}

fn plants(choice: PlantChoice) -> Vec<PlantOptions> {
    match choice {
        PlantChoice::Ideal => vec![PlantOptions::IDEAL],
        PlantChoice::Realistic => vec![PlantOptions::realistic()],
        PlantChoice::Both => vec![PlantOptions::IDEAL, PlantOptions::realistic()],
        PlantChoice::ModelError => MODEL_ERROR_SEEDS
            .iter()
            .map(|&seed| PlantOptions::model_error(seed))
            .collect(),
    }
}

/// Run `vjoint simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let scenario = scenarios::scenario(&args.scenario).ok_or_else(|| {
        CliError::bad_input(format!(
            "unknown scenario {:?} (known: {})",
            args.scenario,
            scenarios::NAMES.join(", ")
        ))
    })?;
    let names: Vec<String> = if args.controllers.is_empty() {
        controllers::NAMES.iter().map(|s| s.to_string()).collect()
    } else {
        args.controllers.clone()
    };
    for n in &names {
        if !controllers::NAMES.contains(&n.as_str()) {
            return Err(CliError::bad_input(format!(
                "--controller: unknown controller {n:?} (known: {})",
                controllers::NAMES.join(", ")
            )));
        }
    }
    let models = args.plant_model.models();
    // Per plant model: what actually ran, the summaries and the wall time of the runs.
    let mut results: Vec<(PlantModel, Vec<Summary>, f64)> = Vec::new();
    for (i, &model) in models.iter().enumerate() {
        let options: Vec<PlantOptions> = plants(args.plant)
            .into_iter()
            .map(|p| p.with_model(model))
            .collect();
        let start = std::time::Instant::now();
        let runs = run_scenario(&scenario, &names, &options)?;
        let wall = start.elapsed().as_secs_f64();
        if i == 0
            && let Some(dir) = &args.out
        {
            crate::experiments::output::write_all(dir, &scenario, &runs)
                .map_err(|e| CliError::failure(format!("{}: {e}", dir.display())))?;
        }
        // The planar arm has no generated plant and falls back: report what ran.
        let ran = runs.first().map_or(model, |r| r.plant_model);
        if ran != model {
            eprintln!(
                "note: {} has no generated plant (its shipped kernels carry virtual joints); the {} plant ran instead",
                scenario.name,
                ran.name()
            );
        }
        if args.plant == PlantChoice::ModelError {
            eprintln!(
                "note: model error (10 % masses, inertias and rotor inertias, COM shifts up to 5 mm) on the reference plant; rows in seed order {MODEL_ERROR_SEEDS:?}, {} per seed",
                names.len()
            );
        }
        results.push((ran, runs.iter().map(summarize).collect(), wall));
    }
    if args.json {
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

/// The flagship demo: every scenario, every controller, both plants; the table on stdout, the
/// CSV files, plots and `summary.json` in `out`.
pub fn demo(out: &std::path::Path) -> Result<(), CliError> {
    let start = std::time::Instant::now();
    let names: Vec<String> = controllers::NAMES.iter().map(|s| s.to_string()).collect();
    let mut all = Vec::new();
    for name in scenarios::NAMES {
        let scenario = scenarios::scenario(name)
            .ok_or_else(|| CliError::failure(format!("scenario {name} is missing")))?;
        let runs = run_scenario(&scenario, &names, &plants(PlantChoice::Both))?;
        crate::experiments::output::write_all(out, &scenario, &runs)
            .map_err(|e| CliError::failure(format!("{}: {e}", out.display())))?;
        println!("{}: {}", scenario.name, scenario.title);
        println!("  {}", scenario.description);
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

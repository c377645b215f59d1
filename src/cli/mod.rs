//! The `vjoint` command line: argument parsing and one module per subcommand.
//!
//! Exit status: 0 on success, 2 for a bad spec or bad arguments (one clear line per problem),
//! 1 for any other failure.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod check;
mod eval;
mod export;
mod generate;
mod import;
mod simulate;
mod suggest;
mod tour;

/// Exit status for a rejected spec or bad command-line input.
pub const EXIT_BAD_INPUT: u8 = 2;

/// vjoint: singularity-robust manipulator control with virtual joints.
#[derive(Debug, Parser)]
#[command(name = "vjoint", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand; without one, the flagship demo runs (`vjoint demo`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate a robot spec and print a summary of its model.
    ///
    /// Example: vjoint check generated/robots/puma560.toml
    Check {
        /// The robot spec (TOML).
        spec: PathBuf,
    },
    /// Evaluate the model at a configuration: pose, Jacobian, M, g, b, Lambda.
    ///
    /// Example: vjoint eval generated/robots/puma560.toml --q 0,0.3,0.2,0,0.4,0 --json
    Eval(eval::EvalArgs),
    /// Generate the specialised Rust kernels of a robot.
    ///
    /// Example: vjoint generate generated/robots/puma560.toml -o puma560.rs
    Generate(generate::GenerateArgs),
    /// Write the real arm of a spec (no virtual joints) as a MuJoCo model (MJCF).
    ///
    /// Example: vjoint export generated/robots/puma560.toml --mjcf puma560.xml
    Export(export::ExportArgs),
    /// Write a spec (URDF-style joint placements) from a URDF file.
    ///
    /// Example: vjoint import ur5_robot.urdf --tip tool0 -o ur5.toml
    Import(import::ImportArgs),
    /// Propose the fewest virtual joints restoring full rank at every singular family, and
    /// write the augmented spec.
    ///
    /// Example: vjoint suggest generated/robots/puma560_plain.toml -o puma560_suggested.toml
    Suggest(suggest::SuggestArgs),
    /// Simulate a scenario (a shipped one by name, or a scenario file) with its controllers
    /// (or the chosen ones): table, CSV, plots. A spec that is not among the compiled robots
    /// runs on the reference kernels, and the output says so.
    ///
    /// Example: vjoint simulate wrist --controller virtual-osc --controller plain-osc --out out
    ///
    /// Example: vjoint simulate experiments/scenarios/example.toml --plant ideal
    Simulate(simulate::SimulateArgs),
    /// Drive every controller through every singular family of the real arm: for each family a
    /// path whose exact solution crosses it (a start near the family, a few centimetres at
    /// constant orientation with a small tilt), on the ideal plant, the noisy plant and under
    /// model error; prints one table (max error, peak rate against the limit, saturation,
    /// limits crossed, pass or fail) and writes the scenario files. A family no path within the
    /// joint limits can cross is listed with why.
    ///
    /// Example: vjoint tour generated/robots/ur5e.toml -o out/tour-ur5e --seed 1
    Tour(tour::TourArgs),
    /// The flagship demo (what `vjoint` runs without arguments): the paper's two PUMA
    /// experiments, the planar arm, the non-singular yardstick, the UR5e's wrist pass and the
    /// Panda's stretched elbow, every controller, ideal and noisy plant; prints the
    /// comparison table and writes CSV and plots.
    ///
    /// Example: vjoint demo --out out
    Demo {
        /// Where to write the CSV files and plots.
        #[arg(long, default_value = "out")]
        out: std::path::PathBuf,
    },
}

/// Run the command line and map failures to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command.unwrap_or(Command::Demo {
        out: std::path::PathBuf::from("out"),
    }) {
        Command::Demo { out } => simulate::demo(&out),
        Command::Check { spec } => check::run(&spec),
        Command::Eval(args) => eval::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Generate(args) => generate::run(&args),
        Command::Import(args) => import::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Suggest(args) => suggest::run(&args),
        Command::Tour(args) => tour::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", e.message);
            ExitCode::from(e.code)
        }
    }
}

/// A failure of a subcommand: what to print and the exit status.
#[derive(Debug)]
pub struct CliError {
    /// Printed to stderr as is (one line per problem).
    pub message: String,
    /// Exit status.
    pub code: u8,
}

impl CliError {
    /// Bad input (spec or arguments): exit status 2.
    pub fn bad_input(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: EXIT_BAD_INPUT,
        }
    }
    /// Any other failure: exit status 1.
    pub fn failure(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 1,
        }
    }
}

impl From<vjoint_model::SpecError> for CliError {
    fn from(e: vjoint_model::SpecError) -> Self {
        let mut lines: Vec<String> = e.errors.iter().map(|d| d.to_string()).collect();
        lines.extend(e.warnings.iter().map(|d| d.to_string()));
        CliError::bad_input(lines.join("\n"))
    }
}

/// Load a spec and return the model; its warnings go to stderr when `warnings` is set
/// (`check` and `generate` show them; `eval` stays quiet).
pub(crate) fn load_model(
    spec: &std::path::Path,
    warnings: bool,
) -> Result<vjoint_model::Model, CliError> {
    let checked = vjoint_model::load(spec)?;
    if warnings {
        for w in &checked.warnings {
            eprintln!("{w}");
        }
    }
    Ok(checked.model)
}

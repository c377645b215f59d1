//! `vjoint tour SPEC [-o DIR] [--seed N]`: for every singular family of the real arm, a path
//! whose exact solution crosses it, every controller on the ideal plant, the noisy plant and
//! under model error, one table; the scenario files are written for `vjoint simulate`.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::experiments::tour::{self, TourOptions};

/// Arguments of `vjoint tour`.
#[derive(Debug, Args)]
pub struct TourArgs {
    /// The robot spec (TOML). Without virtual joints, the layout `vjoint suggest` proposes is
    /// used (and written next to the scenario files).
    pub spec: PathBuf,
    /// Where to write the spec copy and one scenario file per crossed family.
    #[arg(short = 'o', long = "out", default_value = "out/tour")]
    pub out: PathBuf,
    /// Seed of the sensor noise and of the model error (1: the first seed of
    /// `vjoint simulate --plant model-error`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Run `vjoint tour`: print the table; exit 1 when a judged run fails or a family is not
/// crossed, 2 for a bad spec.
pub fn run(args: &TourArgs) -> Result<(), CliError> {
    if let Err(e) = vjoint_model::load(&args.spec) {
        return Err(e.into());
    }
    let options = TourOptions {
        seed: args.seed,
        ..TourOptions::default()
    };
    let result = tour::run_tour(&args.spec, &args.out, &options).map_err(CliError::failure)?;
    print!("{}", tour::table(&result));
    if result.passed() {
        Ok(())
    } else {
        Err(CliError::failure(format!(
            "{}: tour: {} judged failure(s) (see the table)",
            args.spec.display(),
            result.failures().len()
        )))
    }
}

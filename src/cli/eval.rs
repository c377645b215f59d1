//! `vjoint eval SPEC --q ...`: evaluate the model at one configuration.

use std::path::PathBuf;

use clap::Args;

use super::CliError;

/// Arguments of `vjoint eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The robot spec (TOML).
    pub spec: PathBuf,
    /// Real joint positions in chain order, comma-separated (rad or m); virtual joints sit at 0.
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Real joint velocities, comma-separated; default zero.
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Run `vjoint eval`.
pub fn run(_args: &EvalArgs) -> Result<(), CliError> {
    Err(CliError::failure("eval: not yet implemented"))
}

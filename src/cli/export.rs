//! `vjoint export SPEC --mjcf FILE.xml`: write the real arm of a spec as a MuJoCo model.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, load_model};

/// Arguments of `vjoint export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The robot spec (TOML).
    pub spec: PathBuf,
    /// Write the real arm (no virtual joints) as MJCF here (`-`: standard output).
    #[arg(long, value_name = "FILE.xml")]
    pub mjcf: PathBuf,
}

/// Run `vjoint export`: the MJCF file, a one-line summary to stderr.
pub fn run(args: &ExportArgs) -> Result<(), CliError> {
    let model = load_model(&args.spec, false)?;
    let xml = vjoint_mjcf::export(&model)
        .map_err(|e| CliError::bad_input(format!("{}: {e}", args.spec.display())))?;
    if args.mjcf.as_os_str() == "-" {
        print!("{xml}");
    } else {
        std::fs::write(&args.mjcf, &xml).map_err(|e| {
            CliError::bad_input(format!("{}: error: cannot write: {e}", args.mjcf.display()))
        })?;
        eprintln!(
            "{}: {} ({} real joints, virtual joints left out) as MJCF",
            args.mjcf.display(),
            model.name,
            model.n_real()
        );
    }
    Ok(())
}

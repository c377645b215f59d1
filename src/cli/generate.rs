//! `vjoint generate SPEC [-o FILE]`: write the generated kernels of a robot.

use std::path::PathBuf;

use clap::Args;
use vjoint_codegen::generate::{GenerateError, GenerateOptions, generate_with};

use super::{CliError, load_model};

/// Arguments of `vjoint generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The robot spec (TOML).
    pub spec: PathBuf,
    /// Write the source here instead of standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Path of the `vjoint-kernel` crate in the emitted code (the crate that includes the
    /// file depends on `vjoint-kernel` and `libm`).
    #[arg(long = "kernel-path", value_name = "PATH", default_value = vjoint_codegen::generate::DEFAULT_KERNEL_PATH)]
    pub kernel_path: String,
    /// Also emit the batch kernels (`<kernel>_lanes` over `vjoint_kernel::lanes::LANES` states,
    /// `<kernel>_batch` over a slice of states) for M, g, ID, `M^-1`, FD and Lambda.
    #[arg(long = "batch")]
    pub batch: bool,
}

/// Run `vjoint generate`: the source to stdout or the file, op counts to stderr.
pub fn run(args: &GenerateArgs) -> Result<(), CliError> {
    let model = load_model(&args.spec, true)?;
    let opts = GenerateOptions {
        spec_name: args.spec.display().to_string(),
        kernel_path: args.kernel_path.clone(),
        batch: args.batch,
        ..GenerateOptions::default()
    };
    let generated = generate_with(&model, &opts).map_err(|e| match e {
        GenerateError::InvalidKernelPath { .. } => CliError::bad_input(e.to_string()),
        GenerateError::Unparsable { .. } => CliError::failure(e.to_string()),
    })?;
    match &args.output {
        Some(path) => std::fs::write(path, &generated.source)
            .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))?,
        None => print!("{}", generated.source),
    }
    eprintln!("{}: operations per kernel, after sharing", model.name);
    for (kernel, count) in &generated.op_counts {
        eprintln!("  {:<26} {count}", kernel.name());
    }
    for (name, count) in &generated.step_op_counts {
        eprintln!("  {name:<26} {count}");
    }
    Ok(())
}

//! `vjoint import FILE.urdf [--base LINK] [--tip LINK] [--name NAME] [-o SPEC.toml]`: write a
//! spec with URDF-style joint placements from a URDF file.

use std::path::PathBuf;

use clap::Args;

use super::CliError;

/// Arguments of `vjoint import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// The base link: the spec's base frame (default: the tree's root).
    #[arg(long)]
    pub base: Option<String>,
    /// The tip link: the control point (default: the single leaf; needed where the tree branches).
    #[arg(long)]
    pub tip: Option<String>,
    /// The spec's name, a Rust identifier (default: the URDF robot name, sanitised).
    #[arg(long)]
    pub name: Option<String>,
    /// Write the spec here instead of standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Run `vjoint import`: the spec to stdout or the file, a one-line summary to stderr.
pub fn run(args: &ImportArgs) -> Result<(), CliError> {
    let file = args.urdf.display().to_string();
    // Bounded: the importer refuses larger files anyway, so never read more than that.
    let max = vjoint_urdf::MAX_URDF_BYTES as u64;
    let text = vjoint_model::read_bounded(&args.urdf, max)
        .map_err(|e| CliError::bad_input(format!("{file}: error: cannot read: {e}")))?
        .ok_or_else(|| {
            CliError::bad_input(format!(
                "{file}: error: file size: larger than {} MiB, the most a URDF may have (real ones, meshes referenced by file name, stay well under 1 MB)",
                max >> 20
            ))
        })?;
    let opts = vjoint_urdf::ImportOptions {
        base: args.base.clone(),
        tip: args.tip.clone(),
        name: args.name.clone(),
    };
    let imported =
        vjoint_urdf::import(&text, &file, &opts).map_err(|e| CliError::bad_input(e.to_string()))?;
    match &args.output {
        Some(path) => std::fs::write(path, &imported.spec_toml)
            .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))?,
        None => print!("{}", imported.spec_toml),
    }
    let r = &imported.robot;
    let names: Vec<&str> = r.joints.iter().map(|j| j.name.as_str()).collect();
    eprintln!(
        "{file}: {} ({} joints from {:?} to {:?}: {})",
        r.name,
        r.joints.len(),
        r.base_link,
        r.tip_link,
        names.join(", ")
    );
    Ok(())
}

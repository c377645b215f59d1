//! Generates the kernels of every spec in `robots/` through the same builder API that user
//! crates call (`vjoint_codegen::configure()`).

use std::path::PathBuf;

include!("src/batch_robots.rs");

fn main() -> Result<(), vjoint_codegen::BuildError> {
    let mut specs: Vec<PathBuf> = std::fs::read_dir("robots")
        .map_err(|e| vjoint_codegen::BuildError::from_io("robots", e))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();
    // A new or removed spec changes the directory.
    println!("cargo:rerun-if-changed=robots");
    println!("cargo:rerun-if-changed=src/batch_robots.rs");
    vjoint_codegen::configure()
        // The PUMA's link 1 lists only Izz (AKB 1986): its triangle-inequality warning is known.
        .print_warnings(false)
        .index_file("robots.rs")
        .batch_robots(&BATCH_ROBOTS)
        .compile(&specs)?;
    Ok(())
}

//! Compiles generated kernels the way a user's crate does: one throw-away `no_std` crate under
//! Cargo's per-test scratch directory, depending on the workspace's `vjoint-kernel` (by path)
//! and `libm` (what a robot crate needs), one module per generated file, built with `cargo build --release --offline`
//! against a copy of the workspace's `Cargo.lock`. The test binaries that use it share one
//! target directory, so the kernel crate and libm are compiled once.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Writes crate `crate_name` with `modules` (module name, generated source) and builds it;
/// `Err` carries Cargo's and rustc's output.
pub fn compile_generated(crate_name: &str, modules: &[(String, String)]) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scratch = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let dir = scratch.join(crate_name);
    let src = dir.join("src");
    // Start clean: a module left from an earlier run must not be compiled.
    let _ = std::fs::remove_dir_all(&src);
    std::fs::create_dir_all(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    let manifest = format!(
        "[package]\nname = {crate_name:?}\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
         [dependencies]\nvjoint-kernel = {{ path = {:?} }}\nlibm = \"0.2\"\n\n[workspace]\n",
        root.join("kernel").display().to_string()
    );
    let write = |p: PathBuf, text: &str| {
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write(dir.join("Cargo.toml"), &manifest)?;
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).map_err(|e| e.to_string())?;
    write(dir.join("Cargo.lock"), &lock)?;
    let mut lib = String::from("#![no_std]\n#![forbid(unsafe_code)]\n");
    for (name, source) in modules {
        lib.push_str(&format!(
            "#[allow(clippy::approx_constant, dead_code)]\npub mod {name} {{\n    include!(\"{name}.rs\");\n}}\n"
        ));
        write(src.join(format!("{name}.rs")), source)?;
    }
    write(src.join("lib.rs"), &lib)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["build", "--release", "--offline", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", scratch.join("generated-check-target"))
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

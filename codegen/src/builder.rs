//! The build-script API, in the style of prost-build: generation is pure
//! ([`crate::generate::generate_with`]); this thin layer reads specs, writes one `<robot>.rs`
//! per spec into `OUT_DIR` only when its content changed, and tells Cargo when to run again.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), vjoint_codegen::BuildError> {
//!     vjoint_codegen::compile("robots/myarm.toml")
//! }
//! ```
//! and in the crate: `include!(concat!(env!("OUT_DIR"), "/myarm.rs"));`.
//!
//! The crate that includes the generated code adds two dependencies: `vjoint-kernel` (the
//! `Robot` trait its unit type implements, `RobotInfo`, `TwistRow`, `KernelError`) and `libm`
//! (the trigonometry), with `vjoint-codegen` as the build dependency:
//!
//! ```toml
//! [dependencies]
//! vjoint-kernel = "0.1"
//! libm = "0.2"
//!
//! [build-dependencies]
//! vjoint-codegen = "0.1"
//! ```
//!
//! Only a crate that runs one of vjoint's controllers on the kernels also adds
//! `vjoint-runtime` (it re-exports the same `Robot` trait, so either path names it).

use std::fmt;
use std::path::{Path, PathBuf};

use crate::generate::{DEFAULT_KERNEL_PATH, GenerateOptions, generate_with};

/// A failed build step: the spec's diagnostics (one line per problem, as `vjoint check` prints
/// them), a generation error ([`crate::generate::GenerateError`], one line), or an I/O problem. `Debug` prints the same text, so `fn main() -> Result<(), BuildError>`
/// in a build script shows the message, not a backtrace.
pub struct BuildError {
    message: String,
}

impl BuildError {
    fn new(message: impl Into<String>) -> Self {
        BuildError {
            message: message.into(),
        }
    }
    /// An I/O failure on `what`.
    pub fn from_io(what: impl AsRef<Path>, e: std::io::Error) -> Self {
        BuildError::new(format!("{}: {e}", what.as_ref().display()))
    }
    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl fmt::Debug for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "vjoint-codegen: the kernels could not be generated:\n{}",
            self.message
        )
    }
}

impl std::error::Error for BuildError {}

/// What one compiled spec produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    /// The robot (and module) name.
    pub robot: String,
    /// The spec that was read.
    pub spec: PathBuf,
    /// The file written (or left alone).
    pub file: PathBuf,
    /// Whether the file was (re)written: false when its content was already up to date.
    pub written: bool,
}

/// Configuration of a build step; see [`configure`].
#[derive(Clone, Debug)]
pub struct Builder {
    out_dir: Option<PathBuf>,
    emit_rerun_if_changed: bool,
    print_warnings: bool,
    kernel_path: String,
    index_file: Option<String>,
    batch: BatchSelection,
    cpu_dispatch: bool,
}

/// Which robots get the batch kernels ([`Builder::batch`], [`Builder::batch_robots`]).
#[derive(Clone, Debug, PartialEq, Eq)]
enum BatchSelection {
    All,
    Named(Vec<String>),
}

impl BatchSelection {
    fn includes(&self, robot: &str) -> bool {
        match self {
            BatchSelection::All => true,
            BatchSelection::Named(names) => names.iter().any(|n| n == robot),
        }
    }
}

/// A builder with the defaults: `OUT_DIR` from the environment, `cargo:rerun-if-changed` lines
/// on, spec warnings printed as `cargo:warning`, kernels implementing `::vjoint_kernel::Robot`.
pub fn configure() -> Builder {
    Builder {
        out_dir: None,
        emit_rerun_if_changed: true,
        print_warnings: true,
        kernel_path: DEFAULT_KERNEL_PATH.into(),
        index_file: None,
        batch: BatchSelection::Named(Vec::new()),
        cpu_dispatch: true,
    }
}

/// Generate the kernels of one spec into `OUT_DIR` with the defaults of [`configure`].
///
/// # Errors
/// The spec's problems, or a failure to write the file.
pub fn compile(spec: impl AsRef<Path>) -> Result<(), BuildError> {
    configure().compile(&[spec]).map(|_| ())
}

/// Write `content` to `path` unless the file already holds exactly that; returns whether it
/// wrote (so an unchanged spec does not touch the file and does not trigger recompilation).
pub fn write_if_changed(path: &Path, content: &str) -> std::io::Result<bool> {
    if let Ok(existing) = std::fs::read(path)
        && existing == content.as_bytes()
    {
        return Ok(false);
    }
    std::fs::write(path, content)?;
    Ok(true)
}

impl Builder {
    /// Where to write the generated files (default: the `OUT_DIR` environment variable).
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Whether to print `cargo:rerun-if-changed=<spec>` for each input (default true; turn it
    /// off outside build scripts).
    pub fn emit_rerun_if_changed(mut self, yes: bool) -> Self {
        self.emit_rerun_if_changed = yes;
        self
    }

    /// Whether to print the specs' warnings as `cargo:warning=` lines (default true).
    pub fn print_warnings(mut self, yes: bool) -> Self {
        self.print_warnings = yes;
        self
    }

    /// Path of the `vjoint-kernel` crate in the generated code (default `::vjoint_kernel`):
    /// set it when the including crate reaches the contract through a re-export
    /// (`crate::kernel`, say). A path that is not a Rust path is a build error.
    pub fn kernel_path(mut self, path: &str) -> Self {
        self.kernel_path = path.to_string();
        self
    }

    /// Whether every spec's module also gets the batch kernels (`<kernel>_lanes`,
    /// `<kernel>_batch`; see [`GenerateOptions::batch`]); default false.
    pub fn batch(mut self, yes: bool) -> Self {
        self.batch = if yes {
            BatchSelection::All
        } else {
            BatchSelection::Named(Vec::new())
        };
        self
    }

    /// Whether the kernels are compiled for AVX2 as well and dispatched at run time (see
    /// [`GenerateOptions::cpu_dispatch`]); default true.
    pub fn cpu_dispatch(mut self, yes: bool) -> Self {
        self.cpu_dispatch = yes;
        self
    }

    /// The batch kernels for the robots of these names only (the `name` of their specs). A
    /// name that none of the compiled specs has is a build error.
    pub fn batch_robots(mut self, robots: &[&str]) -> Self {
        self.batch = BatchSelection::Named(robots.iter().map(|r| r.to_string()).collect());
        self
    }

    /// Also write an index file with one `pub mod <robot> { include!(...) }` per spec, so a
    /// crate can expose every robot with a single `include!`.
    pub fn index_file(mut self, name: &str) -> Self {
        self.index_file = Some(name.to_string());
        self
    }

    /// Generate every spec; one `<robot>.rs` per spec in the output directory.
    ///
    /// # Errors
    /// All problems of every spec (each spec is checked even if an earlier one failed), a
    /// missing `OUT_DIR`, two specs with the same robot name, or an I/O failure.
    pub fn compile<P: AsRef<Path>>(&self, specs: &[P]) -> Result<Vec<Output>, BuildError> {
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| {
                    BuildError::new(
                        "OUT_DIR is not set: call compile() from a build script, or set out_dir()",
                    )
                })?,
        };
        let mut errors = Vec::new();
        let mut generated = Vec::new();
        for spec in specs {
            let spec = spec.as_ref();
            if self.emit_rerun_if_changed {
                println!("cargo:rerun-if-changed={}", spec.display());
            }
            match vjoint_model::load(spec) {
                Err(e) => errors.push(e.to_string()),
                Ok(checked) => {
                    if self.print_warnings {
                        for w in &checked.warnings {
                            println!("cargo:warning={w}");
                        }
                    }
                    let opts = GenerateOptions {
                        spec_name: spec.display().to_string(),
                        kernel_path: self.kernel_path.clone(),
                        batch: self.batch.includes(&checked.model.name),
                        cpu_dispatch: self.cpu_dispatch,
                    };
                    match generate_with(&checked.model, &opts) {
                        Ok(g) => generated.push((
                            checked.model.name.clone(),
                            spec.to_path_buf(),
                            g.source,
                        )),
                        Err(e) => errors.push(e.to_string()),
                    }
                }
            }
        }
        for (i, (name, spec, _)) in generated.iter().enumerate() {
            if let Some((_, other, _)) = generated[..i].iter().find(|(n, _, _)| n == name) {
                errors.push(format!(
                    "{}: error: name: robot {name:?} is also defined by {}: each robot needs its own name (it names the module)",
                    spec.display(),
                    other.display()
                ));
            }
        }
        // (A robot whose spec failed is not reported a second time.)
        if let (BatchSelection::Named(names), true) = (&self.batch, errors.is_empty()) {
            for name in names {
                if !generated.iter().any(|(n, _, _)| n == name) {
                    errors.push(format!(
                        "batch_robots: no spec defines robot {name:?} (the robots compiled: {})",
                        generated
                            .iter()
                            .map(|(n, _, _)| n.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
            }
        }
        if !errors.is_empty() {
            return Err(BuildError::new(errors.join("\n")));
        }
        std::fs::create_dir_all(&out_dir)
            .map_err(|e| BuildError::new(format!("{}: cannot create: {e}", out_dir.display())))?;
        let mut outputs = Vec::new();
        for (robot, spec, source) in generated {
            let file = out_dir.join(format!("{robot}.rs"));
            let written = write_if_changed(&file, &source)
                .map_err(|e| BuildError::new(format!("{}: cannot write: {e}", file.display())))?;
            outputs.push(Output {
                robot,
                spec,
                file,
                written,
            });
        }
        if let Some(index) = &self.index_file {
            let mut text = String::from(
                "// Generated by vjoint-codegen: one module per robot spec. @generated\n",
            );
            for o in &outputs {
                let doc = format!(
                    "Kernels of `{}`, generated from `{}`.",
                    o.robot,
                    o.spec.display()
                );
                text.push_str(&format!(
                    "\n#[doc = {doc:?}]\n// Spec data (a 0.7854 rad limit, say) is not an approximation of a constant.\n#[allow(clippy::approx_constant)]\npub mod {} {{\n    include!({:?});\n}}\n",
                    o.robot,
                    o.file.display().to_string()
                ));
            }
            let file = out_dir.join(index);
            write_if_changed(&file, &text)
                .map_err(|e| BuildError::new(format!("{}: cannot write: {e}", file.display())))?;
        }
        Ok(outputs)
    }
}

//! Model -> Rust source: the pure generation step (no files, no environment).
//!
//! The emitted module is `no_std`, allocation-free and panic-free: fixed-size arrays in and
//! out, `vjoint_kernel::sincos_all` for the trigonometry (vjoint's own sine and cosine, within
//! 1 ulp of `libm`), `libm` for square roots, pivots checked instead of trusted. It uses
//! `vjoint-kernel` (the `Robot` trait and its types, the sine and cosine) and `libm`, nothing
//! else.
//!
//! The rooms: `sections` lists what each kernel's body assigns (the one list the kernel's own
//! function and the fused `dynamics_terms` both emit from), `kernels` holds one emitter per
//! kernel of [`Kernel::ALL`] and the fused one, `module` the constants, `INFO` and the
//! `Robot` impl, `dispatch` wraps every public function so that it runs its AVX2 build where
//! the CPU has one (`vjoint_kernel::dispatch`); this file puts them together and formats the
//! result.

use std::fmt::Write as _;

use proc_macro2::TokenStream;
use quote::quote;
use vjoint_model::Model;

use crate::expr::{ExprId, OpCount, format_source};
use crate::sym::{Kernel, Kernels, Steps};

mod batch;
mod dispatch;
mod kernels;
mod module;
mod sections;
mod step;

/// The version of the generator, written into every generated file's header.
pub const GENERATOR_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A 64-bit fingerprint of a validated model (FNV-1a over its full `Debug` form): the
/// generated module records it as `SPEC_FINGERPRINT`, so a tool that loads a spec can tell
/// whether the kernels it links were generated from the same model.
pub fn fingerprint(model: &Model) -> u64 {
    let text = format!("{model:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Options of [`generate_with`].
#[derive(Clone, Debug)]
pub struct GenerateOptions {
    /// How the header names the spec (e.g. `robots/puma560.toml`).
    pub spec_name: String,
    /// Path of the kernel-contract crate `vjoint-kernel` in the generated code (its `Robot`
    /// trait, `RobotInfo`, `TwistRow`, `KernelError` and pivot tolerance); default
    /// `::vjoint_kernel`. Another path (`crate::kernel`, say) serves a crate that re-exports it.
    pub kernel_path: String,
    /// Also emit the batch kernels (default false): `<kernel>_lanes`, one kernel over
    /// `vjoint_kernel::lanes::LANES` states at once, and `<kernel>_batch` over a slice of
    /// states, for M, g, the inverse dynamics, `M^-1`, the forward dynamics and Lambda, each
    /// state bit for bit the one-state kernel's result. Off by default: they are about as much
    /// source again as the one-state kernels, compiled in the crate that includes the module,
    /// which a robot whose users never evaluate many states at once need not carry.
    pub batch: bool,
    /// Compile every public kernel and step twice, for the target's baseline and with AVX2 and
    /// FMA, and run the second on CPUs that have them (`vjoint_kernel::dispatch`; the same bits
    /// either way, and no `unsafe` in the generated code). Default true; false compiles each
    /// function once (about half the module's compile time), for a build that is never timed
    /// or that sets `-C target-cpu`.
    pub cpu_dispatch: bool,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        GenerateOptions {
            spec_name: "<memory>".into(),
            kernel_path: DEFAULT_KERNEL_PATH.into(),
            batch: false,
            cpu_dispatch: true,
        }
    }
}

/// The default [`GenerateOptions::kernel_path`]: the `vjoint-kernel` crate, which a crate that
/// includes generated code lists in its `[dependencies]` (with `libm`).
pub const DEFAULT_KERNEL_PATH: &str = "::vjoint_kernel";

/// Why generation failed (never for a validated model unless the generator has a bug; reported,
/// not panicked, so a user's build script prints one line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GenerateError {
    /// [`GenerateOptions::kernel_path`] is not a Rust path.
    InvalidKernelPath {
        /// The spec being generated (as [`GenerateOptions::spec_name`]).
        spec: String,
        /// The path given.
        path: String,
    },
    /// The emitted code did not parse as Rust (a generator bug, or a name Rust refuses).
    Unparsable {
        /// The spec being generated (as [`GenerateOptions::spec_name`]).
        spec: String,
        /// The robot's name.
        robot: String,
        /// The parser's message.
        message: String,
    },
}

impl std::fmt::Display for GenerateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GenerateError::InvalidKernelPath { spec, path } => write!(
                f,
                "{spec}: error: kernel path {path:?} is not a Rust path (e.g. `::vjoint_kernel`)"
            ),
            GenerateError::Unparsable {
                spec,
                robot,
                message,
            } => write!(
                f,
                "{spec}: error: the code generated for robot {robot:?} does not parse as Rust ({message}); please report it as a vjoint-codegen bug"
            ),
        }
    }
}

impl std::error::Error for GenerateError {}

/// The result of generation: the source and what it costs.
#[derive(Clone, Debug)]
pub struct Generated {
    /// Formatted Rust source of the robot's module.
    pub source: String,
    /// Arithmetic per kernel after sharing, in [`Kernel::ALL`] order.
    pub op_counts: Vec<(Kernel, OpCount)>,
    /// Arithmetic of the control-step functions (`virtual_osc_step` where the robot has
    /// virtual joints, `plain_osc_step`), by function name.
    pub step_op_counts: Vec<(&'static str, OpCount)>,
}

/// Generate the kernels module for `model` with default options.
///
/// # Errors
/// See [`generate_with`].
pub fn generate(model: &Model) -> Result<Generated, GenerateError> {
    generate_with(model, &GenerateOptions::default())
}

/// Generate the kernels module for `model`.
///
/// # Errors
/// [`GenerateError`]: a kernel path that is not a Rust path, or emitted code that does not
/// parse (a generator bug: never a panic, so a build script reports it).
pub fn generate_with(model: &Model, opts: &GenerateOptions) -> Result<Generated, GenerateError> {
    let kp: TokenStream = syn::parse_str::<syn::Path>(&opts.kernel_path)
        .ok()
        .and_then(|_| opts.kernel_path.parse().ok())
        .ok_or_else(|| GenerateError::InvalidKernelPath {
            spec: opts.spec_name.clone(),
            path: opts.kernel_path.clone(),
        })?;
    let mut k = Kernels::build(model);
    let op_counts: Vec<(Kernel, OpCount)> =
        Kernel::ALL.iter().map(|&kn| (kn, k.op_count(kn))).collect();
    let steps = Steps::build(&mut k, model);
    let step_op_counts = steps.op_counts(&k.graph);
    // Folded inertial constants get names (module-level `const` items, documented by what
    // they fold); the emitters of the kernels and of the steps write the names.
    let mut outputs: Vec<ExprId> = Kernel::ALL.iter().flat_map(|&kn| k.outputs(kn)).collect();
    outputs.extend(steps.plain_step.outputs());
    if let Some(v) = &steps.virtual_step {
        outputs.extend(v.outputs());
    }
    let mut named = k.graph.constant_names(&outputs);
    // A regrouped parameter's name (`XXR3`) has no `_`: never the robot's type name.
    let type_name = upper_camel(&model.name);
    for n in named.iter_mut().filter(|n| n.name == type_name) {
        n.name.push_str("_PARAMETER");
    }
    k.graph.use_constant_names(&named);
    let named_items = module::named_constants(&named);
    let cx = kernels::Context {
        k: &k,
        kernel_path: &kp,
    };
    let constants = module::constants(model, &k, &kp);
    let kernel_fns = Kernel::ALL.iter().map(|&kn| kernels::kernel_fn(kn, &cx));
    let fused_fn = kernels::fused_fn(&cx);
    let step_fns = step::step_fns(&cx, &steps);
    let batch_fns = if opts.batch {
        batch::batch_fns(&cx)
    } else {
        TokenStream::new()
    };
    let robot_impl = module::robot_impl(model, &kp, &opts.kernel_path);
    let file = quote! {
        #constants
        #named_items

        /// Copy the upper triangle of a square matrix into its lower triangle.
        #[allow(clippy::needless_range_loop)]
        fn fill_lower<const K: usize>(a: &mut [[f64; K]; K]) {
            for i in 1..K {
                for j in 0..i {
                    a[i][j] = a[j][i];
                }
            }
        }

        #(#kernel_fns)*
        #fused_fn
        #step_fns
        #batch_fns
        #robot_impl
    };
    let unparsable = |message: &str| GenerateError::Unparsable {
        spec: opts.spec_name.clone(),
        robot: model.name.clone(),
        message: message.to_owned(),
    };
    let file = if opts.cpu_dispatch {
        dispatch::dispatch_all(file, &kp).map_err(|m| unparsable(&m))?
    } else {
        file
    };
    let formatted = format_source(file).map_err(|e| unparsable(&e.to_string()))?;
    let source = header(model, opts, &op_counts, &step_op_counts) + &space_items(&formatted);
    Ok(Generated {
        source,
        op_counts,
        step_op_counts,
    })
}

fn header(
    model: &Model,
    opts: &GenerateOptions,
    counts: &[(Kernel, OpCount)],
    step_counts: &[(&str, OpCount)],
) -> String {
    let mut h = String::new();
    let _ = writeln!(
        h,
        "// Generated by vjoint-codegen {GENERATOR_VERSION} from `{}` (robot `{}`). Do not edit:",
        comment_text(&opts.spec_name),
        model.name
    );
    let _ = writeln!(h, "// change the spec and regenerate. @generated");
    let _ = writeln!(h, "//");
    let chain: Vec<&str> = model.chain.iter().map(|&j| model.joint_name(j)).collect();
    let _ = writeln!(
        h,
        "// Augmented chain ({} real + {} virtual): {}",
        model.n_real(),
        model.n_virtual(),
        chain.join(" ")
    );
    let rows: Vec<&str> = model.task_rows.iter().map(|r| r.name()).collect();
    let _ = writeln!(h, "// Task rows: {}", rows.join(" "));
    let _ = writeln!(h, "//");
    let _ = writeln!(h, "// Operations per kernel, after sharing:");
    for (k, c) in counts {
        let _ = writeln!(h, "//   {:<26} {c}", k.name());
    }
    let _ = writeln!(
        h,
        "// The control steps (each one function, kernels included):"
    );
    for (name, c) in step_counts {
        let _ = writeln!(h, "//   {name:<26} {c}");
    }
    h.push('\n');
    h
}

/// `text` as it may stand inside a line comment: line breaks and other control characters
/// (`\n`, `\r`, U+2028, ...) escaped as in a Rust string (`\n`, `\u{2028}`), so that the
/// comment cannot end early and let the rest of a spec path read as code; `*/` written `*\/`,
/// so that the text does not close a block comment either. Any other character is kept.
fn comment_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut previous = '\0';
    for c in text.chars() {
        if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
            out.extend(c.escape_default());
        } else if c == '/' && previous == '*' {
            out.push_str("\\/");
        } else {
            out.push(c);
        }
        previous = c;
    }
    out
}

/// A blank line before each top-level item (prettyplease packs them). A line that opens with a
/// closing delimiter (`}`, `)`, `]`, or the `>` of a generic list broken over lines, as a long
/// return type's `> {`) ends an item that spans lines; it never starts one.
fn space_items(src: &str) -> String {
    let mut out = String::with_capacity(src.len() + 1024);
    let mut previous = "";
    for line in src.lines() {
        let starts_item = !line.is_empty() && !line.starts_with([' ', '}', ')', ']', '>']);
        let previous_is_head =
            previous.starts_with("///") || previous.starts_with("#[") || previous.is_empty();
        if starts_item && !previous_is_head {
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
        previous = line;
    }
    out
}

/// `puma560_plain` -> `Puma560Plain`: the unit type's name, by the model's one rule
/// ([`vjoint_model::ident::type_name`], which validation checks for keywords and clashes).
pub fn upper_camel(name: &str) -> String {
    vjoint_model::ident::type_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_are_spaced_and_a_long_return_type_closes_without_a_blank_line() {
        let src = quote! {
            pub const A: f64 = 1.0;
            pub fn step(input: &::vjoint_kernel::OscStepInput<N_REAL, DOF, TASK_DIM>) -> Result<
                ::vjoint_kernel::OscStepOutput<DOF, TASK_DIM>,
                ::vjoint_kernel::KernelError,
            > { todo!() }
        };
        let formatted = format_source(src).unwrap();
        // What prettyplease writes: the return type broken over lines, its `>` in column 0.
        assert!(formatted.contains("KernelError,\n> {\n"), "{formatted}");
        let spaced = space_items(&formatted);
        assert!(spaced.contains("KernelError,\n> {\n"), "{spaced}");
        assert!(spaced.contains("1.0;\n\npub fn step("), "{spaced}");
        let blank_lines = spaced.lines().filter(|l| l.is_empty()).count();
        assert_eq!(blank_lines, 1, "{spaced}");
    }
}

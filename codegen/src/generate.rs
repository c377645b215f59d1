//! Model -> Rust source: the pure generation step (no files, no environment).
//!
//! The emitted module is `no_std`, allocation-free and panic-free: fixed-size arrays in and
//! out, `libm` for the trigonometry, pivots checked instead of trusted.

use std::fmt::Write as _;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use vjoint_model::{ChainJoint, Model};

use crate::expr::{Emitter, ExprId, Graph, OpCount, float_literal as lit, format_source};
use crate::sym::{Kernel, Kernels};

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
}

impl Default for GenerateOptions {
    fn default() -> Self {
        GenerateOptions {
            spec_name: "<memory>".into(),
            kernel_path: DEFAULT_KERNEL_PATH.into(),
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
}

/// Generate the kernels module for `model` with default options.
///
/// # Errors
/// See [`generate_with`].
pub fn generate(model: &Model) -> Result<Generated, GenerateError> {
    generate_with(model, &GenerateOptions::default())
}

/// An unsuffixed integer literal (`3`, not `3usize`).
fn int(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// Whether any node reachable from `outputs` is the input `input`.
fn uses(graph: &Graph, outputs: &[ExprId], input: ExprId) -> bool {
    let mut seen = vec![false; graph.len()];
    let mut stack: Vec<ExprId> = outputs.to_vec();
    while let Some(n) = stack.pop() {
        if n == input {
            return true;
        }
        if std::mem::replace(&mut seen[n.index()], true) {
            continue;
        }
        stack.extend(graph.node(n).operands());
    }
    false
}

fn uses_any(graph: &Graph, outputs: &[ExprId], inputs: &[ExprId]) -> bool {
    inputs.iter().any(|&i| uses(graph, outputs, i))
}

/// `let _ = name;` for a parameter the kernel does not read (a robot whose M does not depend
/// on q1, say), so the signature stays uniform without warnings.
fn touch_unused(graph: &Graph, outputs: &[ExprId], inputs: &[ExprId], name: &str) -> TokenStream {
    if uses_any(graph, outputs, inputs) {
        TokenStream::new()
    } else {
        let id = Ident::new(name, Span::call_site());
        quote!(let _ = #id;)
    }
}

/// Assignments of the non-zero entries of a matrix (`upper`: only `i <= j`).
fn matrix_targets(
    name: &str,
    m: &[Vec<ExprId>],
    upper: bool,
    g: &Graph,
) -> Vec<(ExprId, TokenStream)> {
    let id = Ident::new(name, Span::call_site());
    let mut out = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            if (upper && j < i) || g.is_zero(e) {
                continue;
            }
            let (i, j) = (int(i), int(j));
            out.push((e, quote!(#id[#i][#j])));
        }
    }
    out
}

fn vector_targets(name: &str, v: &[ExprId], g: &Graph) -> Vec<(ExprId, TokenStream)> {
    let id = Ident::new(name, Span::call_site());
    v.iter()
        .enumerate()
        .filter(|(_, e)| !g.is_zero(**e))
        .map(|(i, &e)| {
            let i = int(i);
            (e, quote!(#id[#i]))
        })
        .collect()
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
    let k = Kernels::build(model);
    let g = &k.graph;
    let op_counts: Vec<(Kernel, OpCount)> =
        Kernel::ALL.iter().map(|&kn| (kn, k.op_count(kn))).collect();

    let (n, dof, m, nv) = (k.n_real, k.dof, k.task_dim, model.n_virtual());
    let (n_lit, dof_lit, m_lit, nv_lit) = (int(n), int(dof), int(m), int(nv));

    let names: Vec<&str> = model.chain.iter().map(|&j| model.joint_name(j)).collect();
    let is_virtual: Vec<bool> = model
        .chain
        .iter()
        .map(|j| matches!(j, ChainJoint::Virtual(_)))
        .collect();
    let real_index = model.real_chain_indices();
    let virtual_index = model.virtual_chain_indices();
    let real_index_lit: Vec<Literal> = real_index.iter().map(|&i| int(i)).collect();
    let task_rows: Vec<TokenStream> = model
        .task_rows
        .iter()
        .map(|r| twist_row(&kp, r.twist_index()))
        .collect();
    let vel_limit: Vec<TokenStream> = model
        .joints
        .iter()
        .map(|j| lit(j.limits.velocity.unwrap_or(f64::INFINITY)))
        .collect();
    let effort_limit: Vec<TokenStream> = model
        .joints
        .iter()
        .map(|j| lit(j.limits.effort.unwrap_or(f64::INFINITY)))
        .collect();
    let pos_lo: Vec<TokenStream> = model
        .joints
        .iter()
        .map(|j| lit(j.limits.position.map_or(f64::NEG_INFINITY, |p| p[0])))
        .collect();
    let pos_hi: Vec<TokenStream> = model
        .joints
        .iter()
        .map(|j| lit(j.limits.position.map_or(f64::INFINITY, |p| p[1])))
        .collect();
    let gravity_vec: Vec<TokenStream> = model.gravity.iter().map(|&x| lit(x)).collect();
    let robot_name = &model.name;

    // ---- pose
    let pose_fn = {
        let mut e = Emitter::new();
        let outs: Vec<ExprId> = k.pose.concat();
        let unused = touch_unused(g, &outs, &k.q, "q");
        let body = e.emit_section(
            g,
            "Forward kinematics to the control point",
            &matrix_targets("pose", &k.pose, false, g),
        );
        quote! {
            /// Pose of the control point in the base frame, 4 x 4 homogeneous, row-major.
            ///
            /// `q`: real joint positions (rad or m), chain order of the real joints.
            pub fn pose(q: &[f64; N_REAL]) -> [[f64; 4]; 4] {
                #unused
                let mut pose = [[0.0_f64; 4]; 4];
                pose[3][3] = 1.0;
                #body
                pose
            }
        }
    };

    // ---- jacobian
    let jac_fn = {
        let mut e = Emitter::new();
        let outs: Vec<ExprId> = k.jacobian.concat();
        let unused = touch_unused(g, &outs, &k.q, "q");
        let body = e.emit_section(
            g,
            "Columns: revolute [a x (p - o); a], prismatic [a; 0]",
            &matrix_targets("jacobian", &k.jacobian, false, g),
        );
        quote! {
            /// Augmented geometric Jacobian at the control point, task rows x augmented joints
            /// (`TASK_DIM x DOF`), base frame, rows `[v; w]` restricted to [`TASK_ROWS`].
            ///
            /// `q`: real joint positions; virtual joints sit at 0.
            pub fn jacobian(q: &[f64; N_REAL]) -> [[f64; DOF]; TASK_DIM] {
                #unused
                let mut jacobian = [[0.0_f64; DOF]; TASK_DIM];
                #body
                jacobian
            }
        }
    };

    let symmetric_fill = |name: &str, size: usize| {
        let id = Ident::new(name, Span::call_site());
        if size <= 1 {
            return TokenStream::new();
        }
        let mut ts = crate::expr::section_marker("Lower triangle by symmetry");
        ts.extend(quote!(fill_lower(&mut #id);));
        ts
    };

    // ---- mass matrix
    let mass_fn = {
        let mut e = Emitter::new();
        let outs = k.outputs(Kernel::MassMatrix);
        let unused = touch_unused(g, &outs, &k.q, "q");
        let body = e.emit_section(
            g,
            "Composite-rigid-body algorithm, upper triangle",
            &matrix_targets("mass", &k.mass, true, g),
        );
        let fill = symmetric_fill("mass", dof);
        quote! {
            /// Augmented joint-space mass matrix `M(q)` (`DOF x DOF`, symmetric positive
            /// definite): link inertias, reflected rotor inertia on the real joints' diagonal,
            /// each virtual joint's own inertia on its diagonal.
            ///
            /// `q`: real joint positions; virtual joints sit at 0.
            pub fn mass_matrix(q: &[f64; N_REAL]) -> [[f64; DOF]; DOF] {
                #unused
                let mut mass = [[0.0_f64; DOF]; DOF];
                #body
                #fill
                mass
            }
        }
    };

    // ---- gravity
    let gravity_fn = {
        let mut e = Emitter::new();
        let unused = touch_unused(g, &k.gravity, &k.q, "q");
        let body = e.emit_section(
            g,
            "Newton-Euler, base accelerated against gravity",
            &vector_targets("tau", &k.gravity, g),
        );
        quote! {
            /// Gravity torques `g(q)` (`DOF`): the joint torques that hold the arm still.
            ///
            /// `q`: real joint positions; virtual joints sit at 0.
            pub fn gravity(q: &[f64; N_REAL]) -> [f64; DOF] {
                #unused
                let mut tau = [0.0_f64; DOF];
                #body
                tau
            }
        }
    };

    // ---- bias
    let bias_fn = {
        let mut e = Emitter::new();
        let uq = touch_unused(g, &k.bias, &k.q, "q");
        let uqd = touch_unused(g, &k.bias, &k.qd, "qd");
        let body = e.emit_section(
            g,
            "Newton-Euler without gravity, qdd = 0",
            &vector_targets("tau", &k.bias, g),
        );
        quote! {
            /// Coriolis and centrifugal torques `b(q, qd) = C(q, qd) qd` (`DOF`).
            ///
            /// `q`: real joint positions (virtual joints at 0); `qd`: augmented joint rates in
            /// chain order (virtual rates usually 0).
            pub fn bias(q: &[f64; N_REAL], qd: &[f64; DOF]) -> [f64; DOF] {
                #uq
                #uqd
                let mut tau = [0.0_f64; DOF];
                #body
                tau
            }
        }
    };

    // ---- jdot qdot
    let jdot_fn = {
        let mut e = Emitter::new();
        let uq = touch_unused(g, &k.jdot_qdot, &k.q, "q");
        let uqd = touch_unused(g, &k.jdot_qdot, &k.qd, "qd");
        let body = e.emit_section(
            g,
            "Velocities and accelerations out to the control point",
            &vector_targets("acc", &k.jdot_qdot, g),
        );
        quote! {
            /// `Jdot qd` on the task rows (`TASK_DIM`): the control point's acceleration with
            /// zero joint accelerations, base frame.
            ///
            /// `q`: real joint positions; `qd`: augmented joint rates in chain order.
            pub fn jdot_qdot(q: &[f64; N_REAL], qd: &[f64; DOF]) -> [f64; TASK_DIM] {
                #uq
                #uqd
                let mut acc = [0.0_f64; TASK_DIM];
                #body
                acc
            }
        }
    };

    // ---- Lambda
    let err_path = quote!(#kp::KernelError);
    let lambda_fn = {
        let mut e = Emitter::new();
        e.declare_outputs(g, &k.outputs(Kernel::OperationalSpaceInertia));
        let s1 = e.emit_section(
            g,
            "M = L D L^T: the pivots of the mass matrix",
            &vector_targets("mass_pivots", &k.mass_pivots, g),
        );
        let mut s2 = e.emit_section(
            g,
            "J M^-1 J^T = Y^T D^-1 Y, Y = L^-1 J^T; its pivots",
            &vector_targets("task_diagonal", &k.task_diagonal, g),
        );
        s2.extend(e.emit_assignments(g, &vector_targets("task_pivots", &k.task_pivots, g)));
        let s3 = e.emit_section(
            g,
            "Lambda = L_A^-T D_A^-1 L_A^-1, upper triangle",
            &matrix_targets("lambda", &k.lambda, true, g),
        );
        let fill = symmetric_fill("lambda", m);
        quote! {
            /// Operational-space inertia `Lambda = (J M^-1 J^T)^-1` (`TASK_DIM x TASK_DIM`),
            /// Khatib 1987, through a fixed-size `L D L^T` of `M` and of `J M^-1 J^T`.
            ///
            /// `q`: real joint positions; virtual joints sit at 0.
            ///
            /// # Errors
            /// `NonFiniteInput` if `q` has a NaN or infinity; `NotPositiveDefinite { index }`
            /// if a pivot of M is not positive; `RankDeficient { row }` if a pivot of
            /// `J M^-1 J^T` is at or below [`RELATIVE_PIVOT_TOLERANCE`] times its largest
            /// diagonal entry (the task Jacobian lost rank: a plain arm at a singularity).
            pub fn operational_space_inertia(
                q: &[f64; N_REAL],
            ) -> Result<[[f64; TASK_DIM]; TASK_DIM], #err_path> {
                if !q.iter().all(|x| x.is_finite()) {
                    return Err(#err_path::NonFiniteInput);
                }
                let mut mass_pivots = [0.0_f64; DOF];
                let mut task_diagonal = [0.0_f64; TASK_DIM];
                let mut task_pivots = [0.0_f64; TASK_DIM];
                let mut lambda = [[0.0_f64; TASK_DIM]; TASK_DIM];
                #s1
                #s2
                #s3
                let mass_scale = mass_pivots.iter().fold(0.0_f64, |a, &b| a.max(b));
                for (index, &d) in mass_pivots.iter().enumerate() {
                    if d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * mass_scale {
                        return Err(#err_path::NotPositiveDefinite { index });
                    }
                }
                let task_scale = task_diagonal.iter().fold(0.0_f64, |a, &b| a.max(b));
                for (row, &d) in task_pivots.iter().enumerate() {
                    if d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * task_scale {
                        return Err(#err_path::RankDeficient { row });
                    }
                }
                #fill
                Ok(lambda)
            }
        }
    };

    // ---- fused: everything a torque controller reads, sharing FK and the sines
    let fused_fn = {
        let mut e = Emitter::new();
        let mut all: Vec<ExprId> = k.pose.concat();
        all.extend(k.jacobian.concat());
        all.extend(k.outputs(Kernel::MassMatrix));
        all.extend(&k.gravity);
        all.extend(&k.bias);
        all.extend(&k.jdot_qdot);
        e.declare_outputs(g, &all);
        let uq = touch_unused(g, &all, &k.q, "q");
        let uqd = touch_unused(g, &all, &k.qd, "qd");
        let mut body = e.emit_section(
            g,
            "Forward kinematics to the control point",
            &matrix_targets("pose", &k.pose, false, g),
        );
        body.extend(e.emit_section(
            g,
            "Jacobian columns",
            &matrix_targets("jacobian", &k.jacobian, false, g),
        ));
        body.extend(e.emit_section(
            g,
            "Composite-rigid-body algorithm, upper triangle",
            &matrix_targets("mass", &k.mass, true, g),
        ));
        body.extend(e.emit_section(
            g,
            "Newton-Euler, base accelerated against gravity",
            &vector_targets("gravity", &k.gravity, g),
        ));
        body.extend(e.emit_section(
            g,
            "Newton-Euler without gravity, qdd = 0",
            &vector_targets("bias", &k.bias, g),
        ));
        body.extend(e.emit_section(
            g,
            "Velocities and accelerations out to the control point",
            &vector_targets("acc", &k.jdot_qdot, g),
        ));
        let fill = if dof > 1 {
            let mut ts = crate::expr::section_marker("Lower triangle by symmetry");
            ts.extend(quote!(fill_lower(mass);));
            ts
        } else {
            TokenStream::new()
        };
        quote! {
            /// [`pose`], [`jacobian`], [`mass_matrix`], [`gravity`], [`bias`] and
            /// [`jdot_qdot`] in one pass, sharing the forward kinematics, the joint sines and
            /// every common subexpression: what a torque controller reads at each step.
            ///
            /// `q`: real joint positions; `qd`: augmented joint rates in chain order. Results
            /// are written into the arguments, every entry (dimensions as in the single
            /// kernels).
            #[allow(clippy::too_many_arguments)]
            pub fn dynamics_terms(
                q: &[f64; N_REAL],
                qd: &[f64; DOF],
                pose: &mut [[f64; 4]; 4],
                jacobian: &mut [[f64; DOF]; TASK_DIM],
                mass: &mut [[f64; DOF]; DOF],
                gravity: &mut [f64; DOF],
                bias: &mut [f64; DOF],
                acc: &mut [f64; TASK_DIM],
            ) {
                #uq
                #uqd
                *pose = [[0.0_f64; 4]; 4];
                pose[3][3] = 1.0;
                *jacobian = [[0.0_f64; DOF]; TASK_DIM];
                *mass = [[0.0_f64; DOF]; DOF];
                *gravity = [0.0_f64; DOF];
                *bias = [0.0_f64; DOF];
                *acc = [0.0_f64; TASK_DIM];
                #body
                #fill
            }
        }
    };

    let type_name = format_ident!("{}", upper_camel(robot_name));
    let trait_impl = {
        let path = &kp;
        let p = &opts.kernel_path;
        {
            let doc = format!(
                "The generated kernels of `{robot_name}` behind the [`Robot`]({p}::Robot) trait of `vjoint-kernel`."
            );
            quote! {
                #[doc = #doc]
                #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
                pub struct #type_name;

                impl #path::Robot<N_REAL, DOF, TASK_DIM> for #type_name {
                    fn info(&self) -> &#path::RobotInfo<N_REAL, DOF, TASK_DIM> {
                        &INFO
                    }
                    fn pose(&self, q: &[f64; N_REAL]) -> [[f64; 4]; 4] {
                        pose(q)
                    }
                    fn jacobian(&self, q: &[f64; N_REAL]) -> [[f64; DOF]; TASK_DIM] {
                        jacobian(q)
                    }
                    fn mass_matrix(&self, q: &[f64; N_REAL]) -> [[f64; DOF]; DOF] {
                        mass_matrix(q)
                    }
                    fn gravity(&self, q: &[f64; N_REAL]) -> [f64; DOF] {
                        gravity(q)
                    }
                    fn bias(&self, q: &[f64; N_REAL], qd: &[f64; DOF]) -> [f64; DOF] {
                        bias(q, qd)
                    }
                    fn jdot_qdot(&self, q: &[f64; N_REAL], qd: &[f64; DOF]) -> [f64; TASK_DIM] {
                        jdot_qdot(q, qd)
                    }
                    fn operational_space_inertia(
                        &self,
                        q: &[f64; N_REAL],
                    ) -> Result<[[f64; TASK_DIM]; TASK_DIM], #path::KernelError> {
                        operational_space_inertia(q)
                    }
                    fn dynamics_terms(
                        &self,
                        q: &[f64; N_REAL],
                        qd: &[f64; DOF],
                    ) -> #path::DynamicsTerms<N_REAL, DOF, TASK_DIM> {
                        let mut t = #path::DynamicsTerms {
                            pose: [[0.0; 4]; 4],
                            jacobian: [[0.0; DOF]; TASK_DIM],
                            mass: [[0.0; DOF]; DOF],
                            gravity: [0.0; DOF],
                            bias: [0.0; DOF],
                            jdot_qdot: [0.0; TASK_DIM],
                        };
                        dynamics_terms(
                            q,
                            qd,
                            &mut t.pose,
                            &mut t.jacobian,
                            &mut t.mass,
                            &mut t.gravity,
                            &mut t.bias,
                            &mut t.jdot_qdot,
                        );
                        t
                    }
                }

                /// Names, roles, gains and limits of this robot's joints.
                pub const INFO: #path::RobotInfo<N_REAL, DOF, TASK_DIM> = #path::RobotInfo {
                    name: NAME,
                    joint_names: JOINT_NAMES,
                    is_virtual: IS_VIRTUAL,
                    real_index: REAL_INDEX,
                    task_rows: TASK_ROWS,
                    gravity: GRAVITY,
                    virtual_stiffness: VIRTUAL_STIFFNESS_BY_CHAIN,
                    virtual_damping: VIRTUAL_DAMPING_BY_CHAIN,
                    velocity_limit: VELOCITY_LIMIT,
                    effort_limit: EFFORT_LIMIT,
                    position_lower: POSITION_LOWER,
                    position_upper: POSITION_UPPER,
                };
            }
        }
    };

    // Per-chain stiffness/damping (0 on real joints), handy for the null-space potential.
    let mut stiff_chain = vec![lit(0.0); dof];
    let mut damp_chain = vec![lit(0.0); dof];
    for (i, v) in model.virtual_joints.iter().enumerate() {
        stiff_chain[virtual_index[i]] = lit(v.stiffness);
        damp_chain[virtual_index[i]] = lit(v.damping);
    }

    let fingerprint = Literal::u64_unsuffixed(fingerprint(model));
    let file = quote! {
        /// Robot name, as in the spec.
        pub const NAME: &str = #robot_name;
        /// Fingerprint of the model these kernels were generated from
        /// (`vjoint_codegen::generate::fingerprint`).
        pub const SPEC_FINGERPRINT: u64 = #fingerprint;
        /// Number of real joints `n`.
        pub const N_REAL: usize = #n_lit;
        /// Number of virtual joints `v`.
        pub const N_VIRTUAL: usize = #nv_lit;
        /// Size of the augmented chain `n + v`.
        pub const DOF: usize = #dof_lit;
        /// Number of task rows `m`.
        pub const TASK_DIM: usize = #m_lit;
        /// Joint names in augmented chain order.
        pub const JOINT_NAMES: [&str; DOF] = [#(#names),*];
        /// Whether each chain joint is virtual.
        pub const IS_VIRTUAL: [bool; DOF] = [#(#is_virtual),*];
        /// Chain index of each real joint.
        pub const REAL_INDEX: [usize; N_REAL] = [#(#real_index_lit),*];
        /// The controlled rows of the twist `[vx vy vz wx wy wz]`, in task order.
        pub const TASK_ROWS: [#kp::TwistRow; TASK_DIM] = [#(#task_rows),*];
        /// Gravity in the base frame (m/s^2).
        pub const GRAVITY: [f64; 3] = [#(#gravity_vec),*];
        /// Virtual stiffness by chain index (0 for real joints).
        pub const VIRTUAL_STIFFNESS_BY_CHAIN: [f64; DOF] = [#(#stiff_chain),*];
        /// Virtual damping by chain index (0 for real joints).
        pub const VIRTUAL_DAMPING_BY_CHAIN: [f64; DOF] = [#(#damp_chain),*];
        /// Velocity limit of each real joint (infinite where the spec gives none).
        pub const VELOCITY_LIMIT: [f64; N_REAL] = [#(#vel_limit),*];
        /// Effort limit of each real joint (infinite where the spec gives none).
        pub const EFFORT_LIMIT: [f64; N_REAL] = [#(#effort_limit),*];
        /// Lower position limit of each real joint (-infinity where none).
        pub const POSITION_LOWER: [f64; N_REAL] = [#(#pos_lo),*];
        /// Upper position limit of each real joint (+infinity where none).
        pub const POSITION_UPPER: [f64; N_REAL] = [#(#pos_hi),*];
        /// Relative pivot tolerance of [`operational_space_inertia`] (the project's one
        /// tolerance, from `vjoint-kernel`).
        pub const RELATIVE_PIVOT_TOLERANCE: f64 = #kp::RELATIVE_PIVOT_TOLERANCE;

        /// Copy the upper triangle of a square matrix into its lower triangle.
        #[allow(clippy::needless_range_loop)]
        fn fill_lower<const K: usize>(a: &mut [[f64; K]; K]) {
            for i in 1..K {
                for j in 0..i {
                    a[i][j] = a[j][i];
                }
            }
        }

        #pose_fn
        #jac_fn
        #mass_fn
        #gravity_fn
        #bias_fn
        #jdot_fn
        #lambda_fn
        #fused_fn
        #trait_impl
    };
    let formatted = format_source(file).map_err(|e| GenerateError::Unparsable {
        spec: opts.spec_name.clone(),
        robot: model.name.clone(),
        message: e.to_string(),
    })?;
    let source = header(model, opts, &op_counts) + &space_items(&formatted);
    Ok(Generated { source, op_counts })
}

/// `::vjoint_kernel::TwistRow::Rx` for twist index 3 (variant names from `vjoint-kernel`).
fn twist_row(kp: &TokenStream, index: usize) -> TokenStream {
    let row = vjoint_kernel::TwistRow::from_index(index).unwrap_or(vjoint_kernel::TwistRow::X);
    let variant = format_ident!("{row:?}");
    quote!(#kp::TwistRow::#variant)
}

fn header(model: &Model, opts: &GenerateOptions, counts: &[(Kernel, OpCount)]) -> String {
    let mut h = String::new();
    let _ = writeln!(
        h,
        "// Generated by vjoint-codegen {GENERATOR_VERSION} from `{}` (robot `{}`). Do not edit:",
        opts.spec_name, model.name
    );
    let _ = writeln!(h, "// change the spec and regenerate.");
    let _ = writeln!(h, "//");
    let chain: Vec<&str> = model.chain.iter().map(|&j| model.joint_name(j)).collect();
    let _ = writeln!(
        h,
        "// Augmented chain ({} real + {} virtual): {}",
        model.n_real(),
        model.n_virtual(),
        chain.join(" ")
    );
    let rows: Vec<&str> = model.task_rows.iter().map(|r| r.as_str()).collect();
    let _ = writeln!(h, "// Task rows: {}", rows.join(" "));
    let _ = writeln!(h, "//");
    let _ = writeln!(h, "// Operations per kernel, after sharing:");
    for (k, c) in counts {
        let _ = writeln!(h, "//   {:<26} {c}", k.name());
    }
    h.push('\n');
    h
}

/// A blank line before each top-level item (prettyplease packs them). A line that opens with a
/// closing delimiter (`}`, `)`, `]`) ends an item that spans lines; it never starts one.
fn space_items(src: &str) -> String {
    let mut out = String::with_capacity(src.len() + 1024);
    let mut previous = "";
    for line in src.lines() {
        let starts_item = !line.is_empty() && !line.starts_with([' ', '}', ')', ']']);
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

/// `puma560_plain` -> `Puma560Plain`.
pub fn upper_camel(name: &str) -> String {
    name.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

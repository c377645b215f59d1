//! One emitter per kernel, driven by [`Kernel::ALL`], and the fused `dynamics_terms`, which
//! emits the same sections ([`super::sections`]) of the kernels it fuses.

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

use super::sections::{self, FUSED};
use crate::expr::{EmitOptions, Emitter, ExprId, Graph};
use crate::sym::{Kernel, Kernels};

/// What every kernel emitter reads: the symbolic kernels and the path of `vjoint-kernel`.
pub(super) struct Context<'a> {
    /// The robot's kernels on their shared graph.
    pub k: &'a Kernels,
    /// Path of the `vjoint-kernel` crate (`::vjoint_kernel`).
    pub kernel_path: &'a TokenStream,
}

/// The function of one kernel.
pub(super) fn kernel_fn(kernel: Kernel, cx: &Context<'_>) -> TokenStream {
    match kernel {
        Kernel::Pose => pose_fn(cx),
        Kernel::Jacobian => jacobian_fn(cx),
        Kernel::MassMatrix => mass_fn(cx),
        Kernel::Gravity => gravity_fn(cx),
        Kernel::Bias => bias_fn(cx),
        Kernel::JdotQdot => jdot_fn(cx),
        Kernel::OperationalSpaceInertia => lambda_fn(cx),
        Kernel::InverseDynamics => inverse_dynamics_fn(cx),
        Kernel::MassMatrixInverse => mass_inverse_fn(cx),
        Kernel::ForwardDynamics => forward_dynamics_fn(cx),
    }
}

/// An emitter for a one-state function: every sine and cosine of a section from one
/// `vjoint_kernel::sincos_all` call (vjoint's own sine and cosine, within 1 ulp of libm, vectorised).
pub(super) fn scalar_emitter(kp: &TokenStream) -> Emitter {
    Emitter::with_options(EmitOptions {
        sincos_all: Some(quote!(#kp::sincos_all)),
        ..EmitOptions::default()
    })
}

/// The body of one kernel's own function: its sections, with a fresh emitter.
fn body(kernel: Kernel, cx: &Context<'_>) -> TokenStream {
    let mut e = scalar_emitter(cx.kernel_path);
    e.declare_outputs(&cx.k.graph, &cx.k.outputs(kernel));
    sections::emit(
        &mut e,
        &cx.k.graph,
        &sections::sections(kernel, cx.k),
        false,
    )
}

/// `let _ = name;` if `kernel` does not read the input vector `name` (`q` or `qd`).
fn unused(kernel: Kernel, cx: &Context<'_>, name: &str) -> TokenStream {
    let inputs = match name {
        "q" => &cx.k.q,
        "qd" => &cx.k.qd,
        "qdd" => &cx.k.qdd,
        _ => &cx.k.tau,
    };
    touch_unused(&cx.k.graph, &cx.k.outputs(kernel), inputs, name)
}

fn pose_fn(cx: &Context<'_>) -> TokenStream {
    let unused = unused(Kernel::Pose, cx, "q");
    let body = body(Kernel::Pose, cx);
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
}

fn jacobian_fn(cx: &Context<'_>) -> TokenStream {
    let unused = unused(Kernel::Jacobian, cx, "q");
    let body = body(Kernel::Jacobian, cx);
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
}

fn mass_fn(cx: &Context<'_>) -> TokenStream {
    let unused = unused(Kernel::MassMatrix, cx, "q");
    let body = body(Kernel::MassMatrix, cx);
    let fill = symmetric_fill(quote!(&mut mass), cx.k.dof);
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
}

fn gravity_fn(cx: &Context<'_>) -> TokenStream {
    let unused = unused(Kernel::Gravity, cx, "q");
    let body = body(Kernel::Gravity, cx);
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
}

fn bias_fn(cx: &Context<'_>) -> TokenStream {
    let (uq, uqd) = (
        unused(Kernel::Bias, cx, "q"),
        unused(Kernel::Bias, cx, "qd"),
    );
    let body = body(Kernel::Bias, cx);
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
}

fn jdot_fn(cx: &Context<'_>) -> TokenStream {
    let (uq, uqd) = (
        unused(Kernel::JdotQdot, cx, "q"),
        unused(Kernel::JdotQdot, cx, "qd"),
    );
    let body = body(Kernel::JdotQdot, cx);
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
}

fn lambda_fn(cx: &Context<'_>) -> TokenStream {
    let err = {
        let kp = cx.kernel_path;
        quote!(#kp::KernelError)
    };
    let body = body(Kernel::OperationalSpaceInertia, cx);
    let fill = symmetric_fill(quote!(&mut lambda), cx.k.task_dim);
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
        ) -> Result<[[f64; TASK_DIM]; TASK_DIM], #err> {
            if !q.iter().all(|x| x.is_finite()) {
                return Err(#err::NonFiniteInput);
            }
            let mut mass_pivots = [0.0_f64; DOF];
            let mut task_diagonal = [0.0_f64; TASK_DIM];
            let mut task_pivots = [0.0_f64; TASK_DIM];
            let mut lambda = [[0.0_f64; TASK_DIM]; TASK_DIM];
            #body
            let mass_scale = mass_pivots.iter().fold(0.0_f64, |a, &b| a.max(b));
            for (index, &d) in mass_pivots.iter().enumerate() {
                if d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * mass_scale {
                    return Err(#err::NotPositiveDefinite { index });
                }
            }
            let task_scale = task_diagonal.iter().fold(0.0_f64, |a, &b| a.max(b));
            for (row, &d) in task_pivots.iter().enumerate() {
                if d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * task_scale {
                    return Err(#err::RankDeficient { row });
                }
            }
            #fill
            Ok(lambda)
        }
    }
}

fn inverse_dynamics_fn(cx: &Context<'_>) -> TokenStream {
    let k = Kernel::InverseDynamics;
    let (uq, uqd, uqdd) = (
        unused(k, cx, "q"),
        unused(k, cx, "qd"),
        unused(k, cx, "qdd"),
    );
    let body = body(k, cx);
    quote! {
        /// Inverse dynamics `tau = M(q) qdd + b(q, qd) + g(q)` (`DOF`) by one recursive
        /// Newton-Euler pass with the joint accelerations (the joints' own inertias included,
        /// as on the diagonal of [`mass_matrix`]).
        ///
        /// `q`: real joint positions (virtual joints at 0); `qd`, `qdd`: augmented joint rates
        /// and accelerations in chain order.
        pub fn inverse_dynamics(
            q: &[f64; N_REAL],
            qd: &[f64; DOF],
            qdd: &[f64; DOF],
        ) -> [f64; DOF] {
            #uq
            #uqd
            #uqdd
            let mut tau = [0.0_f64; DOF];
            #body
            tau
        }
    }
}

/// The pivot test of `M` shared by `M^-1` and the forward dynamics (as in Lambda).
fn mass_pivot_check(err: &TokenStream) -> TokenStream {
    quote! {
        let mass_scale = mass_pivots.iter().fold(0.0_f64, |a, &b| a.max(b));
        for (index, &d) in mass_pivots.iter().enumerate() {
            if d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * mass_scale {
                return Err(#err::NotPositiveDefinite { index });
            }
        }
    }
}

fn mass_inverse_fn(cx: &Context<'_>) -> TokenStream {
    let err = {
        let kp = cx.kernel_path;
        quote!(#kp::KernelError)
    };
    let uq = unused(Kernel::MassMatrixInverse, cx, "q");
    let body = body(Kernel::MassMatrixInverse, cx);
    let check = mass_pivot_check(&err);
    let fill = symmetric_fill(quote!(&mut inverse), cx.k.dof);
    quote! {
        /// Inverse mass matrix `M(q)^-1` (`DOF x DOF`), through a fixed-size `L D L^T` of `M`
        /// unrolled on its known zeros: `M^-1 = L^-T D^-1 L^-1`.
        ///
        /// `q`: real joint positions; virtual joints sit at 0.
        ///
        /// # Errors
        /// `NonFiniteInput` if `q` has a NaN or infinity; `NotPositiveDefinite { index }` if
        /// pivot `index` of M is at or below [`RELATIVE_PIVOT_TOLERANCE`] times the largest
        /// pivot (the pivot test of [`operational_space_inertia`]).
        pub fn mass_matrix_inverse(
            q: &[f64; N_REAL],
        ) -> Result<[[f64; DOF]; DOF], #err> {
            #uq
            if !q.iter().all(|x| x.is_finite()) {
                return Err(#err::NonFiniteInput);
            }
            let mut mass_pivots = [0.0_f64; DOF];
            let mut inverse = [[0.0_f64; DOF]; DOF];
            #body
            #check
            #fill
            Ok(inverse)
        }
    }
}

fn forward_dynamics_fn(cx: &Context<'_>) -> TokenStream {
    let err = {
        let kp = cx.kernel_path;
        quote!(#kp::KernelError)
    };
    let k = Kernel::ForwardDynamics;
    let (uq, uqd, utau) = (
        unused(k, cx, "q"),
        unused(k, cx, "qd"),
        unused(k, cx, "tau"),
    );
    let body = body(k, cx);
    let check = mass_pivot_check(&err);
    quote! {
        /// Forward dynamics `qdd = M(q)^-1 (tau - b(q, qd) - g(q))` (`DOF`): `b + g` by one
        /// Newton-Euler pass, then a forward substitution, the pivots and a back substitution
        /// on the fixed-size `L D L^T` of `M` (no inverse formed).
        ///
        /// `q`: real joint positions (virtual joints at 0); `qd`, `tau`: augmented joint rates
        /// and torques in chain order.
        ///
        /// # Errors
        /// `NonFiniteInput` if `q`, `qd` or `tau` has a NaN or infinity;
        /// `NotPositiveDefinite { index }` if pivot `index` of M is at or below
        /// [`RELATIVE_PIVOT_TOLERANCE`] times the largest pivot.
        pub fn forward_dynamics(
            q: &[f64; N_REAL],
            qd: &[f64; DOF],
            tau: &[f64; DOF],
        ) -> Result<[f64; DOF], #err> {
            #uq
            #uqd
            #utau
            if !(q.iter().all(|x| x.is_finite())
                && qd.iter().all(|x| x.is_finite())
                && tau.iter().all(|x| x.is_finite()))
            {
                return Err(#err::NonFiniteInput);
            }
            let mut mass_pivots = [0.0_f64; DOF];
            let mut qdd = [0.0_f64; DOF];
            #body
            #check
            Ok(qdd)
        }
    }
}

/// `dynamics_terms`: the sections of every kernel in [`FUSED`], one emitter, so the forward
/// kinematics, the joint sines and every common subexpression are computed once.
pub(super) fn fused_fn(cx: &Context<'_>) -> TokenStream {
    let (k, g) = (cx.k, &cx.k.graph);
    let all: Vec<ExprId> = FUSED.iter().flat_map(|&kn| k.outputs(kn)).collect();
    let mut e = scalar_emitter(cx.kernel_path);
    e.declare_outputs(g, &all);
    let uq = touch_unused(g, &all, &k.q, "q");
    let uqd = touch_unused(g, &all, &k.qd, "qd");
    let mut body = TokenStream::new();
    for kernel in FUSED {
        body.extend(sections::emit(
            &mut e,
            g,
            &sections::sections(kernel, k),
            true,
        ));
    }
    let fill = symmetric_fill(quote!(mass), k.dof);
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
}

/// `fill_lower(arg);` under a section comment, for a symmetric matrix of `size > 1`.
fn symmetric_fill(arg: TokenStream, size: usize) -> TokenStream {
    if size <= 1 {
        return TokenStream::new();
    }
    let mut ts = crate::expr::section_marker("Lower triangle by symmetry");
    ts.extend(quote!(fill_lower(#arg);));
    ts
}

/// Whether any node reachable from `outputs` is the input `input`.
pub(super) fn uses(graph: &Graph, outputs: &[ExprId], input: ExprId) -> bool {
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

/// `let _ = name;` for a parameter the kernel does not read (a robot whose M does not depend
/// on q1, say), so the signature stays uniform without warnings.
pub(super) fn touch_unused(
    graph: &Graph,
    outputs: &[ExprId],
    inputs: &[ExprId],
    name: &str,
) -> TokenStream {
    if inputs.iter().any(|&i| uses(graph, outputs, i)) {
        TokenStream::new()
    } else {
        let id = Ident::new(name, Span::call_site());
        quote!(let _ = #id;)
    }
}

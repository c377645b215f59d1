//! The emitter of the operational-space control steps ([`crate::sym::step`]):
//! `virtual_osc_step` (robots with virtual joints) and `plain_osc_step` (every robot), one
//! straight-line function each, phase 1 and phase 2 of the graph around the numeric task law.

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

use super::kernels::{Context, scalar_emitter, touch_unused, uses};
use super::sections::int;
use crate::expr::{ExprId, Graph, section_marker};
use crate::sym::step::{StepNodes, Steps};

/// Both step functions (the virtual one only where the robot has virtual joints).
pub(super) fn step_fns(cx: &Context<'_>, steps: &Steps) -> TokenStream {
    let mut ts = TokenStream::new();
    if let Some(v) = &steps.virtual_step {
        ts.extend(step_fn(cx, steps, v));
    }
    ts.extend(step_fn(cx, steps, &steps.plain_step));
    ts
}

/// `(node, place)` for the non-zero entries of a vector written to `name[i]`.
fn vector(name: &str, v: &[ExprId], g: &Graph) -> Vec<(ExprId, TokenStream)> {
    let id: TokenStream = name.parse().unwrap_or_default();
    v.iter()
        .enumerate()
        .filter(|(_, e)| !g.is_zero(**e))
        .map(|(i, &e)| {
            let i = int(i);
            (e, quote!(#id[#i]))
        })
        .collect()
}

/// `(node, place)` for the non-zero entries `i <= j` of an upper triangle written to
/// `name[i][j]`.
fn upper(name: &str, m: &[Vec<ExprId>], g: &Graph) -> Vec<(ExprId, TokenStream)> {
    let id: TokenStream = name.parse().unwrap_or_default();
    let mut out = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, &e) in row.iter().enumerate().skip(i) {
            if !g.is_zero(e) {
                let (i, j) = (int(i), int(j));
                out.push((e, quote!(#id[#i][#j])));
            }
        }
    }
    out
}

/// What differs between the virtual and the plain step function.
struct Variant {
    name: Ident,
    kdim: TokenStream,
    doc: &'static str,
    qd_bind: TokenStream,
    qv_bind: TokenStream,
    uqv: TokenStream,
    jqv_sub: TokenStream,
    jqv_decl: TokenStream,
    error_mut: TokenStream,
    /// The virtual step's weight and rotation-only bindings (where the graph reads them).
    law_bind: TokenStream,
}

const VIRTUAL_DOC: &str = " The core of one virtual-joint operational-space step (`VirtualOsc` of `vjoint-runtime`, full\n \
    compensation; the paper's eqs. 6-7 with the virtual state and `V_0`) in one pass: the\n \
    forward kinematics and sines once, `M = L D L^T` on its known zeros, Lambda, `Jbar^T Gamma_0`\n \
    and `qdd` from the same factors (the `osc` module of `vjoint-kernel` has the law).\n\n \
    `input.qd`: augmented rates in chain order (the virtual state's in the virtual rows);\n \
    `input.q_virtual`: the virtual displacement fed back as `J q_v` (zeros: none);\n \
    `input.virtual_weight`: multiplies each virtual joint's own diagonal entry of M;\n \
    `input.rotation_only`: zeroes the position rows of those revolute virtual joints' columns of J\n \
    (the robot's `virtual_osc_step` answers `None` for the flag on any other joint).";

const PLAIN_DOC: &str = " The core of one plain operational-space step on the real joints (`PlainOsc` of\n \
    `vjoint-runtime`, full compensation; Khatib 1987) in one pass: the real columns of J, the\n \
    real block of M, `b + g` and `Jdot qd` at `qd = [qd_r; 0]` from the kernels' nodes, `M = L D L^T` on\n \
    its known zeros, Lambda and `Jbar^T Gamma_0` from the same factors (`osc` of `vjoint-kernel`).\n\n \
    `input.qd`: real joint rates; `input.q_virtual`, `input.virtual_weight` and\n \
    `input.rotation_only` are not read; `qdd` stays zero.";

fn variant(s: &StepNodes, g: &Graph, uqv: TokenStream, law_bind: TokenStream) -> Variant {
    if s.is_virtual {
        let jqv_mut = if s.jqv.iter().any(|&x| !g.is_zero(x)) {
            quote!(mut)
        } else {
            TokenStream::new()
        };
        Variant {
            name: Ident::new("virtual_osc_step", Span::call_site()),
            kdim: quote!(DOF),
            doc: VIRTUAL_DOC,
            qd_bind: quote!(let qd = &input.qd;),
            qv_bind: quote!(let q_virtual = &input.q_virtual;),
            uqv,
            jqv_sub: quote! {
                for (e, d) in error.iter_mut().zip(jqv.iter()) {
                    *e -= d;
                }
            },
            jqv_decl: quote!(let #jqv_mut jqv = [0.0_f64; TASK_DIM];),
            error_mut: quote!(mut),
            law_bind,
        }
    } else {
        Variant {
            name: Ident::new("plain_osc_step", Span::call_site()),
            kdim: quote!(N_REAL),
            doc: PLAIN_DOC,
            qd_bind: quote! {
                let mut qd = [0.0_f64; DOF];
                for (&c, &x) in REAL_INDEX.iter().zip(input.qd.iter()) {
                    qd[c] = x;
                }
            },
            qv_bind: TokenStream::new(),
            uqv: TokenStream::new(),
            jqv_sub: TokenStream::new(),
            jqv_decl: TokenStream::new(),
            error_mut: TokenStream::new(),
            law_bind: TokenStream::new(),
        }
    }
}

/// The doc comment, one `#[doc]` per line (so the formatter writes `///` lines).
fn doc_lines(doc: &str) -> Vec<String> {
    let doc = format!(
        "{doc}\n\n # Errors\n `NonFiniteInput` if `q`, `qd`, `q_virtual` or a target entry is NaN or infinite;\n \
         `NotPositiveDefinite {{ index }}` for the first pivot of M that is NaN, not positive or at\n \
         or below `input.pivot_tolerance` times M's largest diagonal entry; `RankDeficient {{ row }}`\n \
         for the first such pivot of `J M^-1 J^T` (the task Jacobian lost rank). The tests of\n \
         the runtime's `Ldlt`, in the same order."
    );
    doc.lines()
        .map(|l| {
            if l.is_empty() || l.starts_with(' ') {
                l.to_owned()
            } else {
                format!(" {l}")
            }
        })
        .collect()
}

/// The input check, the runtime's pivot tests and the numeric task law between the phases.
fn checks(kp: &TokenStream, err: &TokenStream) -> (TokenStream, TokenStream, TokenStream) {
    let finite = quote! {
        // Zero when every input is finite, NaN otherwise: one branch-free pass over the inputs.
        let residue = #kp::finite_residue;
        let residue = residue(&input.q)
            + residue(&input.qd)
            + residue(&input.q_virtual)
            + residue(&input.position)
            + residue(input.rotation.as_flattened())
            + residue(&input.velocity)
            + residue(&input.acceleration)
            + residue(&input.force);
        if residue != 0.0 {
            return Err(#err::NonFiniteInput);
        }
    };
    let pivots = quote! {
        // The runtime's pivot tests, in its order.
        let mass_scale = out.mass_diagonal.iter().fold(0.0_f64, |a, &b| a.max(b));
        let threshold = input.pivot_tolerance * mass_scale;
        for (index, &d) in mass_pivots.iter().enumerate() {
            if d.is_nan() || d <= threshold || d <= 0.0 {
                return Err(#err::NotPositiveDefinite { index });
            }
        }
        let task_scale = task_diagonal.iter().fold(0.0_f64, |a, &b| a.max(b));
        let threshold = input.pivot_tolerance * task_scale;
        for (row, &d) in task_pivots.iter().enumerate() {
            if d.is_nan() || d <= threshold || d <= 0.0 {
                return Err(#err::RankDeficient { row });
            }
        }
    };
    let law = quote! {
        let mut f_star = [0.0_f64; TASK_DIM];
        for i in 0..TASK_DIM {
            f_star[i] = if input.motion[i] {
                input.acceleration[i]
                    + input.kv[i] * (input.velocity[i] - xd[i])
                    + input.kp[i] * error[i]
            } else {
                -input.kv[i] * xd[i]
            };
        }
    };
    (finite, pivots, law)
}

/// The emitted sections: phase 1 (pose, rates, factors), phase 2 (Lambda, Gamma, `qdd`).
fn sections(g: &Graph, s: &StepNodes, task_dim: usize, kp: &TokenStream) -> [TokenStream; 6] {
    let mut e = scalar_emitter(kp);
    e.declare_outputs(g, &s.outputs());
    let mut p1 = Vec::new();
    for (i, row) in s.pose.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            if !g.is_zero(x) {
                let (i, j) = (int(i), int(j));
                p1.push((x, quote!(pose[#i][#j])));
            }
        }
    }
    p1.extend(vector("xd", &s.xd, g));
    p1.extend(vector("jqv", &s.jqv, g));
    let body1 = e.emit_section(
        g,
        "Phase 1: forward kinematics and the pose; xd = J qd and J q_v",
        &p1,
    );
    let body1b = e.emit_section(
        g,
        "M = L D L^T on M's known zeros (the virtual joints' entries are constants): its \
         diagonal and pivots;\nJ M^-1 J^T = Y^T D^-1 Y, Y = L^-1 J^T: its diagonal and pivots",
        &[
            vector("out.mass_diagonal", &s.mass_diagonal, g),
            vector("mass_pivots", &s.mass_pivots, g),
            vector("task_diagonal", &s.task_diagonal, g),
            vector("task_pivots", &s.task_pivots, g),
        ]
        .concat(),
    );
    let body2 = e.emit_section(
        g,
        "Phase 2: Lambda = L_A^-T D_A^-1 L_A^-1, upper triangle",
        &upper("out.lambda", &s.lambda, g),
    );
    let body2b = e.emit_section(
        g,
        "Gamma = J^T (Lambda (f* - Jdot qd - J M^-1 Gamma_0) + F_force) + Gamma_0 + b + g \
         (a square J of full rank: J^T Lambda J M^-1 = I, Gamma_0's terms cancel)",
        &vector("out.gamma", &s.gamma, g),
    );
    let body2c = if s.is_virtual {
        e.emit_section(
            g,
            "qdd = M^-1 (Gamma - b - g) = L^-T (D^-1 Y f_net + D^-1 L^-1 Gamma_0), virtual rows",
            &vector("out.qdd", &s.qdd, g),
        )
    } else {
        TokenStream::new()
    };
    let fill = if task_dim > 1 {
        let mut ts = section_marker("Lower triangle of Lambda by symmetry");
        ts.extend(quote!(fill_lower(&mut out.lambda);));
        ts
    } else {
        TokenStream::new()
    };
    [body1, body1b, body2, fill, body2b, body2c]
}

/// `virtual_weight` and `keep_position` (from `input.rotation_only`), each bound where the
/// step's graph reads it.
fn law_bindings(g: &Graph, all: &[ExprId], steps: &Steps) -> TokenStream {
    let reads = |inputs: &[ExprId]| inputs.iter().any(|&i| uses(g, all, i));
    let mut ts = TokenStream::new();
    if reads(&steps.virtual_weight) {
        ts.extend(quote!(let virtual_weight = &input.virtual_weight;));
    }
    if reads(&steps.keep_position) {
        ts.extend(quote! {
            let keep_position = input.rotation_only.map(|r| if r { 0.0_f64 } else { 1.0 });
        });
    }
    ts
}

fn step_fn(cx: &Context<'_>, steps: &Steps, s: &StepNodes) -> TokenStream {
    let (k, g) = (cx.k, &cx.k.graph);
    let kp = cx.kernel_path;
    let err = quote!(#kp::KernelError);
    let all = s.outputs();
    let [body1, body1b, body2, fill, body2b, body2c] = sections(g, s, k.task_dim, kp);
    let used = |inputs: &[ExprId], name: &str| touch_unused(g, &all, inputs, name);
    let (uq, uqd, ug0) = (
        used(&k.q, "q"),
        used(&k.qd, "qd"),
        used(&steps.gamma0, "gamma0"),
    );
    let (uforce, ufs) = (used(&steps.force, "force"), used(&steps.f_star, "f_star"));
    let Variant {
        name,
        kdim,
        doc,
        qd_bind,
        qv_bind,
        uqv,
        jqv_sub,
        jqv_decl,
        error_mut,
        law_bind,
    } = variant(
        s,
        g,
        used(&steps.q_virtual, "q_virtual"),
        law_bindings(g, &all, steps),
    );
    let doc_lines = doc_lines(doc);
    let (finite, pivot_tests, task_law) = checks(kp, &err);
    quote! {
        #(#[doc = #doc_lines])*
        #[allow(clippy::needless_range_loop)]
        pub fn #name(
            input: &#kp::OscStepInput<N_REAL, #kdim, TASK_DIM>,
        ) -> Result<#kp::OscStepOutput<#kdim, TASK_DIM>, #err> {
            #finite
            let q = &input.q;
            #qd_bind
            #qv_bind
            #law_bind
            let gamma0 = &input.gamma0;
            let force = &input.force;
            #uq
            #uqd
            #uqv
            #ug0
            #uforce
            let mut out = #kp::OscStepOutput {
                gamma: [0.0_f64; #kdim],
                qdd: [0.0_f64; #kdim],
                error: [0.0_f64; TASK_DIM],
                lambda: [[0.0_f64; TASK_DIM]; TASK_DIM],
                mass_diagonal: [0.0_f64; #kdim],
            };
            let mut pose = [[0.0_f64; 4]; 4];
            pose[3][3] = 1.0;
            let mut xd = [0.0_f64; TASK_DIM];
            #jqv_decl
            let mut mass_pivots = [0.0_f64; #kdim];
            let mut task_diagonal = [0.0_f64; TASK_DIM];
            let mut task_pivots = [0.0_f64; TASK_DIM];
            #body1
            #body1b
            #pivot_tests
            // The task error and the task force f*, row by row (motion or force row).
            let #error_mut error = #kp::rotation::pose_error(
                &pose,
                &input.position,
                &input.rotation,
                &TASK_ROWS,
            );
            #jqv_sub
            #task_law
            #ufs
            out.error = error;
            #body2
            #fill
            #body2b
            #body2c
            Ok(out)
        }
    }
}

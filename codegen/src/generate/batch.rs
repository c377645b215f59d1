//! The batch kernels: `<kernel>_lanes` over `LANES` = 4 states at once (structure of arrays,
//! `vjoint_kernel::lanes::Lanes` per quantity) and `<kernel>_batch` over a slice of states.
//! Emitted only when asked for ([`GenerateOptions::batch`](crate::GenerateOptions::batch),
//! `Builder::batch`): they are the largest functions of a module to compile.
//!
//! A lane kernel is the one-state kernel's body emitted again from the same graph, the same
//! sections in the same order, with the arithmetic on `Lanes` (each operator a loop of the
//! same `f64` operation over the lanes) and `vjoint_kernel::lanes::sincos` (the one-state
//! kernels' `vjoint_kernel::sincos_all` lane by lane, bit for bit, vectorised): every lane does
//! the one-state kernel's operations in its order, so the results are equal to the last bit.
//! Each lane keeps its own fault: the input check, the pivot tests of M and of `J M^-1 J^T`
//! are the one-state kernel's, lane by lane, in a status array (`Ok(())` or the error the
//! one-state kernel returns for that state).
//!
//! Both are plain functions, neither generic nor `#[inline]`: they are compiled once, in the
//! crate that includes the module, however many crates call them. (A lane kernel generic over
//! its lane count was compiled again in every caller, for every lane count it was used with.)

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

use super::kernels::{Context, touch_unused};
use super::sections;
use crate::expr::{EmitOptions, Emitter};
use crate::sym::Kernel;

/// The kernels with a batch form, in emission order.
pub(super) const BATCHED: [Kernel; 6] = [
    Kernel::MassMatrix,
    Kernel::Gravity,
    Kernel::InverseDynamics,
    Kernel::MassMatrixInverse,
    Kernel::ForwardDynamics,
    Kernel::OperationalSpaceInertia,
];

/// What the lane and batch functions of one kernel read and write.
struct Shape {
    /// Input vectors by name and length (`N_REAL` or `DOF`).
    inputs: &'static [(&'static str, &'static str)],
    /// The output variable and its `f64` type (`[[f64; DOF]; DOF]`).
    output: (&'static str, TokenStream),
    /// Whether the output is a symmetric matrix filled from its upper triangle.
    symmetric: bool,
    /// The pivot tests: none, M's, or M's and `J M^-1 J^T`'s.
    pivots: Pivots,
    /// The one-line summary of the one-state kernel.
    what: &'static str,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Pivots {
    None,
    Mass,
    MassAndTask,
}

const Q: (&str, &str) = ("q", "N_REAL");
const QD: (&str, &str) = ("qd", "DOF");
const QDD: (&str, &str) = ("qdd", "DOF");
const TAU: (&str, &str) = ("tau", "DOF");

fn shape(kernel: Kernel) -> Shape {
    let vector = quote!([f64; DOF]);
    let square = quote!([[f64; DOF]; DOF]);
    match kernel {
        Kernel::MassMatrix => Shape {
            inputs: &[Q],
            output: ("mass", square),
            symmetric: true,
            pivots: Pivots::None,
            what: "The mass matrix",
        },
        Kernel::Gravity => Shape {
            inputs: &[Q],
            output: ("tau", vector),
            symmetric: false,
            pivots: Pivots::None,
            what: "The gravity torques",
        },
        Kernel::InverseDynamics => Shape {
            inputs: &[Q, QD, QDD],
            output: ("tau", vector),
            symmetric: false,
            pivots: Pivots::None,
            what: "The inverse dynamics",
        },
        Kernel::MassMatrixInverse => Shape {
            inputs: &[Q],
            output: ("inverse", square),
            symmetric: true,
            pivots: Pivots::Mass,
            what: "`M^-1`",
        },
        Kernel::ForwardDynamics => Shape {
            inputs: &[Q, QD, TAU],
            output: ("qdd", vector),
            symmetric: false,
            pivots: Pivots::Mass,
            what: "The forward dynamics",
        },
        _ => Shape {
            inputs: &[Q],
            output: ("lambda", quote!([[f64; TASK_DIM]; TASK_DIM])),
            symmetric: true,
            pivots: Pivots::MassAndTask,
            what: "Lambda",
        },
    }
}

/// The `f64` type written as lanes: `[[f64; DOF]; DOF]` -> `[[Lanes; DOF]; DOF]`.
fn laned(ty: &TokenStream, lanes: &TokenStream) -> TokenStream {
    let text = ty.to_string().replace("f64", &lanes.to_string());
    text.parse().unwrap_or_default()
}

/// `text` as doc lines of at most 96 characters (each with the leading space of `/// `).
fn wrap(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > 96 {
            lines.push(std::mem::take(&mut line));
        }
        line.push(' ');
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Every batch kernel of the robot.
pub(super) fn batch_fns(cx: &Context<'_>) -> TokenStream {
    let kp = cx.kernel_path;
    let mut ts = quote!(use #kp::lanes::{self, LANES, Lanes};);
    for kernel in BATCHED {
        ts.extend(lanes_fn(kernel, cx));
        ts.extend(batch_fn(kernel, cx));
    }
    ts
}

/// The per-lane status: the input check, then the one-state kernel's pivot tests on lane `l`.
fn status(s: &Shape, err: &TokenStream) -> TokenStream {
    let finite = s.inputs.iter().map(|(name, _)| {
        let id = Ident::new(name, Span::call_site());
        quote!(lane_is_finite(#id, l))
    });
    let mass = quote! {
        let pivots = lane(&mass_pivots, l);
        let mass_scale = pivots.iter().fold(0.0_f64, |a, &b| a.max(b));
        if let Some(index) = pivots
            .iter()
            .position(|&d| d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * mass_scale)
        {
            *st = Err(#err::NotPositiveDefinite { index });
            continue;
        }
    };
    let task = quote! {
        let diagonal = lane(&task_diagonal, l);
        let task_scale = diagonal.iter().fold(0.0_f64, |a, &b| a.max(b));
        if let Some(row) = lane(&task_pivots, l)
            .iter()
            .position(|&d| d.is_nan() || d <= RELATIVE_PIVOT_TOLERANCE * task_scale)
        {
            *st = Err(#err::RankDeficient { row });
        }
    };
    let (mass, task) = match s.pivots {
        Pivots::None => (TokenStream::new(), TokenStream::new()),
        Pivots::Mass => (mass, TokenStream::new()),
        Pivots::MassAndTask => (mass, task),
    };
    quote! {
        let mut status = [Ok(()); LANES];
        for (l, st) in status.iter_mut().enumerate() {
            if !(#(#finite)&&*) {
                *st = Err(#err::NonFiniteInput);
                continue;
            }
            #mass
            #task
        }
    }
}

fn lanes_fn(kernel: Kernel, cx: &Context<'_>) -> TokenStream {
    let (k, kp) = (cx.k, cx.kernel_path);
    let s = shape(kernel);
    let lanes_ty = quote!(Lanes);
    let err = quote!(#kp::KernelError);
    let opts = EmitOptions {
        sin: quote!(lanes::sin),
        cos: quote!(lanes::cos),
        sqrt: quote!(lanes::sqrt),
        sincos: Some(quote!(lanes::sincos)),
        ..EmitOptions::default()
    };
    let mut e = Emitter::with_options(opts);
    let outputs = k.outputs(kernel);
    e.declare_outputs(&k.graph, &outputs);
    let splat = quote!(Lanes::splat);
    let body = sections::emit_lanes(&mut e, &k.graph, &sections::sections(kernel, k), &splat);
    let args = s.inputs.iter().map(|(name, len)| {
        let id = Ident::new(name, Span::call_site());
        let len = Ident::new(len, Span::call_site());
        quote!(#id: &[#lanes_ty; #len])
    });
    let unused = s.inputs.iter().map(|(name, _)| {
        let nodes = match *name {
            "q" => &k.q,
            "qd" => &k.qd,
            "qdd" => &k.qdd,
            _ => &k.tau,
        };
        touch_unused(&k.graph, &outputs, nodes, name)
    });
    let (out, out_ty) = (Ident::new(s.output.0, Span::call_site()), &s.output.1);
    let lane_out = laned(out_ty, &lanes_ty);
    let zero_out = laned(out_ty, &quote!(Lanes::ZERO));
    let fill = if s.symmetric {
        quote!(lanes::fill_lower(&mut #out);)
    } else {
        TokenStream::new()
    };
    let decls = match s.pivots {
        Pivots::None => TokenStream::new(),
        Pivots::Mass => quote!(let mut mass_pivots = [Lanes::ZERO; DOF];),
        Pivots::MassAndTask => quote! {
            let mut mass_pivots = [Lanes::ZERO; DOF];
            let mut task_diagonal = [Lanes::ZERO; TASK_DIM];
            let mut task_pivots = [Lanes::ZERO; TASK_DIM];
        },
    };
    let name = Ident::new(&format!("{}_lanes", kernel.name()), Span::call_site());
    let one = Ident::new(kernel.name(), Span::call_site());
    let what = s.what;
    let (ret_ty, ret, status_doc) = if s.pivots == Pivots::None {
        (lane_out.clone(), quote!(#out), String::new())
    } else {
        let status = status(&s, &err);
        (
            quote!((#lane_out, [Result<(), #err>; LANES])),
            quote! {
                use lanes::{lane, lane_is_finite};
                #status
                (#out, status)
            },
            format!(
                "The status of lane `l` is `Ok(())` or the error [`{one}`] returns for state \
                 `l` (the input check, then its pivot tests on that lane's pivots); a failed \
                 lane's outputs are not meaningful, the other lanes' are unaffected."
            ),
        )
    };
    let doc = format!(
        "{what} of `LANES` states at once, lane `l` holding state `l` (structure of arrays): \
         [`{one}`]'s operations in its order on each lane, so each lane equals [`{one}`] of that \
         state bit for bit."
    );
    let mut doc = wrap(&doc);
    if !status_doc.is_empty() {
        doc.push(String::new());
        doc.extend(wrap(&status_doc));
    }
    quote! {
        #(#[doc = #doc])*
        #[allow(clippy::needless_range_loop)]
        pub fn #name(#(#args),*) -> #ret_ty {
            #(#unused)*
            let mut #out = #zero_out;
            #decls
            #body
            #fill
            #ret
        }
    }
}

fn batch_fn(kernel: Kernel, cx: &Context<'_>) -> TokenStream {
    let kp = cx.kernel_path;
    let s = shape(kernel);
    let err = quote!(#kp::KernelError);
    let out_ty = &s.output.1;
    let one = Ident::new(kernel.name(), Span::call_site());
    let lanes_name = Ident::new(&format!("{}_lanes", kernel.name()), Span::call_site());
    let name = Ident::new(&format!("{}_batch", kernel.name()), Span::call_site());
    let ids: Vec<Ident> = s
        .inputs
        .iter()
        .map(|(n, _)| Ident::new(n, Span::call_site()))
        .collect();
    let args = s.inputs.iter().zip(&ids).map(|((_, len), id)| {
        let len = Ident::new(len, Span::call_site());
        quote!(#id: &[[f64; #len]])
    });
    let elem = if s.pivots == Pivots::None {
        out_ty.clone()
    } else {
        quote!(Result<#out_ty, #err>)
    };
    // The lanes written out state after state (`lanes::scatter`), through a flat view of the
    // output (`[[f64; C]; R]` twice flattened, `[f64; K]` once).
    let matrix = s.output.1.to_string().contains("[[");
    let flat = |x: TokenStream| {
        if matrix {
            quote!(#x.as_flattened_mut().as_flattened_mut())
        } else {
            quote!(#x.as_flattened_mut())
        }
    };
    let value_flat = if matrix {
        quote!(value.as_flattened())
    } else {
        quote!(&value)
    };
    let gathers = ids
        .iter()
        .map(|id| quote!(let #id = lanes::gather(&#id[s..s + LANES]);));
    let (value_pat, scatter) = if s.pivots == Pivots::None {
        let dest = flat(quote!(out[s..s + LANES]));
        (
            quote!(value),
            quote! { lanes::scatter(#value_flat, #dest); },
        )
    } else {
        let dest = flat(quote!(states));
        (
            quote!((value, status)),
            quote! {
                let mut states = [<#out_ty as Default>::default(); LANES];
                lanes::scatter(#value_flat, #dest);
                for ((o, st), v) in out[s..s + LANES].iter_mut().zip(status).zip(states) {
                    *o = st.map(|()| v);
                }
            },
        )
    };
    let tail_args = ids.iter().map(|id| quote!(&#id[i]));
    let len = ids.iter().map(|id| quote!(.min(#id.len())));
    // The kernel crate's path as the doc names it (`vjoint_kernel` by default).
    let path = kp.to_string().replace(' ', "");
    let path = path.trim_start_matches("::");
    let doc = wrap(&format!(
        "[`{one}`] of every state of a slice, `{path}::lanes::LANES` at a time by \
         [`{lanes_name}`] (the remainder by [`{one}`]): `out[i]` equals [`{one}`] of state `i` \
         bit for bit. Returns the number of states written, the shortest of the slices' \
         lengths (`out` included); allocation-free."
    ));
    // Not `#[inline]`: compiled once, in the crate that includes the module.
    quote! {
        #(#[doc = #doc])*
        pub fn #name(#(#args,)* out: &mut [#elem]) -> usize {
            let n = out.len() #(#len)*;
            let mut s = 0;
            while s + LANES <= n {
                #(#gathers)*
                let #value_pat = #lanes_name(#(&#ids),*);
                #scatter
                s += LANES;
            }
            for (i, o) in out.iter_mut().enumerate().take(n).skip(s) {
                *o = #one(#(#tail_args),*);
            }
            n
        }
    }
}

//! What each kernel's body assigns, section by section: the one list both the kernel's own
//! function and the fused `dynamics_terms` emit from.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::expr::{Emitter, ExprId, Graph};
use crate::sym::{Kernel, Kernels};

/// The kernels `dynamics_terms` computes in one pass (everything but Lambda), in its order.
pub(super) const FUSED: [Kernel; 6] = [
    Kernel::Pose,
    Kernel::Jacobian,
    Kernel::MassMatrix,
    Kernel::Gravity,
    Kernel::Bias,
    Kernel::JdotQdot,
];

/// The values one section assigns.
pub(super) enum Values<'k> {
    /// Every non-zero entry of a matrix.
    Full(&'k [Vec<ExprId>]),
    /// The non-zero entries `i <= j` of a symmetric matrix (the rest by `fill_lower`).
    Upper(&'k [Vec<ExprId>]),
    /// The non-zero entries of a vector.
    Vector(&'k [ExprId]),
    /// The non-zero entries `i <= j` of column `j` of a symmetric matrix.
    UpperColumn(&'k [Vec<ExprId>], usize),
    /// Entry `i` of a vector (if non-zero).
    Entry(&'k [ExprId], usize),
}

/// One block of a kernel body.
pub(super) struct Section<'k> {
    /// The `// title` comment that opens it; `None` continues the previous section.
    pub title: Option<String>,
    /// What it assigns.
    pub values: Values<'k>,
    /// The output variable in the kernel's own function (`tau`).
    pub local: &'static str,
    /// The output argument in `dynamics_terms` (`gravity`).
    pub fused: &'static str,
}

/// The sections of `kernel`, in emission order.
pub(super) fn sections(kernel: Kernel, k: &Kernels) -> Vec<Section<'_>> {
    let one = |title: &str, values, local, fused| {
        vec![Section {
            title: Some(title.to_owned()),
            values,
            local,
            fused,
        }]
    };
    match kernel {
        Kernel::Pose => one(
            "Forward kinematics to the control point",
            Values::Full(&k.pose),
            "pose",
            "pose",
        ),
        Kernel::Jacobian => one(
            "Columns: revolute [a x (p - o); a], prismatic [a; 0]",
            Values::Full(&k.jacobian),
            "jacobian",
            "jacobian",
        ),
        // Column by column from the tip, as the composites grow from the tip.
        Kernel::MassMatrix => {
            let first = (0..k.dof)
                .rev()
                .find(|&j| (0..=j).any(|i| !k.graph.is_zero(k.mass[i][j])));
            (0..k.dof)
            .rev()
            .map(|j| {
                let head = if Some(j) == first {
                    "Composite-rigid-body algorithm, upper triangle, tip to base\n"
                } else {
                    ""
                };
                Section {
                    title: Some(format!(
                        "{head}Column {j} ({}): the composite it moves, its force carried inward",
                        k.joint_names[j]
                    )),
                    values: Values::UpperColumn(&k.mass, j),
                    local: "mass",
                    fused: "mass",
                }
            })
            .collect()
        }
        Kernel::Gravity => newton_euler_sections(
            k,
            &k.gravity,
            "Newton-Euler, base accelerated against gravity",
            "gravity",
        ),
        Kernel::Bias => {
            newton_euler_sections(k, &k.bias, "Newton-Euler without gravity, qdd = 0", "bias")
        }
        Kernel::JdotQdot => one(
            "Velocities and accelerations out to the control point",
            Values::Vector(&k.jdot_qdot),
            "acc",
            "acc",
        ),
        Kernel::OperationalSpaceInertia => {
            let s = |title: Option<&str>, values, name| Section {
                title: title.map(str::to_owned),
                values,
                local: name,
                fused: name,
            };
            vec![
                s(
                    Some("M = L D L^T: the pivots of the mass matrix"),
                    Values::Vector(&k.mass_pivots),
                    "mass_pivots",
                ),
                s(
                    Some("J M^-1 J^T = Y^T D^-1 Y, Y = L^-1 J^T; its pivots"),
                    Values::Vector(&k.task_diagonal),
                    "task_diagonal",
                ),
                s(None, Values::Vector(&k.task_pivots), "task_pivots"),
                s(
                    Some("Lambda = L_A^-T D_A^-1 L_A^-1, upper triangle"),
                    Values::Upper(&k.lambda),
                    "lambda",
                ),
            ]
        }
        Kernel::InverseDynamics => newton_euler_sections(
            k,
            &k.inverse_dynamics,
            "Newton-Euler with qdd, base accelerated against gravity",
            "tau",
        ),
        Kernel::MassMatrixInverse => vec![
            mass_pivots(&k.mass_inverse_pivots),
            Section {
                title: Some("M^-1 = L^-T D^-1 L^-1, upper triangle".to_owned()),
                values: Values::Upper(&k.mass_inverse),
                local: "inverse",
                fused: "inverse",
            },
        ],
        Kernel::ForwardDynamics => vec![
            mass_pivots(&k.forward_dynamics_pivots),
            Section {
                title: Some("qdd = L^-T D^-1 L^-1 (tau - b - g), b + g by Newton-Euler".to_owned()),
                values: Values::Vector(&k.forward_dynamics),
                local: "qdd",
                fused: "qdd",
            },
        ],
    }
}

/// The pivots of `M = L D L^T` (the section that opens the `M^-1` and forward-dynamics
/// kernels).
fn mass_pivots(pivots: &[ExprId]) -> Section<'_> {
    Section {
        title: Some("M = L D L^T: the pivots of the mass matrix".to_owned()),
        values: Values::Vector(pivots),
        local: "mass_pivots",
        fused: "mass_pivots",
    }
}

/// The torques of a Newton-Euler pass, joint by joint from the tip (the first one also
/// computes the outward pass it needs).
fn newton_euler_sections<'k>(
    k: &'k Kernels,
    tau: &'k [ExprId],
    title: &str,
    fused: &'static str,
) -> Vec<Section<'k>> {
    let first = (0..tau.len()).rev().find(|&j| !k.graph.is_zero(tau[j]));
    (0..tau.len())
        .rev()
        .map(|j| {
            let name = &k.joint_names[j];
            let title = if Some(j) == first {
                format!(
                    "{title}:\nvelocities, accelerations and link forces outward, then the \
                     torques inward.\nTorque of {name}"
                )
            } else {
                format!("Torque of {name}: the force of the links beyond it, carried inward")
            };
            Section {
                title: Some(title),
                values: Values::Entry(tau, j),
                local: "tau",
                fused,
            }
        })
        .collect()
}

/// Emit `sections` with `e`, writing to their local names, or to their `dynamics_terms`
/// arguments if `fused`.
pub(super) fn emit(
    e: &mut Emitter,
    g: &Graph,
    sections: &[Section<'_>],
    fused: bool,
) -> TokenStream {
    emit_with(e, g, sections, fused, None)
}

/// [`emit`] for the batch kernels: values are `Lanes`, so an output that is a constant is
/// written `place = splat(c)` (the emitter writes a constant inline, as an `f64`).
pub(super) fn emit_lanes(
    e: &mut Emitter,
    g: &Graph,
    sections: &[Section<'_>],
    splat: &TokenStream,
) -> TokenStream {
    emit_with(e, g, sections, false, Some(splat))
}

fn emit_with(
    e: &mut Emitter,
    g: &Graph,
    sections: &[Section<'_>],
    fused: bool,
    splat: Option<&TokenStream>,
) -> TokenStream {
    let mut body = TokenStream::new();
    for s in sections {
        let name = if fused { s.fused } else { s.local };
        let mut targets = section_targets(s, name, g);
        let mut constants = TokenStream::new();
        if let Some(splat) = splat {
            targets.retain(|(n, place)| match g.as_const(*n) {
                Some(c) => {
                    let c = match g.constant_name(c) {
                        Some((id, negated)) => {
                            let id = Ident::new(id, Span::call_site());
                            if negated { quote!(-#id) } else { quote!(#id) }
                        }
                        None => crate::expr::float_literal(c),
                    };
                    constants.extend(quote!(#place = #splat(#c);));
                    false
                }
                None => true,
            });
        }
        if targets.is_empty() && constants.is_empty() {
            continue;
        }
        body.extend(match &s.title {
            Some(title) if targets.is_empty() => crate::expr::section_marker(title),
            Some(title) => e.emit_section(g, title, &targets),
            None => e.emit_assignments(g, &targets),
        });
        body.extend(constants);
    }
    body
}

/// The `(node, place)` pairs one section assigns.
fn section_targets(s: &Section<'_>, name: &str, g: &Graph) -> Vec<(ExprId, TokenStream)> {
    match s.values {
        Values::Full(m) => matrix_targets(name, m, false, g),
        Values::Upper(m) => matrix_targets(name, m, true, g),
        Values::Vector(v) => vector_targets(name, v, g),
        Values::UpperColumn(m, j) => matrix_targets(name, m, true, g)
            .into_iter()
            .zip(
                (0..m.len())
                    .flat_map(|i| (0..m.len()).map(move |jj| (i, jj)))
                    .filter(|&(i, jj)| i <= jj && !g.is_zero(m[i][jj])),
            )
            .filter(|(_, (_, jj))| *jj == j)
            .map(|(t, _)| t)
            .collect(),
        Values::Entry(v, i) => vector_targets(name, v, g)
            .into_iter()
            .zip((0..v.len()).filter(|&ii| !g.is_zero(v[ii])))
            .filter(|(_, ii)| *ii == i)
            .map(|(t, _)| t)
            .collect(),
    }
}

/// An unsuffixed integer literal (`3`, not `3usize`).
pub(super) fn int(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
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

/// Assignments of the non-zero entries of a vector.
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

//! The module around the kernels: the robot's constants, its `RobotInfo` and the unit type
//! that implements `vjoint_kernel::Robot`.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use vjoint_model::{ChainJoint, JointKind, Model};

use super::sections::int;
use super::{fingerprint, upper_camel};
use crate::expr::{DerivedKind, NamedConstant, float_literal as lit};
use crate::sym::Kernels;

/// The constants: name, fingerprint, dimensions, joint roles, task rows, gravity, virtual
/// gains by chain index, limits, the pivot tolerance (`kp`: path of `vjoint-kernel`).
pub(super) fn constants(model: &Model, k: &Kernels, kp: &TokenStream) -> TokenStream {
    let (dof_lit, m_lit) = (int(k.dof), int(k.task_dim));
    let (n_lit, nv_lit) = (int(k.n_real), int(model.n_virtual()));
    let robot_name = &model.name;
    let fingerprint = Literal::u64_unsuffixed(fingerprint(model));
    let names: Vec<&str> = model.chain.iter().map(|&j| model.joint_name(j)).collect();
    let is_virtual: Vec<bool> = model
        .chain
        .iter()
        .map(|j| matches!(j, ChainJoint::Virtual(_)))
        .collect();
    let real_index_lit: Vec<Literal> = model.real_chain_indices().iter().map(|&i| int(i)).collect();
    let task_rows: Vec<TokenStream> = model.task_rows.iter().map(|&r| twist_row(kp, r)).collect();
    let gravity_vec: Vec<TokenStream> = model.gravity.iter().map(|&x| lit(x)).collect();
    // Per-chain stiffness/damping (0 on real joints), handy for the null-space potential.
    let virtual_index = model.virtual_chain_indices();
    let mut stiff_chain = vec![lit(0.0); k.dof];
    let mut damp_chain = vec![lit(0.0); k.dof];
    for (i, v) in model.virtual_joints.iter().enumerate() {
        stiff_chain[virtual_index[i]] = lit(v.stiffness);
        damp_chain[virtual_index[i]] = lit(v.damping);
    }
    let per_joint = |f: &dyn Fn(&vjoint_model::Joint) -> f64| -> Vec<TokenStream> {
        model.joints.iter().map(|j| lit(f(j))).collect()
    };
    let vel_limit = per_joint(&|j| j.limits.velocity.unwrap_or(f64::INFINITY));
    let effort_limit = per_joint(&|j| j.limits.effort.unwrap_or(f64::INFINITY));
    let pos_lo = per_joint(&|j| j.limits.position.map_or(f64::NEG_INFINITY, |p| p[0]));
    let pos_hi = per_joint(&|j| j.limits.position.map_or(f64::INFINITY, |p| p[1]));
    quote! {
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
    }
}

/// The folded inertial constants the kernels name, one `pub const` each, documented by the
/// spec quantities it folds (parameters: `m{i}` mass, `rc{i}x` centre of mass, `Ixx{i}` ...
/// inertia about the centre of mass, all in joint `i`'s frame; `Ir{i}` rotor inertia; `gz`
/// gravity; the derived parameters, each a constant of its own, first: the regrouped
/// `XXR{i}` ..., the body-frame `XX{i}`, `MX{i}` ..., the pivots' reciprocals `INV_...`).
pub(super) fn named_constants(named: &[NamedConstant]) -> TokenStream {
    let items = named.iter().map(|n| {
        let docs: Vec<String> = match &n.derived {
            Some(d) => {
                let heading = match d.kind {
                    DerivedKind::Regrouped => " Regrouped parameter (Khalil & Kleinfinger 1987):",
                    DerivedKind::Body => {
                        " Body-frame parameter (Khalil & Kleinfinger 1987 notation):"
                    }
                    DerivedKind::Reciprocal => " Reciprocal of a constant pivot:",
                };
                let mut docs = vec![heading.to_owned()];
                docs.extend(d.description.lines().map(|l| format!(" {l}")));
                if let Some(last) = docs.last_mut() {
                    last.push('.');
                }
                if let Some(e) = &d.expression {
                    docs.push(String::new());
                    docs.push(match d.kind {
                        DerivedKind::Reciprocal => format!(" `{} = 1 / ({})`", n.name, e.render()),
                        _ => format!(" `{} = {}`", n.name, e.render()),
                    });
                }
                docs
            }
            None => {
                let regrouped = n
                    .label
                    .parameters()
                    .any(|p| named.iter().any(|o| o.derived.is_some() && o.name == p));
                let source = if regrouped {
                    "folded from the spec and the derived parameters above"
                } else {
                    "folded from the spec"
                };
                let mut docs = vec![format!(" `{}` ({source}).", n.label.render())];
                if !n.label.is_fold() {
                    docs.push(String::new());
                    docs.push(
                        " Folded in floating point, it rounded to other digits than the spec's."
                            .to_owned(),
                    );
                }
                if !n.label.has_plain_coefficients() {
                    docs.push(String::new());
                    docs.push(
                        " A coefficient other than the algorithms' own (`2`, `0.5`) is a round"
                            .to_owned(),
                    );
                    docs.push(
                        " number of the spec (a virtual joint's inertia) or a fold whose value"
                            .to_owned(),
                    );
                    docs.push(
                        " came out round (a sum of masses): numbers never fold as parameters."
                            .to_owned(),
                    );
                }
                docs
            }
        };
        let name = format_ident!("{}", n.name);
        let value = lit(n.value);
        quote! {
            #(#[doc = #docs])*
            pub const #name: f64 = #value;
        }
    });
    quote!(#(#items)*)
}

/// `::vjoint_kernel::TwistRow::Rx` for the row `Rx` (variant names from `vjoint-kernel`).
fn twist_row(kp: &TokenStream, row: vjoint_kernel::TwistRow) -> TokenStream {
    let variant = format_ident!("{row:?}");
    quote!(#kp::TwistRow::#variant)
}

/// The unit type `UpperCamelName`, its `Robot` impl over the kernels, and `INFO`
/// (`kp`: path of `vjoint-kernel` as tokens, `kp_text` as written in the options).
pub(super) fn robot_impl(model: &Model, kp: &TokenStream, kp_text: &str) -> TokenStream {
    let robot_name = &model.name;
    let type_name = format_ident!("{}", upper_camel(robot_name));
    let virtual_step = if model.n_virtual() > 0 {
        // The step covers `rotation_only` on the revolute virtual joints only.
        let uncovered: Vec<TokenStream> = model
            .chain
            .iter()
            .enumerate()
            .filter(|&(_, &j)| {
                !(matches!(j, ChainJoint::Virtual(_)) && model.joint_kind(j) == JointKind::Revolute)
            })
            .map(|(k, _)| {
                let k = int(k);
                quote!(input.rotation_only[#k])
            })
            .collect();
        let guard = if uncovered.is_empty() {
            TokenStream::new()
        } else {
            quote! {
                // Rotation-only flags on other joints: not covered, the runtime's algebra.
                if #(#uncovered)||* {
                    return None;
                }
            }
        };
        quote! {
            fn virtual_osc_step(
                &self,
                input: &#kp::OscStepInput<N_REAL, DOF, TASK_DIM>,
            ) -> Option<Result<#kp::OscStepOutput<DOF, TASK_DIM>, #kp::KernelError>> {
                #guard
                Some(virtual_osc_step(input))
            }
        }
    } else {
        TokenStream::new()
    };
    let doc = format!(
        " The generated kernels of `{robot_name}` behind the [`Robot`]({kp_text}::Robot) trait of `vjoint-kernel`."
    );
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #type_name;

        impl #kp::Robot<N_REAL, DOF, TASK_DIM> for #type_name {
            fn info(&self) -> &#kp::RobotInfo<N_REAL, DOF, TASK_DIM> {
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
            ) -> Result<[[f64; TASK_DIM]; TASK_DIM], #kp::KernelError> {
                operational_space_inertia(q)
            }
            fn inverse_dynamics(
                &self,
                q: &[f64; N_REAL],
                qd: &[f64; DOF],
                qdd: &[f64; DOF],
            ) -> [f64; DOF] {
                inverse_dynamics(q, qd, qdd)
            }
            fn mass_matrix_inverse(
                &self,
                q: &[f64; N_REAL],
            ) -> Result<[[f64; DOF]; DOF], #kp::KernelError> {
                mass_matrix_inverse(q)
            }
            fn forward_dynamics(
                &self,
                q: &[f64; N_REAL],
                qd: &[f64; DOF],
                tau: &[f64; DOF],
            ) -> Result<[f64; DOF], #kp::KernelError> {
                forward_dynamics(q, qd, tau)
            }
            fn dynamics_terms(
                &self,
                q: &[f64; N_REAL],
                qd: &[f64; DOF],
            ) -> #kp::DynamicsTerms<N_REAL, DOF, TASK_DIM> {
                let mut t = #kp::DynamicsTerms {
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
            #virtual_step
            fn plain_osc_step(
                &self,
                input: &#kp::OscStepInput<N_REAL, N_REAL, TASK_DIM>,
            ) -> Option<Result<#kp::OscStepOutput<N_REAL, TASK_DIM>, #kp::KernelError>> {
                Some(plain_osc_step(input))
            }
        }

        /// Names, roles, gains and limits of this robot's joints.
        pub const INFO: #kp::RobotInfo<N_REAL, DOF, TASK_DIM> = #kp::RobotInfo {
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

//! Writes what the Pinocchio harness (`benches/pinocchio/`) needs to rebuild one spec's arm
//! and check itself against vjoint: the model (per joint the placement, axis, link inertia and
//! rotor inertia), the benchmark configurations (the criterion bench's own seeded draws, from
//! `benches/pinocchio/draws.rs`) and vjoint's results at each: M, the task Jacobian, g, the
//! inverse and forward dynamics, `M^-1` and one plain operational-space step.
//!
//! ```sh
//! cargo run --release --example pinocchio_export -- generated/robots/puma560_plain.toml OUT.txt
//! ```
//!
//! vjoint's results come from the generated kernels when the spec is a shipped robot whose
//! kernels are in this build (same fingerprint), otherwise from the faer reference behind the
//! `Robot` trait; with generated kernels the reference is evaluated as well and the worst
//! difference printed. Specs with virtual joints are refused (Pinocchio has no virtual joints:
//! export the plain arm), and so are tasks with fewer than six rows and arms of more than eight
//! joints (the dimensions are compile-time constants here).
//!
//! The file is text, one keyword then its numbers, every number in Rust's shortest round-trip
//! form, so the C++ side reads exactly the `f64`s vjoint used.

use std::fmt::Write as _;
use std::process::ExitCode;

use vjoint_model::{Attachment, DhConvention, JointKind, JointPlacement, Model, Placement};
use vjoint_reference::kinematics::{Transform, joint_transform};
use vjoint_runtime::{ArmState, Controller, PlainOsc, PlainOscConfig, Robot, TaskTarget};
use vjoint_sim::ReferenceRobot;
use vjoint_test_support::Rng;

#[path = "../benches/pinocchio/draws.rs"]
mod draws;

/// Task gains of the OSC step (the criterion bench's `PlainOscConfig::new(&robot, 100.0, 20.0)`).
const KP: f64 = 100.0;
const KV: f64 = 20.0;

fn usage() -> ExitCode {
    eprintln!(
        "usage: pinocchio_export SPEC.toml OUT.txt [--configs K]  (K <= {})",
        draws::NCFG
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut files = Vec::new();
    let mut configs = draws::NCFG;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--configs" => match it.next().and_then(|k| k.parse::<usize>().ok()) {
                Some(k) if (1..=draws::NCFG).contains(&k) => configs = k,
                _ => return usage(),
            },
            s if s.starts_with('-') => return usage(),
            s => files.push(s.to_string()),
        }
    }
    let [spec, out] = files.as_slice() else {
        return usage();
    };
    let model = match vjoint_model::load(spec) {
        Ok(c) => c.model,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let text = match export(&model, configs) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{spec}: error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = std::fs::write(out, text) {
        eprintln!("{out}: error: cannot write: {e}");
        return ExitCode::from(2);
    }
    println!(
        "{}: {} joints, {configs} configurations written to {out}",
        model.name,
        model.n_real()
    );
    ExitCode::SUCCESS
}

/// The export of `model` with its first `configs` configurations.
fn export(model: &Model, configs: usize) -> Result<String, String> {
    if model.n_virtual() > 0 {
        return Err(format!(
            "virtual_joints: {} virtual joints; Pinocchio models the real arm only (export the spec without them)",
            model.n_virtual()
        ));
    }
    if model.task_dim() != 6 {
        return Err(format!(
            "task.rows: the OSC step is compared on all six task rows, this spec has {}",
            model.task_dim()
        ));
    }
    macro_rules! by_dof {
        ($($n:literal)*) => {
            match model.n_real() {
                $($n => results::<$n>(model, configs),)*
                n => Err(format!("joints: {n} joints; the export handles 1 to 8")),
            }
        };
    }
    let body = by_dof!(1 2 3 4 5 6 7 8)?;
    let mut s = String::new();
    header(&mut s, model);
    s.push_str(&body);
    s.push_str("end\n");
    Ok(s)
}

fn nums(s: &mut String, key: &str, v: impl IntoIterator<Item = f64>) {
    s.push_str(key);
    for x in v {
        // `{:e}`: the shortest digits that round-trip, in a form strtod reads.
        let _ = write!(s, " {x:e}");
    }
    s.push('\n');
}

fn homogeneous(s: &mut String, key: &str, t: &Transform) {
    nums(s, key, t.to_homogeneous().into_iter().flatten());
}

/// The model: per joint the Pinocchio joint placement (the joint frame, before its motion, in
/// the previous joint's frame), the motion axis in the joint frame, the body placement (link
/// frame in the joint frame: where the spec's `com` and `inertia` live), the link inertia about
/// its COM and the rotor inertia `Jm G^2` (Pinocchio's `armature`); then the control point.
fn header(s: &mut String, model: &Model) {
    s.push_str("vjoint-pinocchio-export 1\n");
    let _ = writeln!(s, "name {}", model.name);
    let _ = writeln!(s, "dof {}", model.n_real());
    nums(s, "gravity", model.gravity);
    // Modified DH and URDF-style: A_i(q) = A_i(0) * Motion(q) (the motion comes last); standard
    // DH: A_i(q) = RotZ(q) * A_i(0) (the motion comes first, about z of the previous frame).
    let split = |i: usize| -> (Transform, [f64; 3], Transform) {
        let j = &model.joints[i];
        let fixed = joint_transform(model.placement, j, 0.0);
        match (model.placement, &j.placement) {
            (Placement::Dh(DhConvention::Standard), _) => {
                (Transform::IDENTITY, [0.0, 0.0, 1.0], fixed)
            }
            (_, JointPlacement::Urdf(p)) => (fixed, p.axis, Transform::IDENTITY),
            _ => (fixed, [0.0, 0.0, 1.0], Transform::IDENTITY),
        }
    };
    let mut previous_body = Transform::IDENTITY;
    for (i, j) in model.joints.iter().enumerate() {
        let (pre, axis, body) = split(i);
        let kind = match j.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        // Joint names are free text: the harness reads one token.
        let name: String = j
            .name
            .chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect();
        let _ = writeln!(s, "joint {name} {kind}");
        nums(s, "axis", axis);
        homogeneous(s, "placement", &previous_body.compose(&pre));
        homogeneous(s, "body", &body);
        nums(s, "mass", [j.link.mass]);
        nums(s, "com", j.link.com);
        nums(s, "inertia", j.link.inertia.into_iter().flatten());
        nums(s, "armature", [j.rotor_inertia]);
        previous_body = body;
    }
    let cp = &model.control_point;
    let local = Transform {
        rotation: vjoint_model::rpy_matrix(cp.rpy),
        translation: cp.offset,
    };
    let (joint, placement) = match cp.frame {
        Attachment::Base => (0, local),
        Attachment::Joint(k) => (k + 1, split(k).2.compose(&local)),
    };
    let _ = writeln!(s, "control_point {joint}");
    homogeneous(s, "", &placement);
    let rows: Vec<String> = model
        .task_rows
        .iter()
        .map(|r| r.index().to_string())
        .collect();
    let _ = writeln!(s, "task_rows {} {}", rows.len(), rows.join(" "));
    nums(s, "gains", [KP, KV]);
}

/// The names of [`Results::fields`].
const KERNELS: [&str; 7] = [
    "mass_matrix",
    "jacobian",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "mass_matrix_inverse",
    "osc_step",
];

/// vjoint's results at one configuration, through the `Robot` trait.
struct Results {
    target: [[f64; 4]; 4],
    mass: Vec<f64>,
    jacobian: Vec<f64>,
    gravity: Vec<f64>,
    inverse_dynamics: Vec<f64>,
    forward_dynamics: Vec<f64>,
    mass_inverse: Vec<f64>,
    osc: Vec<f64>,
    faulted: bool,
}

impl Results {
    /// The kernels' names and results, in the order of [`KERNELS`].
    fn fields(&self) -> [&[f64]; 7] {
        [
            &self.mass,
            &self.jacobian,
            &self.gravity,
            &self.inverse_dynamics,
            &self.forward_dynamics,
            &self.mass_inverse,
            &self.osc,
        ]
    }
}

fn evaluate<R: Robot<N, N, 6>, const N: usize>(
    robot: &R,
    d: &draws::Draw,
    qdd: &[f64],
    tau: &[f64],
) -> Result<Results, String> {
    let arr = |v: &[f64]| -> [f64; N] { v.try_into().expect("one entry per joint") };
    let (q, qd) = (arr(&d.q), arr(&d.qd));
    let singular = |e| format!("M is not positive definite at q = {:?}: {e}", d.q);
    let target = robot.pose(&arr(&d.q_near));
    let osc = PlainOsc {
        config: PlainOscConfig::new(robot, KP, KV),
    };
    let mut ws = Controller::<N, N, 6>::workspace(&osc);
    let state = ArmState {
        q,
        qd: arr(&d.qd_real),
        wrench: [0.0; 6],
    };
    let out = osc.step(robot, &mut ws, &state, &TaskTarget::hold(&target));
    Ok(Results {
        target,
        mass: robot.mass_matrix(&q).concat(),
        jacobian: robot.jacobian(&q).concat(),
        gravity: robot.gravity(&q).to_vec(),
        inverse_dynamics: robot.inverse_dynamics(&q, &qd, &arr(qdd)).to_vec(),
        forward_dynamics: robot
            .forward_dynamics(&q, &qd, &arr(tau))
            .map_err(singular)?
            .to_vec(),
        mass_inverse: robot.mass_matrix_inverse(&q).map_err(singular)?.concat(),
        osc: out.raw.to_vec(),
        faulted: out.fault.is_some(),
    })
}

/// The configurations and vjoint's results, for an arm of `N` joints.
fn results<const N: usize>(model: &Model, configs: usize) -> Result<String, String> {
    let reference = ReferenceRobot::<N, N, 6>::new(model).map_err(|e| format!("{e:?}"))?;
    let generated = generated_kernels(model);
    let info = reference.info();
    let mut rng = Rng::new(draws::SEED_PLAIN);
    let qdd = draws::vectors(draws::SEED_QDD, configs, N, 2.0);
    let tau = draws::vectors(draws::SEED_TAU, configs, N, 20.0);
    let mut s = String::new();
    let _ = writeln!(s, "configurations {configs}");
    let (mut worst, mut faults) = ([0.0f64; 7], 0);
    for c in 0..configs {
        let d = draws::draw(&mut rng, &info.is_virtual, &info.real_index);
        let by_reference = evaluate(&reference, &d, &qdd[c], &tau[c])?;
        let r = match generated {
            Some(Generated::Puma560Plain) if N == 6 => {
                let g = evaluate_generated(&d, &qdd[c], &tau[c])?;
                for (k, (a, b)) in g.fields().iter().zip(by_reference.fields()).enumerate() {
                    worst[k] = worst[k].max(rel_err(a, b));
                }
                g
            }
            _ => by_reference,
        };
        faults += usize::from(r.faulted);
        nums(&mut s, "q", d.q.iter().copied());
        nums(&mut s, "qd", d.qd.iter().copied());
        nums(&mut s, "qdd", qdd[c].iter().copied());
        nums(&mut s, "tau", tau[c].iter().copied());
        nums(&mut s, "target", r.target.into_iter().flatten());
        nums(&mut s, "mass_matrix", r.mass);
        nums(&mut s, "jacobian", r.jacobian);
        nums(&mut s, "gravity", r.gravity);
        nums(&mut s, "inverse_dynamics", r.inverse_dynamics);
        nums(&mut s, "forward_dynamics", r.forward_dynamics);
        nums(&mut s, "mass_matrix_inverse", r.mass_inverse);
        nums(&mut s, "osc_step", r.osc);
    }
    match generated {
        Some(_) => {
            let per: Vec<String> = KERNELS
                .iter()
                .zip(worst)
                .map(|(k, w)| format!("{k} {w:.1e}"))
                .collect();
            eprintln!(
                "{}: results from the generated kernels; worst relative difference to the faer reference: {}",
                model.name,
                per.join(", ")
            );
        }
        None => eprintln!(
            "{}: results from the faer reference (no generated kernels of this spec in this build)",
            model.name
        ),
    }
    if faults > 0 {
        return Err(format!(
            "the OSC step faulted at {faults} of {configs} configurations (a singular Jacobian): the harness could not compare it"
        ));
    }
    Ok(s)
}

/// The shipped robots without virtual joints whose generated kernels this build holds.
#[derive(Clone, Copy)]
enum Generated {
    Puma560Plain,
}

/// The generated kernels of `model`, if this build has them for exactly this spec.
fn generated_kernels(model: &Model) -> Option<Generated> {
    use vjoint_generated::puma560_plain;
    let fingerprint = vjoint_codegen::generate::fingerprint(model);
    (model.name == "puma560_plain" && fingerprint == puma560_plain::SPEC_FINGERPRINT)
        .then_some(Generated::Puma560Plain)
}

fn evaluate_generated(d: &draws::Draw, qdd: &[f64], tau: &[f64]) -> Result<Results, String> {
    evaluate(&vjoint_generated::puma560_plain::Puma560Plain, d, qdd, tau)
}

/// Largest `|got - want|` relative to the largest `|want|` (floor 1), as the bench measures.
fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs() / scale)
        .fold(0.0, f64::max)
}

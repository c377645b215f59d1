//! `vjoint eval SPEC --q ... [--qd ...] [--json] [--backend reference|generated]`: evaluate the
//! model at one configuration, through the faer reference or through the generated kernels.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde::Serialize;
use vjoint_model::{ChainJoint, Model};
use vjoint_runtime::Robot;

use super::{CliError, load_model};

/// Which implementation evaluates the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The generic faer reference (any spec).
    Reference,
    /// The kernels generated at build time (the shipped robots of `vjoint-generated`).
    Generated,
}

/// Arguments of `vjoint eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The robot spec (TOML).
    pub spec: PathBuf,
    /// Real joint positions in chain order, comma-separated (rad or m); virtual joints sit at 0.
    #[arg(long, allow_hyphen_values = true, value_name = "Q1,Q2,...")]
    pub q: String,
    /// Real joint velocities, comma-separated; default zero.
    #[arg(long, allow_hyphen_values = true, value_name = "QD1,QD2,...")]
    pub qd: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Which implementation to evaluate.
    #[arg(long, value_enum, default_value_t = Backend::Reference)]
    pub backend: Backend,
}

/// One joint of the augmented chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointEntry {
    /// Name from the spec.
    pub name: String,
    /// `revolute` or `prismatic`.
    pub kind: &'static str,
    /// Whether it is a virtual joint.
    #[serde(rename = "virtual")]
    pub is_virtual: bool,
}

/// Everything `vjoint eval` prints (the JSON object).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalOutput {
    /// Robot name.
    pub robot: String,
    /// Which backend computed it.
    pub backend: &'static str,
    /// Augmented chain, chain order.
    pub joints: Vec<JointEntry>,
    /// Task rows, task order.
    pub task_rows: Vec<String>,
    /// Control-point pose, 4 x 4 row-major.
    pub pose: Vec<Vec<f64>>,
    /// Task Jacobian, m x (n+v).
    pub jacobian: Vec<Vec<f64>>,
    /// Mass matrix, (n+v) x (n+v).
    pub mass: Vec<Vec<f64>>,
    /// Gravity torques (hold the arm still), n+v.
    pub gravity: Vec<f64>,
    /// Coriolis/centrifugal torques, n+v.
    pub bias: Vec<f64>,
    /// `Jdot qd`, m.
    pub jdot_qdot: Vec<f64>,
    /// Lambda, m x m; `null` where the task Jacobian has lost rank.
    pub lambda: Option<Vec<Vec<f64>>>,
}

/// Parse a comma-separated list of `count` finite numbers.
pub fn parse_list(flag: &str, text: &str, count: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let mut values = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let part = part.trim();
        let v: f64 = part.parse().map_err(|_| {
            CliError::bad_input(format!("{flag}: value {} {part:?} is not a number", i + 1))
        })?;
        if !v.is_finite() {
            return Err(CliError::bad_input(format!(
                "{flag}: value {} is {v}: joint values must be finite",
                i + 1
            )));
        }
        values.push(v);
    }
    if values.len() != count {
        return Err(CliError::bad_input(format!(
            "{flag}: expected {count} values ({what}), got {}",
            values.len()
        )));
    }
    Ok(values)
}

fn joints(model: &Model) -> Vec<JointEntry> {
    model
        .chain
        .iter()
        .map(|&j| JointEntry {
            name: model.joint_name(j).to_string(),
            kind: model.joint_kind(j).as_str(),
            is_virtual: matches!(j, ChainJoint::Virtual(_)),
        })
        .collect()
}

fn reference_backend(model: &Model, q: &[f64], qd: &[f64]) -> EvalOutput {
    let e = vjoint_reference::evaluate(model, q, qd);
    EvalOutput {
        robot: model.name.clone(),
        backend: "reference",
        joints: joints(model),
        task_rows: e.task_rows,
        pose: e.pose,
        jacobian: e.jacobian,
        mass: e.mass,
        gravity: e.gravity,
        bias: e.bias,
        jdot_qdot: e.jdot_qdot,
        lambda: e.lambda,
    }
}

fn rows<const C: usize>(m: &[[f64; C]]) -> Vec<Vec<f64>> {
    m.iter().map(|r| r.to_vec()).collect()
}

fn through_kernels<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &Model,
    q: &[f64],
    qd: &[f64],
) -> EvalOutput {
    let mut qa = [0.0; N];
    qa.copy_from_slice(q);
    let mut qda = [0.0; D];
    for (k, &chain) in robot.info().real_index.iter().enumerate() {
        qda[chain] = qd[k];
    }
    EvalOutput {
        robot: model.name.clone(),
        backend: "generated",
        joints: joints(model),
        task_rows: robot
            .info()
            .task_rows
            .iter()
            .map(|s| s.to_string())
            .collect(),
        pose: rows(&robot.pose(&qa)),
        jacobian: rows(&robot.jacobian(&qa)),
        mass: rows(&robot.mass_matrix(&qa)),
        gravity: robot.gravity(&qa).to_vec(),
        bias: robot.bias(&qa, &qda).to_vec(),
        jdot_qdot: robot.jdot_qdot(&qa, &qda).to_vec(),
        lambda: robot.operational_space_inertia(&qa).ok().map(|l| rows(&l)),
    }
}

fn generated_backend(model: &Model, q: &[f64], qd: &[f64]) -> Result<EvalOutput, CliError> {
    use vjoint_generated as g;
    let (fingerprint, out) = match model.name.as_str() {
        "puma560" => (
            g::puma560::SPEC_FINGERPRINT,
            through_kernels(&g::puma560::Puma560, model, q, qd),
        ),
        "puma560_plain" => (
            g::puma560_plain::SPEC_FINGERPRINT,
            through_kernels(&g::puma560_plain::Puma560Plain, model, q, qd),
        ),
        "planar2" => (
            g::planar2::SPEC_FINGERPRINT,
            through_kernels(&g::planar2::Planar2, model, q, qd),
        ),
        "ur5e" => (
            g::ur5e::SPEC_FINGERPRINT,
            through_kernels(&g::ur5e::Ur5e, model, q, qd),
        ),
        "ur5e_plain" => (
            g::ur5e_plain::SPEC_FINGERPRINT,
            through_kernels(&g::ur5e_plain::Ur5ePlain, model, q, qd),
        ),
        "panda" => (
            g::panda::SPEC_FINGERPRINT,
            through_kernels(&g::panda::Panda, model, q, qd),
        ),
        "panda_plain" => (
            g::panda_plain::SPEC_FINGERPRINT,
            through_kernels(&g::panda_plain::PandaPlain, model, q, qd),
        ),
        other => {
            return Err(CliError::bad_input(format!(
                "--backend generated: no generated kernels for robot {other:?} in this build (shipped: puma560, puma560_plain, planar2, ur5e, ur5e_plain, panda, panda_plain); generate them with `vjoint generate` or use --backend reference"
            )));
        }
    };
    if fingerprint != vjoint_codegen::generate::fingerprint(model) {
        return Err(CliError::bad_input(format!(
            "--backend generated: the kernels of {:?} in this build were generated from a different spec; rebuild after changing generated/robots/{}.toml, or use --backend reference",
            model.name, model.name
        )));
    }
    Ok(out)
}

fn write_matrix(s: &mut String, title: &str, m: &[Vec<f64>]) {
    let _ = writeln!(s, "{title}:");
    for row in m {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>12.6}")).collect();
        let _ = writeln!(s, "  {}", cells.join(" "));
    }
}

fn write_vector(s: &mut String, title: &str, v: &[f64]) {
    let cells: Vec<String> = v.iter().map(|v| format!("{v:>12.6}")).collect();
    let _ = writeln!(s, "{title}:\n  {}", cells.join(" "));
}

/// The human-readable form.
pub fn text(out: &EvalOutput) -> String {
    let mut s = String::new();
    let names: Vec<String> = out
        .joints
        .iter()
        .map(|j| {
            if j.is_virtual {
                format!("{}*", j.name)
            } else {
                j.name.clone()
            }
        })
        .collect();
    let _ = writeln!(
        s,
        "{} ({} backend); chain: {} (* virtual); task rows: {}",
        out.robot,
        out.backend,
        names.join(" "),
        out.task_rows.join(" ")
    );
    write_matrix(&mut s, "pose", &out.pose);
    write_matrix(&mut s, "jacobian", &out.jacobian);
    write_matrix(&mut s, "mass", &out.mass);
    write_vector(&mut s, "gravity", &out.gravity);
    write_vector(&mut s, "bias", &out.bias);
    write_vector(&mut s, "jdot_qdot", &out.jdot_qdot);
    match &out.lambda {
        Some(l) => write_matrix(&mut s, "lambda", l),
        None => {
            let _ = writeln!(s, "lambda: none (the task Jacobian has lost rank here)");
        }
    }
    s
}

/// Run `vjoint eval`.
pub fn run(args: &EvalArgs) -> Result<(), CliError> {
    let model = load_model(&args.spec, false)?;
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    let what = format!("real joints {}", names.join(", "));
    let q = parse_list("--q", &args.q, model.n_real(), &what)?;
    let qd = match &args.qd {
        Some(t) => parse_list("--qd", t, model.n_real(), &what)?,
        None => vec![0.0; model.n_real()],
    };
    let out = match args.backend {
        Backend::Reference => reference_backend(&model, &q, &qd),
        Backend::Generated => generated_backend(&model, &q, &qd)?,
    };
    if args.json {
        let json = serde_json::to_string(&out)
            .map_err(|e| CliError::failure(format!("cannot write JSON: {e}")))?;
        println!("{json}");
    } else {
        print!("{}", text(&out));
    }
    Ok(())
}

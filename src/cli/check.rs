//! `vjoint check SPEC`: validate and summarise a robot model.

use std::fmt::Write as _;
use std::path::Path;

use vjoint_model::{Attachment, ChainJoint, DhConvention, Model};

use super::{CliError, load_model};

/// Validate the spec and print the summary.
pub fn run(spec: &Path) -> Result<(), CliError> {
    let model = load_model(spec, true)?;
    print!("{}", summary(&model, spec));
    let start = std::time::Instant::now();
    let kernels = vjoint_codegen::sym::Kernels::build(&model);
    let elapsed = start.elapsed();
    println!(
        "  generated kernels (symbolic stage {:.1} ms), operations after sharing:",
        elapsed.as_secs_f64() * 1e3
    );
    for kernel in vjoint_codegen::sym::Kernel::ALL {
        println!("    {:<26} {}", kernel.name(), kernels.op_count(kernel));
    }
    Ok(())
}

fn attachment(model: &Model, a: Attachment) -> &str {
    match a {
        Attachment::Base => "base",
        Attachment::Joint(i) => &model.joints[i].name,
    }
}

/// A human-readable summary of the model.
pub fn summary(model: &Model, spec: &Path) -> String {
    let mut s = String::new();
    let dh = match model.dh {
        DhConvention::Modified => "modified (Craig) DH",
        DhConvention::Standard => "standard DH",
    };
    let rows: Vec<&str> = model.task_rows.iter().map(|r| r.as_str()).collect();
    let _ = writeln!(s, "{} ({}): ok", model.name, spec.display());
    let _ = writeln!(
        s,
        "  {dh}, {} real + {} virtual joints = {} in the augmented chain; task rows {} ({})",
        model.n_real(),
        model.n_virtual(),
        model.dof(),
        rows.join(" "),
        model.task_dim()
    );
    let g = model.gravity;
    let _ = writeln!(s, "  gravity [{}, {}, {}] m/s^2", g[0], g[1], g[2]);
    let total: f64 = model.joints.iter().map(|j| j.link.mass).sum();
    let _ = writeln!(s, "  total link mass {total} kg");
    let _ = writeln!(s, "  augmented chain:");
    let _ = writeln!(
        s,
        "    {:>2}  {:<8} {:<9} {:<8} details",
        "#", "name", "kind", "role"
    );
    for (k, &j) in model.chain.iter().enumerate() {
        let name = model.joint_name(j);
        let kind = model.joint_kind(j).as_str();
        let details = match j {
            ChainJoint::Real(i) => {
                let jt = &model.joints[i];
                format!(
                    "a {} alpha {} d {} theta {}; link mass {} kg; rotor {} ",
                    jt.a, jt.alpha, jt.d, jt.theta, jt.link.mass, jt.rotor_inertia
                )
            }
            ChainJoint::Virtual(i) => {
                let v = &model.virtual_joints[i];
                format!(
                    "on {}, axis [{}, {}, {}]; inertia {}, stiffness {}, damping {:.4}",
                    attachment(model, v.after),
                    v.axis[0],
                    v.axis[1],
                    v.axis[2],
                    v.inertia,
                    v.stiffness,
                    v.damping
                )
            }
        };
        let role = match j {
            ChainJoint::Real(_) => "real",
            ChainJoint::Virtual(_) => "virtual",
        };
        let _ = writeln!(
            s,
            "    {k:>2}  {name:<8} {kind:<9} {role:<8} {}",
            details.trim_end()
        );
    }
    let cp = &model.control_point;
    let _ = writeln!(
        s,
        "  control point: frame {} + [{}, {}, {}]",
        attachment(model, cp.frame),
        cp.offset[0],
        cp.offset[1],
        cp.offset[2]
    );
    s
}

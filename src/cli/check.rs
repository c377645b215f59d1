//! `vjoint check SPEC`: validate and summarise a robot model.

use std::fmt::Write as _;
use std::path::Path;

use vjoint_model::{Attachment, ChainJoint, DhConvention, JointPlacement, Model, Placement};

use super::{CliError, load_model};

/// Validate the spec and print the summary (warnings to stderr).
pub fn run(spec: &Path) -> Result<(), CliError> {
    let model = load_model(spec, true)?;
    let (text, warnings) = report(&model, spec);
    print!("{text}");
    for w in warnings {
        eprintln!("{w}");
    }
    Ok(())
}

/// What `vjoint check` prints for a validated model: the report (standard output) and the
/// coverage warnings (standard error, one line each, in the diagnostics' format). The spec's
/// own validation warnings are not included (they come with the loaded model).
pub fn report(model: &Model, spec: &Path) -> (String, Vec<String>) {
    let mut out = summary(model, spec);
    let mut warnings = Vec::new();
    let start = std::time::Instant::now();
    let kernels = vjoint_codegen::sym::Kernels::build(model);
    let elapsed = start.elapsed();
    let _ = writeln!(
        out,
        "  generated kernels (symbolic stage {:.1} ms), operations after sharing:",
        elapsed.as_secs_f64() * 1e3
    );
    for kernel in vjoint_codegen::sym::Kernel::ALL {
        let _ = writeln!(
            out,
            "    {:<26} {}",
            kernel.name(),
            kernels.op_count(kernel)
        );
    }
    margins(model, spec, &mut out, &mut warnings);
    coverage(model, spec, &mut out, &mut warnings);
    (out, warnings)
}

/// The discrete-time stability margins of every controller's defaults on the arm at the
/// control period (`vjoint_experiments::margins`): per controller, how many hold and the
/// tightest (largest share of its bound); a default that breaks its bound is named with the
/// bound and why, and warned about (a scenario may override the gain).
fn margins(model: &Model, spec: &Path, out: &mut String, warnings: &mut Vec<String>) {
    use vjoint_experiments::margins::{default_margins, product, unstable_words};
    let period_ms = vjoint_experiments::gains::DT * 1e3;
    let all = match default_margins(model) {
        Ok(all) => all,
        Err(why) => {
            let _ = writeln!(out, "  stability margins: not computed ({why})");
            return;
        }
    };
    let _ = writeln!(
        out,
        "  stability margins of the controllers' defaults at the {period_ms} ms control period (product against its bound):"
    );
    for (name, margins) in &all {
        let broken: Vec<_> = margins.iter().filter(|m| !m.holds()).collect();
        if broken.is_empty() {
            let tightest = margins
                .iter()
                .max_by(|a, b| (a.value / a.bound).total_cmp(&(b.value / b.bound)));
            let line = match tightest {
                Some(m) => format!(
                    "{} hold; tightest {}: {} = {:.3} against {}",
                    margins.len(),
                    m.gain,
                    product(m),
                    m.value,
                    m.bound
                ),
                None => "no gains to check".to_owned(),
            };
            let _ = writeln!(out, "    {name:<13} {line}");
            continue;
        }
        for m in broken {
            // A virtual joint's stiffness and damping are the spec's (chain index); the
            // controllers' gains are overridden in a scenario (real joint index).
            let virtual_joint = matches!(m.gain, "stiffness" | "damping");
            let (of, fix) = match m.joint {
                Some(k) if virtual_joint => (
                    model
                        .chain
                        .get(k)
                        .map_or(String::new(), |&j| format!(" of {}", model.joint_name(j))),
                    "lower the virtual joint's stiffness or damping, or raise its inertia, in the spec",
                ),
                Some(j) => (
                    model
                        .joints
                        .get(j)
                        .map_or(String::new(), |x| format!(" on {}", x.name)),
                    "a scenario must override it",
                ),
                None => (String::new(), "a scenario must override it"),
            };
            let words = unstable_words(m);
            let _ = writeln!(out, "    {name:<13} UNSTABLE {}{of}: {words}", m.gain);
            warnings.push(format!(
                "{}: warning: controllers: {name}'s default {}{of} is {words}; {fix}",
                spec.display(),
                m.gain,
            ));
        }
    }
}

fn fmt_q(q: &[f64]) -> String {
    let parts: Vec<String> = q.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Search the real arm's singular families and report how the virtual joints cover each;
/// gaps and useless virtual joints are warnings (stderr in the CLI) (what to change), in the
/// diagnostics' format.
fn coverage(model: &Model, spec: &Path, out: &mut String, warnings: &mut Vec<String>) {
    const STARTS: usize = 24;
    let report = crate::coverage::check_rank_coverage(model, STARTS);
    let rows: Vec<&str> = model.task_rows.iter().map(|r| r.name()).collect();
    let st = &report.stats;
    let _ = writeln!(
        out,
        "  singularity analysis ({} starts, {} iterations, {} Jacobian evaluations): {} famil{} of the real arm, {} singular configuration(s)",
        st.starts,
        st.iterations,
        st.jacobian_evaluations,
        report.families.len(),
        if report.families.len() == 1 {
            "y"
        } else {
            "ies"
        },
        report.singular.len()
    );
    if !st.gave_up.is_empty() {
        let parts: Vec<String> = st
            .gave_up
            .iter()
            .map(|g| {
                format!(
                    "start {} after {} iterations ({}, sigma {:.1e})",
                    g.start, g.iterations, g.reason, g.sigma
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "    {} start(s) gave up without reaching a singularity: {}",
            st.gave_up.len(),
            parts.join("; ")
        );
    }
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    for fc in &report.families {
        let f = &fc.family;
        let status = if model.n_virtual() == 0 {
            "no virtual joints".to_string()
        } else {
            let min = fc.smallest_augmented_sigma();
            if fc.covered {
                format!("covered, augmented smallest singular value >= {min:.3e}")
            } else {
                format!("NOT covered, augmented smallest singular value {min:.1e}")
            }
        };
        let p = &f.points[0];
        let lost: Vec<String> = rows
            .iter()
            .zip(&p.lost_direction)
            .filter(|(_, v)| v.abs() > 1e-3)
            .map(|(r, v)| format!("{v:+.3} {r}"))
            .collect();
        let null: Vec<String> = names
            .iter()
            .zip(&p.null_motion)
            .filter(|(_, v)| v.abs() > 1e-3)
            .map(|(r, v)| format!("{v:+.3} {r}"))
            .collect();
        let kind = f.loss.what();
        let _ = writeln!(
            out,
            "    {}: {} ({} point(s); {status})",
            f.label,
            f.condition,
            f.points.len()
        );
        let _ = writeln!(
            out,
            "      at q = {}: loses {kind} along [{:.3}, {:.3}, {:.3}] (base frame); lost task direction {}; null motion {}",
            fmt_q(&p.q),
            p.lost_axis[0],
            p.lost_axis[1],
            p.lost_axis[2],
            lost.join(" "),
            null.join(" ")
        );
    }
    let file = spec.display();
    for fc in report
        .families
        .iter()
        .filter(|f| !f.covered && model.n_virtual() > 0)
    {
        let f = &fc.family;
        let (k, p) = fc.weakest_point();
        let dir: Vec<String> = rows
            .iter()
            .zip(&p.lost_direction)
            .filter(|(_, v)| v.abs() > 1e-3)
            .map(|(r, v)| format!("{v:+.3} {r}"))
            .collect();
        warnings.push(format!(
            "{file}: warning: virtual_joints: the virtual joints do not restore rank at the {} family ({}) at q = {} (augmented smallest singular value {k:.1e}); the lost task direction is {}: add a virtual joint along it (`vjoint suggest` proposes one)",
            f.label,
            f.condition,
            fmt_q(&p.q),
            dir.join(" ")
        ));
    }
    for name in &report.useless_virtual {
        warnings.push(format!(
            "{file}: warning: virtual_joints: {name} adds no direction at any of the {} singular configurations found: remove it or move it to a lost direction",
            report.singular.len()
        ));
    }
    for (v, r) in &report.duplicates {
        warnings.push(format!(
            "{file}: warning: virtual_joints: {v} has the same Jacobian column as {r} everywhere (parallel axes through the same points): it can never add a direction; move it"
        ));
    }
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
    let dh = match model.placement {
        Placement::Dh(DhConvention::Modified) => "modified (Craig) DH",
        Placement::Dh(DhConvention::Standard) => "standard DH",
        Placement::Urdf => "URDF-style placements",
    };
    let rows: Vec<&str> = model.task_rows.iter().map(|r| r.name()).collect();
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
    // Names as wide as the longest (URDF joint names run to 20 characters and more).
    let width = model
        .chain
        .iter()
        .map(|&j| model.joint_name(j).chars().count())
        .max()
        .unwrap_or(0)
        .max(8);
    let _ = writeln!(
        s,
        "    {:>2}  {:<width$} {:<9} {:<8} details",
        "#", "name", "kind", "role"
    );
    for (k, &j) in model.chain.iter().enumerate() {
        let name = model.joint_name(j);
        let kind = model.joint_kind(j).as_str();
        let details = match j {
            ChainJoint::Real(i) => {
                let jt = &model.joints[i];
                let place = match &jt.placement {
                    JointPlacement::Dh(r) => {
                        format!("a {} alpha {} d {} theta {}", r.a, r.alpha, r.d, r.theta)
                    }
                    JointPlacement::Urdf(p) => format!(
                        "xyz [{}, {}, {}] rpy [{}, {}, {}] axis [{}, {}, {}]",
                        p.xyz[0],
                        p.xyz[1],
                        p.xyz[2],
                        p.rpy[0],
                        p.rpy[1],
                        p.rpy[2],
                        p.axis[0],
                        p.axis[1],
                        p.axis[2]
                    ),
                };
                format!(
                    "{place}; link mass {} kg; rotor {} ",
                    jt.link.mass, jt.rotor_inertia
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
            "    {k:>2}  {name:<width$} {kind:<9} {role:<8} {}",
            details.trim_end()
        );
    }
    let cp = &model.control_point;
    let _ = write!(
        s,
        "  control point: frame {} + [{}, {}, {}]",
        attachment(model, cp.frame),
        cp.offset[0],
        cp.offset[1],
        cp.offset[2]
    );
    if cp.rpy != [0.0; 3] {
        let _ = write!(s, ", rpy [{}, {}, {}]", cp.rpy[0], cp.rpy[1], cp.rpy[2]);
    }
    s.push('\n');
    s
}

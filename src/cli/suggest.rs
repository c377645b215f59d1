//! `vjoint suggest SPEC [-o SPEC]`: propose the fewest virtual joints that restore full rank at
//! every singular family of the real arm, and write the augmented spec.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, load_model};

/// Arguments of `vjoint suggest`.
#[derive(Debug, Args)]
pub struct SuggestArgs {
    /// The robot spec (TOML); its virtual joints, if any, are replaced.
    pub spec: PathBuf,
    /// Write the augmented spec here instead of after the report on standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

fn fmt3(a: [f64; 3]) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", a[0], a[1], a[2])
}

/// Run `vjoint suggest`: the families, the proposed joints and what each covers, the check;
/// then the augmented spec (to the file, or to stdout).
pub fn run(args: &SuggestArgs) -> Result<(), CliError> {
    let model = load_model(&args.spec, true)?;
    let src = std::fs::read_to_string(&args.spec)
        .map_err(|e| CliError::failure(format!("{}: cannot read: {e}", args.spec.display())))?;
    let analysis = crate::singular::analyse(&model, &crate::singular::SearchOptions::default());
    let file = args.spec.display().to_string();
    let st = &analysis.stats;
    println!(
        "{}: singularity analysis of the real arm ({} starts, {} iterations, {} Jacobian evaluations, {} start(s) gave up): {} famil{}",
        model.name,
        st.starts,
        st.iterations,
        st.jacobian_evaluations,
        st.gave_up.len(),
        analysis.families.len(),
        if analysis.families.len() == 1 {
            "y"
        } else {
            "ies"
        }
    );
    let proposal =
        crate::suggest::suggest(&model, &src, &file, analysis).map_err(CliError::failure)?;
    for (k, f) in proposal.analysis.families.iter().enumerate() {
        println!(
            "  family {}: {}: {} ({} configuration(s), loses {} along {} at the first)",
            k + 1,
            f.label,
            f.condition,
            f.points.len(),
            f.loss.what(),
            fmt3(f.points[0].lost_axis)
        );
    }
    println!(
        "  proposed: {} virtual joint(s){}",
        proposal.joints.len(),
        if model.n_virtual() > 0 {
            format!(" (replacing the spec's {})", model.n_virtual())
        } else {
            String::new()
        }
    );
    for j in &proposal.joints {
        let covers: Vec<String> = j
            .families
            .iter()
            .map(|&f| format!("family {} ({})", f + 1, proposal.analysis.families[f].label))
            .collect();
        let after = match j.after {
            vjoint_model::Attachment::Base => "base".to_string(),
            vjoint_model::Attachment::Joint(i) => model.joints[i].name.clone(),
        };
        println!(
            "    {} {} on {after}, axis {}{}; inertia {}, stiffness {}: covers {}",
            j.name,
            j.kind.as_str(),
            fmt3(j.axis),
            if j.kind == vjoint_model::JointKind::Revolute {
                format!(" through {}", fmt3(j.origin))
            } else {
                String::new()
            },
            j.inertia,
            j.stiffness,
            covers.join(", ")
        );
        println!("      {}", j.reason);
    }
    for (k, f) in proposal.analysis.families.iter().enumerate() {
        println!(
            "  check: family {} ({}): augmented smallest singular value {:.3e} over its {} configuration(s): {}",
            k + 1,
            f.label,
            proposal.augmented_sigma[k],
            f.points.len(),
            if proposal.covered[k] {
                "covered"
            } else {
                "NOT covered"
            }
        );
    }
    match &args.output {
        Some(path) => {
            std::fs::write(path, &proposal.spec)
                .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))?;
            println!("  wrote {}", path.display());
        }
        None => {
            println!("--- augmented spec ---");
            print!("{}", proposal.spec);
        }
    }
    if proposal.covers_all() {
        Ok(())
    } else {
        Err(CliError::failure(format!(
            "{file}: error: suggest: the proposed layout leaves a family rank deficient (see the check above)"
        )))
    }
}

//! Files of a scenario: one CSV time series per run, and the plots (drawn by [`crate::plot`]).

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use crate::plot::scenario_plots;
use crate::run::Run;
use crate::scenario::Scenario;

/// The CSV of one run: time, desired and actual position, task errors, q, qd, torques, the
/// real Jacobian's determinant and smallest singular value, the error split along the lost
/// direction, virtual joint states.
pub fn csv(run: &Run) -> String {
    let mut s = String::new();
    let mut head = vec!["t".to_string()];
    for a in ["x", "y", "z"] {
        head.push(format!("desired_{a}"));
    }
    for a in ["x", "y", "z"] {
        head.push(format!("actual_{a}"));
    }
    head.extend(run.task_rows.iter().map(|r| format!("error_{r}")));
    head.extend(run.joint_names.iter().map(|j| format!("q_{j}")));
    head.extend(run.joint_names.iter().map(|j| format!("qd_{j}")));
    head.extend(run.joint_names.iter().map(|j| format!("tau_{j}")));
    head.extend(
        [
            "det_j_real",
            "sigma_min_real",
            "error_lost_dir",
            "error_other_dirs",
            "saturated",
            "fault",
        ]
        .map(String::from),
    );
    let nv = run
        .records
        .first()
        .and_then(|r| r.virtual_q.as_ref())
        .map_or(0, |v| v.len());
    let virtual_cols: Vec<usize> = (0..nv).filter(|c| !run.real_index.contains(c)).collect();
    head.extend(virtual_cols.iter().map(|c| format!("virtual_q{c}")));
    let _ = writeln!(s, "{}", head.join(","));
    for r in &run.records {
        let mut row: Vec<String> = vec![format!("{:.4}", r.t)];
        row.extend(r.desired.iter().chain(&r.actual).map(|x| format!("{x:.9}")));
        row.extend(r.error.iter().map(|x| format!("{x:.6e}")));
        row.extend(
            r.q.iter()
                .chain(&r.qd)
                .chain(&r.tau)
                .map(|x| format!("{x:.6}")),
        );
        row.push(format!("{:.6e}", r.det));
        row.push(format!("{:.6e}", r.sigma_min));
        row.push(format!("{:.6e}", r.lost_error));
        row.push(format!("{:.6e}", r.other_error));
        row.push((r.saturated as u8).to_string());
        row.push((r.fault as u8).to_string());
        if let Some(v) = &r.virtual_q {
            row.extend(virtual_cols.iter().map(|&c| format!("{:.6e}", v[c])));
        }
        let _ = writeln!(s, "{}", row.join(","));
    }
    s
}

/// Write the CSVs and plots of a scenario's runs into `dir`; returns the files written.
pub fn write_all(dir: &Path, scenario: &Scenario, runs: &[Run]) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    for run in runs {
        let p = dir.join(format!("{}.csv", run.stem()));
        std::fs::write(&p, csv(run))?;
        files.push(p);
    }
    files.extend(scenario_plots(dir, scenario, runs)?);
    Ok(files)
}

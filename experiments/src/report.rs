//! The comparison table: per run, tracking errors, the error along the lost direction against
//! the others, peak joint rates, accelerations and torques, saturation, and how the run ended.

use std::fmt::Write as _;

use serde::Serialize;

use crate::run::{Outcome, Run};

/// Inside this smallest singular value of the real Jacobian a sample counts as "in the
/// singular region" for the lost-direction statistics.
pub const SINGULAR_REGION: f64 = 0.02;

/// The summary of one run (a table row; also the `--json` output).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: String,
    /// Whether the plant had noise, delay and friction.
    pub realistic: bool,
    /// The seed of the plant's model error, if it had one.
    pub model_error_seed: Option<u64>,
    /// `completed`, or `diverged at t = ... s: reason`.
    pub status: String,
    /// Whether the run completed (ran to the end; see [`Summary::passed`]).
    pub completed: bool,
    /// The limits the arm crossed, first crossing of each (joint, kind), in words.
    pub limits_crossed: Vec<String>,
    /// Completed without crossing a position or velocity limit: what every table counts as
    /// a pass (`status` says `failed: ...` otherwise).
    pub passed: bool,
    /// Max |position error| per axis x, y, z (mm).
    pub max_error_mm: [f64; 3],
    /// RMS position error per axis (mm).
    pub rms_error_mm: [f64; 3],
    /// Max orientation error (mrad; 0 for position-only tasks).
    pub max_orientation_error_mrad: f64,
    /// Max task error along the real arm's weakest direction, inside the singular region
    /// (`sigma_min < 0.02`); mixed units (m and rad) as the task rows are.
    pub lost_direction_error: f64,
    /// Max task error in the other directions, inside the singular region.
    pub other_directions_error: f64,
    /// Peak |joint rate| per real joint (rad/s).
    pub peak_rate: Vec<f64>,
    /// Peak |joint rate| over all joints and the joint (name).
    pub peak_rate_max: (f64, String),
    /// Peak |joint acceleration| (rad/s^2), by differences of the true rates.
    pub peak_acceleration: f64,
    /// Peak |torque| (N m).
    pub peak_torque: f64,
    /// Fraction of control steps with a saturated command.
    pub saturated_fraction: f64,
    /// Control steps the controller reported a fault on.
    pub faults: usize,
    /// Smallest `sigma_min` of the real Jacobian seen, and the smallest `|det|`.
    pub min_sigma: f64,
    /// Smallest |det J_real| seen (square tasks).
    pub min_abs_det: f64,
    /// Largest |virtual joint position| (m or rad), if the controller has virtual joints.
    pub max_virtual: Option<f64>,
}

/// Summarise a run.
pub fn summarize(run: &Run) -> Summary {
    let recs = &run.records;
    let n = run.joint_names.len();
    let mut max_e = [0.0f64; 3];
    let mut sq = [0.0f64; 3];
    let mut max_o = 0.0f64;
    let mut lost = 0.0f64;
    let mut other = 0.0f64;
    let mut peak = vec![0.0f64; n];
    let mut acc = 0.0f64;
    let mut torque = 0.0f64;
    let mut sat = 0usize;
    let mut faults = 0usize;
    let mut min_sigma = f64::INFINITY;
    let mut min_det = f64::INFINITY;
    let mut max_v: Option<f64> = None;
    let orientation_rows: Vec<usize> = run
        .task_rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.starts_with('r'))
        .map(|(i, _)| i)
        .collect();
    for (k, r) in recs.iter().enumerate() {
        for i in 0..3 {
            let e = (r.desired[i] - r.actual[i]).abs() * 1e3;
            max_e[i] = max_e[i].max(e);
            sq[i] += e * e;
        }
        let o = orientation_rows
            .iter()
            .map(|&i| r.error[i] * r.error[i])
            .sum::<f64>()
            .sqrt();
        max_o = max_o.max(o * 1e3);
        if r.sigma_min < SINGULAR_REGION {
            lost = lost.max(r.lost_error);
            other = other.max(r.other_error);
        }
        for (p, v) in peak.iter_mut().zip(&r.qd) {
            *p = p.max(v.abs());
        }
        if k > 0 {
            let dt = r.t - recs[k - 1].t;
            for (a, b) in r.qd.iter().zip(&recs[k - 1].qd) {
                acc = acc.max(((a - b) / dt).abs());
            }
        }
        torque = torque.max(r.tau.iter().fold(0.0, |m, v| m.max(v.abs())));
        sat += r.saturated as usize;
        faults += r.fault as usize;
        min_sigma = min_sigma.min(r.sigma_min);
        if r.det.is_finite() {
            min_det = min_det.min(r.det.abs());
        }
        if let Some(v) = &r.virtual_q {
            let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            max_v = Some(max_v.unwrap_or(0.0).max(m));
        }
    }
    let count = recs.len().max(1) as f64;
    let (imax, vmax) =
        peak.iter().enumerate().fold(
            (0, 0.0),
            |(bi, bv), (i, &v)| if v > bv { (i, v) } else { (bi, bv) },
        );
    let (mut status, completed) = match &run.outcome {
        Outcome::Completed => ("completed".to_string(), true),
        Outcome::Diverged { t, reason } => (format!("diverged at t = {t:.3} s: {reason}"), false),
    };
    let limits_crossed: Vec<String> = run
        .limits_crossed
        .iter()
        .map(|c| match run.joint_names.get(c.joint) {
            // "joint 4 ..." with the joint's name instead of its number.
            Some(name) => c
                .to_string()
                .replacen(&format!("joint {}", c.joint + 1), name, 1),
            None => c.to_string(),
        })
        .collect();
    // A divergence says why the run stopped; a completed run that crossed a limit failed.
    if let (Some(first), true) = (limits_crossed.first(), completed) {
        status = format!(
            "failed: {first}{}",
            if limits_crossed.len() > 1 {
                format!(" (+{} more)", limits_crossed.len() - 1)
            } else {
                String::new()
            }
        );
    }
    let passed = completed && limits_crossed.is_empty();
    Summary {
        scenario: run.scenario.clone(),
        controller: run.controller.clone(),
        realistic: run.realistic,
        model_error_seed: run.model_error.map(|e| e.seed),
        status,
        completed,
        limits_crossed,
        passed,
        max_error_mm: max_e,
        rms_error_mm: sq.map(|s| (s / count).sqrt()),
        max_orientation_error_mrad: max_o,
        lost_direction_error: lost,
        other_directions_error: other,
        peak_rate: peak,
        peak_rate_max: (vmax, run.joint_names.get(imax).cloned().unwrap_or_default()),
        peak_acceleration: acc,
        peak_torque: torque,
        saturated_fraction: sat as f64 / count,
        faults,
        min_sigma,
        min_abs_det: min_det,
        max_virtual: max_v,
    }
}

/// The plant column: `ideal` or `noisy`, `+me<seed>` with model error.
fn plant_label(r: &Summary) -> String {
    let base = if r.realistic { "noisy" } else { "ideal" };
    match r.model_error_seed {
        Some(seed) => format!("{base}+me{seed}"),
        None => base.to_string(),
    }
}

/// The text table of several summaries.
pub fn table(rows: &[Summary]) -> String {
    let mut s = String::new();
    // Columns as wide as the longest scenario name and plant label (at least 10 and 5).
    let sw = rows.iter().map(|r| r.scenario.len()).fold(10, usize::max);
    let pw = rows
        .iter()
        .map(|r| plant_label(r).len())
        .fold(5, usize::max);
    let _ = writeln!(
        s,
        "{:<sw$} {:<13} {:<pw$} {:>22} {:>8} {:>9} {:>9} {:>14} {:>9} {:>8} {:>5}  status",
        "scenario",
        "controller",
        "plant",
        "max |e| x/y/z (mm)",
        "rms (mm)",
        "lost dir",
        "others",
        "peak rate",
        "peak acc",
        "peak tau",
        "sat%"
    );
    for r in rows {
        let rms = (r.rms_error_mm.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let _ = writeln!(
            s,
            "{:<sw$} {:<13} {:<pw$} {:>22} {:>8.3} {:>9.2e} {:>9.2e} {:>14} {:>9.1} {:>8.1} {:>5.1}  {}",
            r.scenario,
            r.controller,
            plant_label(r),
            format!(
                "{:.3}/{:.3}/{:.3}",
                r.max_error_mm[0], r.max_error_mm[1], r.max_error_mm[2]
            ),
            rms,
            r.lost_direction_error,
            r.other_directions_error,
            format!("{:.2} ({})", r.peak_rate_max.0, r.peak_rate_max.1),
            r.peak_acceleration,
            r.peak_torque,
            100.0 * r.saturated_fraction,
            r.status
        );
    }
    s
}

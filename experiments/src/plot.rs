//! Plots like the paper's Figures 6 and 7, as SVG and PNG (plotters, text drawn with the
//! bundled DejaVu Sans so that no system font is looked up).
//!
//! Per run: tracking error per axis, joint velocities, and the real Jacobian's determinant over
//! time. Per scenario and plant: every controller's position error and peak joint rate on log
//! axes, so a controller that blows up and one that tracks to a tenth of a millimetre share a
//! picture.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::run::{Outcome, Run};
use crate::scenario::Scenario;

const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Registration fails only on a malformed font, which the bundled one is not; the plots
        // would then have no text rather than the program failing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn to_io<E: std::fmt::Debug>(e: E) -> io::Error {
    io::Error::other(format!("plotting failed: {e:?}"))
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// One panel: several named series over time.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    t_end: f64,
    series: &[(String, Vec<(f64, f64)>)],
) -> io::Result<()> {
    let (lo, hi) = range(series.iter().flat_map(|(_, s)| s.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(to_io)?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
            .map_err(to_io)?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(to_io)?;
    Ok(())
}

/// A log-scale panel (values clamped to a floor so zeros are drawable).
fn log_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    t_end: f64,
    series: &[(String, Vec<(f64, f64)>)],
) -> io::Result<()> {
    let floor = 1e-4;
    let hi = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(floor * 10.0, f64::max)
        * 2.0;
    let lo = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.1))
        .filter(|v| v.is_finite() && *v > floor)
        .fold(hi / 10.0, f64::min)
        / 2.0;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end, (lo..hi).log_scale())
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(to_io)?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(t, v)| (t, v.max(lo))),
                color.stroke_width(2),
            ))
            .map_err(to_io)?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(to_io)?;
    Ok(())
}

fn status(run: &Run) -> String {
    match &run.outcome {
        Outcome::Completed => String::new(),
        Outcome::Diverged { t, .. } => format!(" (diverged at {t:.2} s)"),
    }
}

/// The per-run figure: tracking error per axis (mm), joint rates (rad/s), det J_real.
fn draw_run<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    run: &Run,
) -> io::Result<()> {
    root.fill(&WHITE).map_err(to_io)?;
    let (top, rest) = root.split_vertically(36);
    top.draw(&Text::new(
        format!(
            "{}: {}{}{}",
            scenario.title,
            run.controller,
            if run.realistic { ", noisy plant" } else { "" },
            status(run)
        ),
        (12, 10),
        ("sans-serif", 18),
    ))
    .map_err(to_io)?;
    let areas = rest.split_evenly((3, 1));
    let t_end = scenario.duration();
    let axes = ["x", "y", "z"];
    let errors: Vec<(String, Vec<(f64, f64)>)> = (0..3)
        .filter(|&i| scenario.controls_z() || i < 2)
        .map(|i| {
            (
                format!("e_{}", axes[i]),
                run.records
                    .iter()
                    .map(|r| (r.t, (r.desired[i] - r.actual[i]) * 1e3))
                    .collect(),
            )
        })
        .collect();
    panel(&areas[0], "tracking error", "mm", t_end, &errors)?;
    let rates: Vec<(String, Vec<(f64, f64)>)> = run
        .joint_names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            (
                format!("qd_{name}"),
                run.records.iter().map(|r| (r.t, r.qd[j])).collect(),
            )
        })
        .collect();
    panel(&areas[1], "joint velocities", "rad/s", t_end, &rates)?;
    let det: Vec<(String, Vec<(f64, f64)>)> =
        if run.records.first().is_some_and(|r| r.det.is_finite()) {
            vec![(
                "det J_real".into(),
                run.records.iter().map(|r| (r.t, r.det)).collect(),
            )]
        } else {
            vec![(
                "sigma_min J_real".into(),
                run.records.iter().map(|r| (r.t, r.sigma_min)).collect(),
            )]
        };
    panel(&areas[2], "the real Jacobian", "", t_end, &det)?;
    root.present().map_err(to_io)?;
    Ok(())
}

/// The comparison figure: every controller's position error norm and peak joint rate.
fn draw_comparison<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    runs: &[&Run],
    noisy: bool,
) -> io::Result<()> {
    root.fill(&WHITE).map_err(to_io)?;
    let (top, rest) = root.split_vertically(36);
    top.draw(&Text::new(
        format!(
            "{}{}",
            scenario.title,
            if noisy {
                " (noise, 1 ms delay, friction)"
            } else {
                ""
            }
        ),
        (12, 10),
        ("sans-serif", 18),
    ))
    .map_err(to_io)?;
    let areas = rest.split_evenly((3, 1));
    let t_end = scenario.duration();
    let errs: Vec<(String, Vec<(f64, f64)>)> = runs
        .iter()
        .map(|r| {
            (
                format!("{}{}", r.controller, status(r)),
                r.records
                    .iter()
                    .map(|x| {
                        let e: f64 = (0..3).map(|i| (x.desired[i] - x.actual[i]).powi(2)).sum();
                        (x.t, e.sqrt() * 1e3)
                    })
                    .collect(),
            )
        })
        .collect();
    log_panel(&areas[0], "position error |p_d - p|", "mm", t_end, &errs)?;
    let rates: Vec<(String, Vec<(f64, f64)>)> = runs
        .iter()
        .map(|r| {
            (
                r.controller.clone(),
                r.records
                    .iter()
                    .map(|x| (x.t, x.qd.iter().fold(0.0f64, |m, v| m.max(v.abs()))))
                    .collect(),
            )
        })
        .collect();
    log_panel(&areas[1], "largest joint rate", "rad/s", t_end, &rates)?;
    let sigma: Vec<(String, Vec<(f64, f64)>)> = runs
        .first()
        .map(|r| {
            vec![(
                "sigma_min J_real (first controller's run)".to_string(),
                r.records.iter().map(|x| (x.t, x.sigma_min)).collect(),
            )]
        })
        .unwrap_or_default();
    log_panel(
        &areas[2],
        "distance to the singularity",
        "sigma_min",
        t_end,
        &sigma,
    )?;
    root.present().map_err(to_io)?;
    Ok(())
}

/// All plots of a scenario: one figure per run, one comparison per plant.
pub fn scenario_plots(dir: &Path, scenario: &Scenario, runs: &[Run]) -> io::Result<Vec<PathBuf>> {
    register_font();
    let mut files = Vec::new();
    for run in runs {
        let name = run.stem();
        let svg = dir.join(format!("{name}.svg"));
        let png = dir.join(format!("{name}.png"));
        draw_run(
            &SVGBackend::new(&svg, (1000, 900)).into_drawing_area(),
            scenario,
            run,
        )?;
        draw_run(
            &BitMapBackend::new(&png, (1000, 900)).into_drawing_area(),
            scenario,
            run,
        )?;
        files.push(svg);
        files.push(png);
    }
    for noisy in [false, true] {
        let selected: Vec<&Run> = runs.iter().filter(|r| r.realistic == noisy).collect();
        if selected.is_empty() {
            continue;
        }
        let name = format!(
            "{}-comparison{}",
            scenario.name,
            if noisy { "-noisy" } else { "" }
        );
        let svg = dir.join(format!("{name}.svg"));
        let png = dir.join(format!("{name}.png"));
        draw_comparison(
            &SVGBackend::new(&svg, (1000, 900)).into_drawing_area(),
            scenario,
            &selected,
            noisy,
        )?;
        draw_comparison(
            &BitMapBackend::new(&png, (1000, 900)).into_drawing_area(),
            scenario,
            &selected,
            noisy,
        )?;
        files.push(svg);
        files.push(png);
    }
    Ok(files)
}

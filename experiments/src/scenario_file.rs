//! The scenario file (TOML): which spec, the start configuration, a task-space path of
//! segments, the settle time, the controllers and the plant. `scenarios/example.toml` (in this package) is the
//! commented reference; the shipped scenarios are in `scenarios/`.
//!
//! Unknown fields are errors; every problem is one line naming the file, the line where TOML
//! gives one, and the field (`path[1].to: ...`), as the spec loader does. The spec path is
//! relative to the scenario file. Positions are in the base frame (m), angles in rad,
//! configurations list the real joints in spec order; `*_at = [q...]` stands for the control
//! point's position or orientation at that configuration (on the kernels the scenario runs
//! on).

use std::path::Path;

use serde::Deserialize;
use vjoint_model::{Checked, Diagnostic, Model, Severity, SpecError, rpy_matrix};
use vjoint_runtime::linalg::{mat3_mul, mat3_mul_t, rotation_about, rotation_vector};
use vjoint_runtime::{Robot, TaskGains, TaskTarget};

use crate::gains::{self, ControllerSpec, Gains, IntegralGains};
use crate::plant::{ModelErrorSpec, PlantModel, PlantOptions, PlantRuns, ScenarioPlant};
use crate::robots::{self, RobotJob};
use crate::scenario::Scenario;
use crate::trajectory::{Path as Curve, Segment, TaskPath, Turn};

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: Option<String>,
    title: Option<String>,
    description: Option<String>,
    spec: String,
    settle: Option<f64>,
    start: StartSpec,
    #[serde(default)]
    path: Vec<SegmentSpec>,
    controllers: Option<Vec<ControllerEntry>>,
    plant: Option<PlantSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartSpec {
    q: Vec<f64>,
    rpy: Option<[f64; 3]>,
    rotation_at: Option<Vec<f64>>,
    turn: Option<TurnSpec>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TurnSpec {
    axis: [f64; 3],
    angle: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum SegmentKind {
    Line,
    Arc,
    Hold,
    Parabola,
    Reach,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentSpec {
    kind: SegmentKind,
    duration: f64,
    to: Option<[f64; 3]>,
    to_at: Option<Vec<f64>>,
    offset: Option<[f64; 3]>,
    to_start: Option<bool>,
    center: Option<[f64; 3]>,
    center_offset: Option<[f64; 3]>,
    axis: Option<[f64; 3]>,
    angle: Option<f64>,
    apex: Option<[f64; 3]>,
    apex_at: Option<Vec<f64>>,
    along: Option<[f64; 3]>,
    half_width: Option<f64>,
    curvature: Option<f64>,
    rpy: Option<[f64; 3]>,
    rotation_at: Option<Vec<f64>>,
    turn: Option<TurnSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerEntry {
    name: String,
    kp: Option<f64>,
    kv: Option<f64>,
    k_rate: Option<f64>,
    velocity_loop: Option<f64>,
    null_space_damping: Option<f64>,
    damped_joints: Option<Vec<String>>,
    virtual_return: Option<f64>,
    return_rate_cap: Option<f64>,
    damping: Option<f64>,
    lambda_max: Option<f64>,
    epsilon: Option<f64>,
    threshold: Option<f64>,
    integral: Option<IntegralSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegralSpec {
    ki: f64,
    max_acceleration: f64,
    lost_sigma: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantSpec {
    runs: Option<RunsSpec>,
    model: Option<ModelSpec>,
    noise: Option<NoiseSpec>,
    delay_steps: Option<i64>,
    friction: Option<f64>,
    model_error: Option<ModelErrorFile>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RunsSpec {
    Ideal,
    Realistic,
    Both,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ModelSpec {
    Reference,
    Generated,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NoiseSpec {
    q_std: f64,
    qd_std: f64,
    seed: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelErrorFile {
    mass: Option<f64>,
    inertia: Option<f64>,
    com: Option<f64>,
    rotor: Option<f64>,
    seeds: Vec<i64>,
}

/// One error diagnostic as a [`SpecError`] (for callers with a single problem).
pub fn error(file: &str, field: &str, message: String) -> SpecError {
    SpecError {
        errors: vec![diag(file, None, field, message)],
        warnings: Vec::new(),
    }
}

fn diag(file: &str, line: Option<usize>, field: &str, message: String) -> Diagnostic {
    Diagnostic {
        severity: Severity::Error,
        file: file.to_string(),
        line,
        field: field.to_string(),
        message,
    }
}

/// The problems found so far, one per field.
struct Problems<'a> {
    file: &'a str,
    errors: Vec<Diagnostic>,
}

impl Problems<'_> {
    fn add(&mut self, field: impl Into<String>, message: impl Into<String>) {
        let field = field.into();
        self.errors
            .push(diag(self.file, None, &field, message.into()));
    }

    fn finite(&mut self, field: &str, x: f64) -> bool {
        if x.is_finite() {
            true
        } else {
            self.add(field, format!("must be finite, got {x}"));
            false
        }
    }

    fn positive(&mut self, field: &str, x: f64) {
        if !(x.is_finite() && x > 0.0) {
            self.add(field, format!("must be a finite number > 0, got {x}"));
        }
    }

    fn non_negative(&mut self, field: &str, x: f64) {
        if !(x.is_finite() && x >= 0.0) {
            self.add(field, format!("must be a finite number >= 0, got {x}"));
        }
    }

    fn vector(&mut self, field: &str, v: &[f64]) -> bool {
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => {
                self.add(field, format!("must be finite, got {x}"));
                false
            }
            None => true,
        }
    }

    fn direction(&mut self, field: &str, v: [f64; 3]) -> Option<[f64; 3]> {
        if !self.vector(field, &v) {
            return None;
        }
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n < 1e-9 {
            self.add(field, format!("must be a non-zero direction, got {v:?}"));
            return None;
        }
        Some(if n == 1.0 { v } else { v.map(|x| x / n) })
    }

    fn configuration(&mut self, field: &str, q: &[f64], model: &Model) -> bool {
        if q.len() != model.n_real() {
            self.add(
                field,
                format!(
                    "{} values, but {} has {} real joints ({})",
                    q.len(),
                    model.name,
                    model.n_real(),
                    real_joint_names(model)
                ),
            );
            return false;
        }
        self.vector(field, q)
    }

    /// At most one of the named fields is set; returns whether that holds.
    fn at_most_one(&mut self, prefix: &str, set: &[(&str, bool)]) -> bool {
        let on: Vec<&str> = set.iter().filter(|(_, s)| *s).map(|(n, _)| *n).collect();
        if on.len() > 1 {
            self.add(
                format!("{prefix}{}", on[1]),
                format!("give only one of {}", on.join(", ")),
            );
            return false;
        }
        true
    }
}

/// 1-based line of byte `offset` in `src`.
fn line_of(src: &str, offset: usize) -> usize {
    1 + src
        .as_bytes()
        .iter()
        .take(offset)
        .filter(|&&b| b == b'\n')
        .count()
}

/// Parse and validate a scenario file's text. `file` names it in messages and anchors the
/// spec path; `read_spec` loads the spec (from disk, or the compiled-in copies for the shipped
/// scenarios).
///
/// # Errors
/// Every problem found, one diagnostic each (TOML syntax and unknown fields stop at the
/// first).
pub fn from_str(
    src: &str,
    file: &str,
    read_spec: &dyn Fn(&Path) -> Result<Checked, SpecError>,
) -> Result<Scenario, SpecError> {
    let raw: ScenarioFile = toml::from_str(src).map_err(|e| SpecError {
        errors: vec![diag(
            file,
            e.span().map(|s| line_of(src, s.start)),
            "",
            e.message().trim().replace('\n', " "),
        )],
        warnings: Vec::new(),
    })?;
    let spec_path = Path::new(file)
        .parent()
        .unwrap_or(Path::new(""))
        .join(&raw.spec);
    let checked = read_spec(&spec_path).map_err(|mut e| {
        e.errors.insert(
            0,
            diag(
                file,
                None,
                "spec",
                format!("the spec {} does not load:", spec_path.display()),
            ),
        );
        e
    })?;
    let model = checked.model;
    let mut p = Problems {
        file,
        errors: Vec::new(),
    };
    let name = raw.name.clone().unwrap_or_else(|| {
        Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into())
    });
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c))
    {
        p.add(
            "name",
            format!("must be letters, digits, - and _ (it names the output files), got {name:?}"),
        );
    }
    let settle = raw.settle.unwrap_or(0.5);
    p.non_negative("settle", settle);
    check_start(&mut p, &raw.start, &model);
    if raw.path.is_empty() {
        p.add(
            "path",
            "needs at least one segment ([[path]] with kind and duration)",
        );
    }
    let rotating = model.task_rows.iter().any(|r| r.index() >= 3);
    if check_size(&mut p, &raw, settle) {
        for (k, seg) in raw.path.iter().enumerate() {
            check_segment(&mut p, &format!("path[{k}]."), seg, &model, rotating);
        }
    }
    if !rotating && (raw.start.rpy.is_some() || raw.start.turn.is_some()) {
        p.add(
            "start",
            format!(
                "{}'s task has no orientation rows ({}): rpy and turn have nothing to act on",
                model.name,
                row_names(&model)
            ),
        );
    }
    let controllers = check_controllers(&mut p, raw.controllers.as_deref(), &model);
    let plant = check_plant(&mut p, raw.plant.as_ref());
    if !p.errors.is_empty() {
        return Err(SpecError {
            errors: p.errors,
            warnings: Vec::new(),
        });
    }

    // Poses and the path on the kernels the scenario runs on, then the start configuration
    // by inverse kinematics on the real arm.
    let build = BuildPath { raw: &raw };
    let (built, kernels) = robots::with_robot(&model, build).map_err(|m| error(file, "spec", m))?;
    let (path, start_position, start_rotation) =
        built.map_err(|(field, m)| error(file, &field, m))?;
    let ik = StartIk {
        position: start_position,
        rotation: start_rotation,
        guess: &raw.start.q,
    };
    let (solved, _) = robots::with_real_arm(&model, ik).map_err(|m| error(file, "spec", m))?;
    let q0 = solved.map_err(|residual| {
        error(
            file,
            "start.q",
            format!(
                "no configuration near q reaches the start pose (inverse kinematics from q stops {residual:.2e} away; move q closer, or change the start orientation or the first segment)"
            ),
        )
    })?;
    if let Some((i, m)) = crate::margins::first_unstable_gain(&model, &controllers)
        .map_err(|m| error(file, "spec", m))?
    {
        return Err(error(
            file,
            &format!("controllers[{i}].{}", m.gain),
            crate::margins::unstable_words(&m),
        ));
    }
    check_reach(file, &model, &path, &q0)?;
    let title = raw.title.clone().unwrap_or_else(|| name.clone());
    let description = describe(raw.description.as_deref(), &q0, &path, &kernels, &model);
    Ok(Scenario {
        name,
        title,
        description,
        file: file.to_string(),
        spec_file: spec_path.display().to_string(),
        model,
        kernels,
        q0,
        path,
        settle,
        controllers,
        plant,
    })
}

fn row_names(model: &Model) -> String {
    model
        .task_rows
        .iter()
        .map(|r| format!("{r:?}").to_lowercase())
        .collect::<Vec<_>>()
        .join(", ")
}

fn describe(
    text: Option<&str>,
    q0: &[f64],
    path: &TaskPath,
    kernels: &robots::Kernels,
    model: &Model,
) -> String {
    let mut s = text.map(|t| t.trim().to_string()).unwrap_or_default();
    if !s.is_empty() && !s.ends_with('.') {
        s.push('.');
    }
    if !s.is_empty() {
        s.push(' ');
    }
    s.push_str(&format!(
        "{} on the {} kernels. Start q = [{}]; {} segment{}, {:.3} m in {} s (peak speed {:.3} m/s{}).",
        model.name,
        kernels.describe(),
        q0.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", "),
        path.segments.len(),
        if path.segments.len() == 1 { "" } else { "s" },
        path.length(),
        path.duration(),
        path.peak_speed(),
        {
            let turn = path.largest_turn();
            if turn > 0.0 {
                format!(", turning up to {turn:.3} rad")
            } else {
                String::new()
            }
        }
    ));
    s
}

/// Most simulated time a scenario may ask for, path and settle together (s). Every run holds
/// a record per 1 ms step (about 0.5 kB for a 6-joint arm, 1.3 kB for a 32-joint one), and a
/// scenario runs each of its controllers on one or two plants (and per model-error seed): at
/// 60 s a run keeps 60 000 records, some 30-80 MB, and takes seconds. The shipped scenarios
/// last 4.5-6.5 s; a minute is ten times the longest.
pub const MAX_SIMULATED_TIME: f64 = 60.0;
/// Most `[[path]]` segments (the shipped scenarios have one to four; each is checked for
/// reachability at up to [`crate::reach::MAX_SAMPLES`] poses before any run).
pub const MAX_SEGMENTS: usize = 100;
/// Most `plant.model_error.seeds` (each seed is one more run of every controller).
pub const MAX_MODEL_ERROR_SEEDS: usize = 16;

/// The scenario's size within the bounds: segment count, simulated time (each segment's
/// duration, the settle time, their sum). Returns whether the segments are few enough to be
/// checked one by one.
fn check_size(p: &mut Problems<'_>, raw: &ScenarioFile, settle: f64) -> bool {
    let max = MAX_SIMULATED_TIME;
    let why = "every run records each 1 ms step";
    if raw.path.len() > MAX_SEGMENTS {
        p.add(
            "path",
            format!(
                "{} segments: a scenario has at most {MAX_SEGMENTS}",
                raw.path.len()
            ),
        );
        return false;
    }
    if settle.is_finite() && settle > max {
        p.add(
            "settle",
            format!("{settle} s: a scenario simulates at most {max} s ({why})"),
        );
    }
    let mut total = settle.max(0.0);
    for (k, seg) in raw.path.iter().enumerate() {
        if seg.duration.is_finite() && seg.duration > max {
            p.add(
                format!("path[{k}].duration"),
                format!(
                    "{} s: a scenario simulates at most {max} s ({why})",
                    seg.duration
                ),
            );
        }
        total += seg.duration.max(0.0);
    }
    if total.is_finite()
        && total > max
        && settle <= max
        && raw.path.iter().all(|s| s.duration <= max)
    {
        p.add(
            "path",
            format!(
                "the segments and settle last {total} s in all: a scenario simulates at most {max} s ({why})"
            ),
        );
    }
    true
}

/// The start configuration within the spec's position limits, and the path within reach of
/// the real arm from there ([`crate::reach`]): an error naming the segment and where along it.
fn check_reach(file: &str, model: &Model, path: &TaskPath, q0: &[f64]) -> Result<(), SpecError> {
    for (i, (j, &q)) in model.joints.iter().zip(q0).enumerate() {
        if let Some([lo, hi]) = j.limits.position
            && !(lo..=hi).contains(&q)
        {
            return Err(error(
                file,
                "start.q",
                format!(
                    "the start configuration has {} = {q:.4} (joint {i}), outside its position limits [{lo}, {hi}]",
                    j.name
                ),
            ));
        }
    }
    let job = crate::reach::PathReach { path, q0 };
    let (reached, _) = robots::with_real_arm(model, job).map_err(|m| error(file, "spec", m))?;
    let Err(u) = reached else { return Ok(()) };
    let mut gap = format!("{:.3} m", u.position_gap);
    if u.orientation_gap > crate::reach::REACH_TOLERANCE {
        gap += &format!(" and {:.3} rad", u.orientation_gap);
    }
    let within = if u.at_limits.is_empty() {
        String::new()
    } else {
        let names: Vec<&str> = u
            .at_limits
            .iter()
            .map(|&j| model.joints[j].name.as_str())
            .collect();
        format!(" within the joint limits ({} at a limit)", names.join(", "))
    };
    Err(error(
        file,
        &format!("path[{}]", u.segment),
        format!(
            "the pose at {:.0} % (t = {:.2} s) is out of reach{within}: {gap} from the nearest pose the arm reaches",
            100.0 * u.fraction,
            u.t
        ),
    ))
}

fn check_turn(p: &mut Problems<'_>, field: &str, t: &TurnSpec) {
    p.direction(&format!("{field}.axis"), t.axis);
    p.finite(&format!("{field}.angle"), t.angle);
}

fn check_start(p: &mut Problems<'_>, s: &StartSpec, model: &Model) {
    p.configuration("start.q", &s.q, model);
    p.at_most_one(
        "start.",
        &[
            ("rpy", s.rpy.is_some()),
            ("rotation_at", s.rotation_at.is_some()),
        ],
    );
    if let Some(r) = &s.rpy {
        p.vector("start.rpy", r);
    }
    if let Some(q) = &s.rotation_at {
        p.configuration("start.rotation_at", q, model);
    }
    if let Some(t) = &s.turn {
        check_turn(p, "start.turn", t);
    }
}

/// One `[[path]]` segment: its duration, the fields of its kind and no other, its
/// orientation.
fn check_segment(
    p: &mut Problems<'_>,
    prefix: &str,
    s: &SegmentSpec,
    model: &Model,
    rotating: bool,
) {
    p.positive(&format!("{prefix}duration"), s.duration);
    check_segment_fields(p, prefix, s);
    match s.kind {
        SegmentKind::Line => check_end_point(p, prefix, s, model),
        SegmentKind::Arc => check_arc(p, prefix, s),
        SegmentKind::Hold => {}
        SegmentKind::Parabola => check_parabola(p, prefix, s, model),
        SegmentKind::Reach => check_end_point(p, prefix, s, model),
    }
    check_segment_orientation(p, prefix, s, model, rotating);
}

/// The fields given that the segment's kind does not take.
fn check_segment_fields(p: &mut Problems<'_>, prefix: &str, s: &SegmentSpec) {
    let used: &[&str] = match s.kind {
        SegmentKind::Line => &["to", "to_at", "offset", "to_start"],
        SegmentKind::Arc => &["center", "center_offset", "axis", "angle"],
        SegmentKind::Hold => &[],
        SegmentKind::Parabola => &["apex", "apex_at", "along", "half_width", "curvature"],
        SegmentKind::Reach => &["to", "to_at", "offset"],
    };
    let given = [
        ("to", s.to.is_some()),
        ("to_at", s.to_at.is_some()),
        ("offset", s.offset.is_some()),
        ("to_start", s.to_start.is_some()),
        ("center", s.center.is_some()),
        ("center_offset", s.center_offset.is_some()),
        ("axis", s.axis.is_some()),
        ("angle", s.angle.is_some()),
        ("apex", s.apex.is_some()),
        ("apex_at", s.apex_at.is_some()),
        ("along", s.along.is_some()),
        ("half_width", s.half_width.is_some()),
        ("curvature", s.curvature.is_some()),
    ];
    let kind = format!("{:?}", s.kind).to_lowercase();
    for (name, set) in given {
        if set && !used.contains(&name) {
            p.add(
                format!("{prefix}{name}"),
                format!(
                    "not a field of a {kind} segment (it takes duration{}{}, and rpy, rotation_at or turn)",
                    if used.is_empty() { "" } else { ", " },
                    used.join(", ")
                ),
            );
        }
    }
}

/// The end point of a line or the turning point of a reach: exactly one of `to`, `to_at`,
/// `offset` (a line also `to_start`), each well formed.
fn check_end_point(p: &mut Problems<'_>, prefix: &str, s: &SegmentSpec, model: &Model) {
    let f = |name: &str| format!("{prefix}{name}");
    let line = s.kind == SegmentKind::Line;
    let given = [
        s.to.is_some(),
        s.to_at.is_some(),
        s.offset.is_some(),
        line && s.to_start.is_some(),
    ];
    if given.iter().filter(|&&b| b).count() != 1 {
        p.add(
            f("to"),
            if line {
                "a line segment needs exactly one of to, to_at, offset, to_start"
            } else {
                "a reach segment needs exactly one of to, to_at, offset (its turning point)"
            },
        );
    }
    if let Some(v) = &s.to {
        p.vector(&f("to"), v);
    }
    if let Some(v) = &s.offset {
        p.vector(&f("offset"), v);
    }
    if let Some(q) = &s.to_at {
        p.configuration(&f("to_at"), q, model);
    }
    if line && s.to_start == Some(false) {
        p.add(f("to_start"), "only `to_start = true` means something");
    }
}

/// An arc: exactly one of `center`, `center_offset`; an axis and an angle.
fn check_arc(p: &mut Problems<'_>, prefix: &str, s: &SegmentSpec) {
    let f = |name: &str| format!("{prefix}{name}");
    if s.center.is_some() == s.center_offset.is_some() {
        p.add(
            f("center"),
            "an arc segment needs exactly one of center, center_offset",
        );
    }
    for (name, v) in [("center", s.center), ("center_offset", s.center_offset)] {
        if let Some(v) = v {
            p.vector(&f(name), &v);
        }
    }
    match s.axis {
        Some(a) => {
            p.direction(&f("axis"), a);
        }
        None => p.add(f("axis"), "an arc segment needs its axis"),
    }
    match s.angle {
        Some(a) => {
            p.finite(&f("angle"), a);
        }
        None => p.add(f("angle"), "an arc segment needs its angle (rad)"),
    }
}

/// A parabola: exactly one of `apex`, `apex_at`; a horizontal direction of travel, a half
/// width and a curvature.
fn check_parabola(p: &mut Problems<'_>, prefix: &str, s: &SegmentSpec, model: &Model) {
    let f = |name: &str| format!("{prefix}{name}");
    if s.apex.is_some() == s.apex_at.is_some() {
        p.add(
            f("apex"),
            "a parabola segment needs exactly one of apex, apex_at",
        );
    }
    if let Some(v) = &s.apex {
        p.vector(&f("apex"), v);
    }
    if let Some(q) = &s.apex_at {
        p.configuration(&f("apex_at"), q, model);
    }
    match s.along {
        Some(a) => {
            if let Some(u) = p.direction(&f("along"), a)
                && u[2].abs() > 1e-12
            {
                p.add(f("along"), format!("must be horizontal (z = 0), got {a:?}"));
            }
        }
        None => p.add(
            f("along"),
            "a parabola segment needs its direction of travel",
        ),
    }
    match s.half_width {
        Some(w) => p.positive(&f("half_width"), w),
        None => p.add(
            f("half_width"),
            "a parabola segment needs its half width (m)",
        ),
    }
    match s.curvature {
        Some(c) => {
            p.finite(&f("curvature"), c);
        }
        None => p.add(
            f("curvature"),
            "a parabola segment needs its curvature (1/m)",
        ),
    }
}

/// At most one of `rpy`, `rotation_at`, `turn`, each well formed, and only on a task with
/// orientation rows.
fn check_segment_orientation(
    p: &mut Problems<'_>,
    prefix: &str,
    s: &SegmentSpec,
    model: &Model,
    rotating: bool,
) {
    let f = |name: &str| format!("{prefix}{name}");
    p.at_most_one(
        prefix,
        &[
            ("rpy", s.rpy.is_some()),
            ("rotation_at", s.rotation_at.is_some()),
            ("turn", s.turn.is_some()),
        ],
    );
    if let Some(r) = &s.rpy {
        p.vector(&f("rpy"), r);
    }
    if let Some(q) = &s.rotation_at {
        p.configuration(&f("rotation_at"), q, model);
    }
    if let Some(t) = &s.turn {
        check_turn(p, &f("turn"), t);
    }
    if !rotating && (s.rpy.is_some() || s.rotation_at.is_some() || s.turn.is_some()) {
        p.add(
            prefix.trim_end_matches('.'),
            format!(
                "{}'s task has no orientation rows ({}): rpy, rotation_at and turn have nothing to act on",
                model.name,
                row_names(model)
            ),
        );
    }
}

fn check_controllers(
    p: &mut Problems<'_>,
    entries: Option<&[ControllerEntry]>,
    model: &Model,
) -> Vec<ControllerSpec> {
    let Some(entries) = entries else {
        return gains::NAMES
            .iter()
            .map(|n| ControllerSpec::named(n))
            .collect();
    };
    if entries.is_empty() {
        p.add(
            "controllers",
            "lists no controller (leave it out to run all)",
        );
    }
    if entries.len() > gains::NAMES.len() {
        p.add(
            "controllers",
            format!(
                "{} entries, but there are {} controllers ({}): some are listed twice",
                entries.len(),
                gains::NAMES.len(),
                gains::NAMES.join(", ")
            ),
        );
        return Vec::new();
    }
    let mut out = Vec::new();
    for (k, e) in entries.iter().enumerate() {
        let f = |name: &str| format!("controllers[{k}].{name}");
        if !gains::NAMES.contains(&e.name.as_str()) {
            p.add(
                f("name"),
                format!(
                    "unknown controller {:?} (known: {})",
                    e.name,
                    gains::NAMES.join(", ")
                ),
            );
            continue;
        }
        if entries[..k].iter().any(|o| o.name == e.name) {
            p.add(f("name"), format!("{} is listed twice", e.name));
        }
        let takes = gains::gain_names(&e.name);
        let values = [
            ("kp", e.kp),
            ("kv", e.kv),
            ("k_rate", e.k_rate),
            ("velocity_loop", e.velocity_loop),
            ("null_space_damping", e.null_space_damping),
            ("virtual_return", e.virtual_return),
            ("return_rate_cap", e.return_rate_cap),
            ("damping", e.damping),
            ("lambda_max", e.lambda_max),
            ("epsilon", e.epsilon),
            ("threshold", e.threshold),
        ];
        for (name, v) in values {
            let Some(v) = v else { continue };
            if !takes.contains(&name) {
                p.add(f(name), no_such_gain(&e.name, takes));
            } else if name == "null_space_damping" {
                p.non_negative(&f(name), v);
            } else {
                p.positive(&f(name), v);
            }
        }
        let damped = check_damped_joints(p, &f, e, takes, model);
        if let Some(i) = &e.integral {
            if !takes.contains(&"integral") {
                p.add(
                    f("integral"),
                    format!(
                        "{} has no integral term (only the torque controllers virtual-osc and plain-osc)",
                        e.name
                    ),
                );
            }
            p.positive(&f("integral.ki"), i.ki);
            p.positive(&f("integral.max_acceleration"), i.max_acceleration);
            if let Some(s) = i.lost_sigma {
                p.positive(&f("integral.lost_sigma"), s);
            }
        }
        out.push(ControllerSpec {
            name: e.name.clone(),
            gains: Gains {
                kp: e.kp,
                kv: e.kv,
                k_rate: e.k_rate,
                velocity_loop: e.velocity_loop,
                null_space_damping: e.null_space_damping,
                damped_joints: damped,
                virtual_return: e.virtual_return,
                return_rate_cap: e.return_rate_cap,
                damping: e.damping,
                lambda_max: e.lambda_max,
                epsilon: e.epsilon,
                threshold: e.threshold,
                integral: e.integral.as_ref().map(|i| IntegralGains {
                    ki: i.ki,
                    max_acceleration: i.max_acceleration,
                    lost_sigma: i.lost_sigma,
                }),
            },
        });
    }
    out
}

/// The real joints' names, comma-separated (`q1, q2, ...`), for error messages.
fn real_joint_names(model: &Model) -> String {
    model
        .joints
        .iter()
        .map(|j| j.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The message for a gain `controller` does not take (`takes`: the ones it does).
fn no_such_gain(controller: &str, takes: &[&str]) -> String {
    format!(
        "{controller} has no such gain (it takes {})",
        takes.join(", ")
    )
}

/// `controllers[k].damped_joints`: the chain indices of the real joints it names.
fn check_damped_joints(
    p: &mut Problems<'_>,
    field: &dyn Fn(&str) -> String,
    e: &ControllerEntry,
    takes: &[&str],
    model: &Model,
) -> Option<Vec<usize>> {
    let names = e.damped_joints.as_ref()?;
    if !takes.contains(&"damped_joints") {
        p.add(field("damped_joints"), no_such_gain(&e.name, takes));
    }
    let mut idx = Vec::new();
    for (jn, n) in names.iter().enumerate() {
        match model.joints.iter().position(|j| &j.name == n) {
            Some(i) => idx.push(i),
            None => p.add(
                field(&format!("damped_joints[{jn}]")),
                format!(
                    "names no real joint of {}: {n:?} (expected one of {})",
                    model.name,
                    real_joint_names(model)
                ),
            ),
        }
    }
    Some(idx)
}

fn check_plant(p: &mut Problems<'_>, spec: Option<&PlantSpec>) -> ScenarioPlant {
    let mut plant = ScenarioPlant::default();
    let Some(s) = spec else { return plant };
    if let Some(r) = s.runs {
        plant.runs = match r {
            RunsSpec::Ideal => PlantRuns::Ideal,
            RunsSpec::Realistic => PlantRuns::Realistic,
            RunsSpec::Both => PlantRuns::Both,
        };
    }
    if let Some(m) = s.model {
        plant.model = match m {
            ModelSpec::Reference => PlantModel::Reference,
            ModelSpec::Generated => PlantModel::Generated,
        };
    }
    let mut options: PlantOptions = plant.realistic;
    if let Some(n) = &s.noise {
        p.non_negative("plant.noise.q_std", n.q_std);
        p.non_negative("plant.noise.qd_std", n.qd_std);
        let seed = match n.seed {
            Some(x) if x < 0 => {
                p.add("plant.noise.seed", format!("must be >= 0, got {x}"));
                0
            }
            Some(x) => x as u64,
            None => 0x5eed,
        };
        options.noise = if n.q_std == 0.0 && n.qd_std == 0.0 {
            None
        } else {
            Some(vjoint_sim::SensorNoise {
                q_std: n.q_std,
                qd_std: n.qd_std,
                seed,
            })
        };
    }
    if let Some(d) = s.delay_steps {
        if !(0..=1000).contains(&d) {
            p.add(
                "plant.delay_steps",
                format!("must be 0 to 1000 steps of 1 ms, got {d}"),
            );
        } else {
            options.delay_steps = d as usize;
        }
    }
    if let Some(fr) = s.friction {
        p.non_negative("plant.friction", fr);
        options.friction = fr;
    }
    plant.realistic = options;
    if let Some(e) = &s.model_error {
        let mut bound = |name: &str, v: Option<f64>, max: f64| {
            let v = v.unwrap_or(0.0);
            let field = format!("plant.model_error.{name}");
            if !(v.is_finite() && (0.0..max).contains(&v)) {
                p.add(field, format!("must be >= 0 and < {max}, got {v}"));
            }
            v
        };
        let spec = ModelErrorSpec {
            mass: bound("mass", e.mass, 1.0),
            inertia: bound("inertia", e.inertia, 1.0),
            com: bound("com", e.com, 0.1),
            rotor: bound("rotor", e.rotor, 1.0),
            seeds: Vec::new(),
        };
        let mut seeds = Vec::new();
        if e.seeds.is_empty() {
            p.add("plant.model_error.seeds", "needs at least one seed");
        }
        if e.seeds.len() > MAX_MODEL_ERROR_SEEDS {
            p.add(
                "plant.model_error.seeds",
                format!(
                    "{} seeds: at most {MAX_MODEL_ERROR_SEEDS} (each is one more run of every controller)",
                    e.seeds.len()
                ),
            );
        }
        for (k, &s) in e.seeds.iter().take(MAX_MODEL_ERROR_SEEDS).enumerate() {
            if s < 0 {
                p.add(
                    format!("plant.model_error.seeds[{k}]"),
                    format!("must be >= 0, got {s}"),
                );
            } else if seeds.contains(&(s as u64)) {
                p.add(
                    format!("plant.model_error.seeds[{k}]"),
                    format!("seed {s} is listed twice"),
                );
            } else {
                seeds.push(s as u64);
            }
        }
        plant.model_error = Some(ModelErrorSpec { seeds, ..spec });
    }
    plant
}

fn to_array<const N: usize>(v: &[f64]) -> [f64; N] {
    let mut a = [0.0; N];
    for (o, &x) in a.iter_mut().zip(v) {
        *o = x;
    }
    a
}

fn position(pose: &[[f64; 4]; 4]) -> [f64; 3] {
    [pose[0][3], pose[1][3], pose[2][3]]
}

fn rotation(pose: &[[f64; 4]; 4]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        r[i].copy_from_slice(&pose[i][..3]);
    }
    r
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n == 1.0 { v } else { v.map(|x| x / n) }
}

/// The turn from `from` to the absolute orientation `to` (about a fixed base axis).
fn turn_between(from: &[[f64; 3]; 3], to: &[[f64; 3]; 3]) -> Turn {
    let w = rotation_vector(&mat3_mul_t(to, from));
    let angle = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if angle < 1e-15 {
        Turn::NONE
    } else {
        Turn {
            axis: w.map(|x| x / angle),
            angle,
        }
    }
}

/// Builds the path on the scenario's kernels: `Ok((path, start position, start rotation))`
/// or `Err((field, message))`.
struct BuildPath<'a> {
    raw: &'a ScenarioFile,
}

type Built = Result<(TaskPath, [f64; 3], [[f64; 3]; 3]), (String, String)>;

/// How far a parabola may start from where the path is (m).
const JOIN_TOLERANCE: f64 = 1e-9;

impl RobotJob for BuildPath<'_> {
    type Output = Built;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Built
    where
        R: Robot<N, D, M>,
    {
        let raw = self.raw;
        let pose_at = |q: &[f64]| robot.pose(&to_array::<N>(q));
        let pose0 = pose_at(&raw.start.q);
        let mut r = match (&raw.start.rpy, &raw.start.rotation_at) {
            (Some(rpy), _) => rpy_matrix(*rpy),
            (None, Some(q)) => rotation(&pose_at(q)),
            (None, None) => rotation(&pose0),
        };
        if let Some(t) = raw.start.turn {
            r = mat3_mul(&rotation_about(unit(t.axis), t.angle), &r);
        }
        let start_rotation = r;
        let parabola = |s: &SegmentSpec| {
            let apex = match (&s.apex, &s.apex_at) {
                (Some(a), _) => *a,
                (None, Some(q)) => position(&pose_at(q)),
                (None, None) => [0.0; 3],
            };
            Curve::Parabola {
                apex,
                along: unit(s.along.unwrap_or([1.0, 0.0, 0.0])),
                half_width: s.half_width.unwrap_or(0.0),
                curvature: s.curvature.unwrap_or(0.0),
                duration: s.duration,
            }
        };
        let start_position = match raw.path.first() {
            Some(s) if s.kind == SegmentKind::Parabola => parabola(s).sample(0.0).0,
            _ => position(&pose0),
        };
        // A line's end or a reach's turning point: `to`, `to_at`, `offset` from `at`, or (a
        // line's `to_start`) the start (the check admits exactly one).
        let end_point = |s: &SegmentSpec, at: [f64; 3]| {
            if let Some(to) = s.to {
                to
            } else if let Some(q) = &s.to_at {
                position(&pose_at(q))
            } else if let Some(d) = s.offset {
                add(at, d)
            } else {
                start_position
            }
        };
        let mut at = start_position;
        let mut segments = Vec::new();
        for (k, s) in raw.path.iter().enumerate() {
            let curve = match s.kind {
                SegmentKind::Line => Curve::Line {
                    from: at,
                    to: end_point(s, at),
                    duration: s.duration,
                },
                SegmentKind::Reach => Curve::Reach {
                    from: at,
                    to: end_point(s, at),
                    duration: s.duration,
                },
                SegmentKind::Hold => Curve::Hold {
                    at,
                    duration: s.duration,
                },
                SegmentKind::Arc => {
                    let center = match (s.center, s.center_offset) {
                        (Some(c), _) => c,
                        (None, Some(d)) => add(at, d),
                        (None, None) => at,
                    };
                    Curve::Arc {
                        from: at,
                        center,
                        axis: unit(s.axis.unwrap_or([0.0, 0.0, 1.0])),
                        angle: s.angle.unwrap_or(0.0),
                        duration: s.duration,
                    }
                }
                SegmentKind::Parabola => {
                    let c = parabola(s);
                    let from = c.sample(0.0).0;
                    let gap = ((from[0] - at[0]).powi(2)
                        + (from[1] - at[1]).powi(2)
                        + (from[2] - at[2]).powi(2))
                    .sqrt();
                    if gap > JOIN_TOLERANCE {
                        return Err((
                            format!("path[{k}]"),
                            format!(
                                "the parabola starts at [{:.6}, {:.6}, {:.6}] m, {gap:.3e} m from where the path is ([{:.6}, {:.6}, {:.6}]); a parabola must start where the previous segment ends",
                                from[0], from[1], from[2], at[0], at[1], at[2]
                            ),
                        ));
                    }
                    c
                }
            };
            let turn = match (&s.rpy, &s.rotation_at, s.turn) {
                (Some(rpy), _, _) => turn_between(&r, &rpy_matrix(*rpy)),
                (None, Some(q), _) => turn_between(&r, &rotation(&pose_at(q))),
                (None, None, Some(t)) => Turn {
                    axis: unit(t.axis),
                    angle: t.angle,
                },
                (None, None, None) => Turn::NONE,
            };
            let segment = Segment {
                path: curve,
                rotation: r,
                turn,
            };
            at = curve.end();
            r = segment.end_rotation();
            segments.push(segment);
        }
        Ok((TaskPath { segments }, start_position, start_rotation))
    }
}

/// Inverse kinematics of the start pose on the real arm: damped Newton from `guess` on the
/// task rows. `Err(residual)` when it does not get within 1e-9.
struct StartIk<'a> {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    guess: &'a [f64],
}

/// Residual (task-error norm) below which the start configuration counts as found.
pub const IK_TOLERANCE: f64 = 1e-9;

impl RobotJob for StartIk<'_> {
    type Output = Result<Vec<f64>, f64>;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Self::Output
    where
        R: Robot<N, D, M>,
    {
        let info = robot.info();
        let gains = TaskGains::uniform(info, 1.0, 1.0);
        let target = TaskTarget {
            position: self.position,
            rotation: self.rotation,
            velocity: [0.0; 6],
            acceleration: [0.0; 6],
            wrench: [0.0; 6],
        };
        let mut q = to_array::<N>(self.guess);
        let mut residual = f64::INFINITY;
        for _ in 0..200 {
            let e = gains.pose_error(&robot.pose(&q), &target);
            residual = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            if residual < 1e-13 {
                break;
            }
            let jac = robot.jacobian(&q);
            let mut j = [[0.0; N]; M];
            for (row, full) in j.iter_mut().zip(&jac) {
                for (o, &c) in row.iter_mut().zip(&info.real_index) {
                    *o = full[c];
                }
            }
            // dq = J^T (J J^T + lambda^2 I)^-1 e
            let mut a = vjoint_runtime::linalg::mat_mat_t(&j);
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += 1e-8;
            }
            let Ok(f) = vjoint_runtime::linalg::Ldlt::factor(&a, 0.0) else {
                break;
            };
            let y = f.solve(&e);
            let dq = vjoint_runtime::linalg::mat_t_vec(&j, &y);
            for i in 0..N {
                q[i] += dq[i];
            }
        }
        let e = gains.pose_error(&robot.pose(&q), &target);
        residual = residual.min(e.iter().map(|x| x * x).sum::<f64>().sqrt());
        if residual.is_finite() && residual < IK_TOLERANCE {
            Ok(q.to_vec())
        } else {
            Err(residual)
        }
    }
}

//! A scenario as plain data: the arm, where it starts, the task-space path, the controllers with
//! their gains and the plant. The scenario file's parser (`scenario_file`) builds it; a run
//! (`run_scenario`, the controller registry, the run loop) takes it, and nothing here knows
//! either.

use vjoint_runtime::TaskTarget;

use crate::gains::ControllerSpec;
use crate::plant::ScenarioPlant;
use crate::robots::Kernels;
use crate::trajectory::TaskPath;

/// A scenario: the arm, where it starts, the task it has to follow, what runs it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name (the file's `name`, default its stem: `wrist`, `combined`, ...).
    pub name: String,
    /// One line for tables and plot titles.
    pub title: String,
    /// What it shows, with the start configuration, the path's length, duration and speed.
    pub description: String,
    /// The scenario file (as given, or `scenarios/<name>.toml` for a shipped one).
    pub file: String,
    /// The robot spec's file.
    pub spec_file: String,
    /// The validated robot model.
    pub model: vjoint_model::Model,
    /// The kernels the controllers run on (generated for a compiled robot, else the
    /// reference).
    pub kernels: Kernels,
    /// Start configuration (real joints), on the path's first point.
    pub q0: Vec<f64>,
    /// The control point's path (position and orientation).
    pub path: TaskPath,
    /// Time simulated after the path ends (s), to see the arm settle.
    pub settle: f64,
    /// The controllers to run, in order, with their gain overrides.
    pub controllers: Vec<ControllerSpec>,
    /// The plant options.
    pub plant: ScenarioPlant,
}

impl Scenario {
    /// The target at time `t`.
    pub fn target(&self, t: f64) -> TaskTarget {
        self.path.target(t)
    }

    /// Total simulated time (s).
    pub fn duration(&self) -> f64 {
        self.path.duration() + self.settle
    }

    /// Whether the task controls the position along base z (the plots draw `e_z` then).
    pub fn controls_z(&self) -> bool {
        self.model.task_rows.contains(&vjoint_model::TwistRow::Z)
    }
}

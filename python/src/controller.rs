//! The controllers behind one object-safe interface: each built as `vjoint simulate` builds it
//! (`vjoint_experiments::controllers`, same defaults and gain overrides), rate controllers
//! behind the same joint velocity loop, so every `step` returns joint torques. The controller
//! owns a copy of its robot, its configuration, its workspace and its last output: a step
//! copies the state into arrays on the stack and allocates nothing.

use vjoint_experiments::controllers::{self, Gains, WithController};
use vjoint_experiments::run::VirtualView;
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Fault, GravityCompensation, Robot, TaskTarget,
};

use crate::arrays::array;

/// Every controller name `Controller(...)` takes: the scenario controllers and gravity
/// compensation.
pub const NAMES: [&str; 7] = [
    "virtual-osc",
    "virtual-rrc",
    "plain-osc",
    "dls",
    "dls-adaptive",
    "sdr",
    "gravity-compensation",
];

/// One controller with dynamic sizes.
pub trait DynController: Send + Sync {
    /// One control period: state of the real arm (`q`, `qd`: `n` each), the target, the
    /// measured wrench. Results are read with the accessors below.
    fn step(&mut self, q: &[f64], qd: &[f64], target: &TaskTarget, wrench: &[f64; 6]);
    /// The last command (saturated), `n`.
    fn command(&self) -> &[f64];
    /// The last command before saturation, `n`.
    fn raw(&self) -> &[f64];
    /// Per joint: whether the last command was clipped.
    fn saturated(&self) -> &[bool];
    /// The last step's fault.
    fn fault(&self) -> Option<Fault>;
    /// Torque or velocity (the outer law of a rate controller is a velocity law; its output
    /// here is the velocity loop's torque).
    fn kind(&self) -> CommandKind;
    /// A fresh workspace (virtual state and integrators at zero).
    fn reset(&mut self);
}

struct Owned<R, C: Controller<N, D, M>, const N: usize, const D: usize, const M: usize> {
    robot: R,
    controller: C,
    workspace: C::Workspace,
    output: ControlOutput<N>,
}

impl<R, C, const N: usize, const D: usize, const M: usize> DynController for Owned<R, C, N, D, M>
where
    R: Robot<N, D, M> + Send + Sync,
    C: Controller<N, D, M> + Send + Sync,
    C::Workspace: Send + Sync,
{
    fn step(&mut self, q: &[f64], qd: &[f64], target: &TaskTarget, wrench: &[f64; 6]) {
        let state = ArmState {
            q: array(q),
            qd: array(qd),
            wrench: *wrench,
        };
        self.output = self
            .controller
            .step(&self.robot, &mut self.workspace, &state, target);
    }
    fn command(&self) -> &[f64] {
        &self.output.command
    }
    fn raw(&self) -> &[f64] {
        &self.output.raw
    }
    fn saturated(&self) -> &[bool] {
        &self.output.saturated
    }
    fn fault(&self) -> Option<Fault> {
        self.output.fault
    }
    fn kind(&self) -> CommandKind {
        self.output.kind
    }
    fn reset(&mut self) {
        self.workspace = self.controller.workspace();
    }
}

fn owned<R, C, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    controller: C,
) -> Box<dyn DynController>
where
    R: Robot<N, D, M> + Clone + Send + Sync + 'static,
    C: Controller<N, D, M> + Send + Sync + 'static,
    C::Workspace: Send + Sync + 'static,
{
    let workspace = controller.workspace();
    Box::new(Owned {
        robot: robot.clone(),
        output: ControlOutput {
            kind: controller.kind(),
            command: [0.0; N],
            raw: [0.0; N],
            saturated: [false; N],
            fault: None,
        },
        controller,
        workspace,
    })
}

/// [`build`]'s use of the experiments' registry: box the controller with its robot.
struct Boxing<'a, R> {
    robot: &'a R,
}

impl<R, const N: usize, const D: usize, const M: usize> WithController<N, D, M> for Boxing<'_, R>
where
    R: Robot<N, D, M> + Clone + Send + Sync + 'static,
{
    type Output = Box<dyn DynController>;
    fn with<C>(self, controller: C) -> Box<dyn DynController>
    where
        C: Controller<N, D, M> + Send + Sync + 'static,
        C::Workspace: VirtualView + Send + Sync + 'static,
    {
        owned(self.robot, controller)
    }
}

/// The controller `name` on `robot` with the scenarios' defaults overridden by `g`: built by
/// the experiments' registry (`vjoint_experiments::controllers::build`, the one `vjoint
/// simulate` runs), gravity compensation here.
///
/// # Errors
/// An unknown name.
pub fn build<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    name: &str,
    g: &Gains,
) -> Result<Box<dyn DynController>, String>
where
    R: Robot<N, D, M> + Clone + Send + Sync + 'static,
{
    if name == "gravity-compensation" {
        return Ok(owned(robot, GravityCompensation::new(robot)));
    }
    controllers::build(robot, name, g, Boxing { robot }).ok_or_else(|| {
        format!(
            "controller: unknown name {name:?}; expected one of {}",
            NAMES.join(", ")
        )
    })
}

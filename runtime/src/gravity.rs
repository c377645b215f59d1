//! Gravity compensation alone: `tau = g_r(q)` (the real rows of the robot's gravity torques),
//! which holds a correctly modelled arm still wherever it is. The reference point of the
//! simulator tests, and a safe fallback.

use crate::Robot;
use crate::control::{self, ArmState, CommandKind, ControlOutput, Controller, Fault, TaskTarget};

/// Gravity compensation; its workspace is empty. The effort limits are `effort_limit`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityCompensation<const N: usize> {
    /// Chain index of each real joint.
    pub real_index: [usize; N],
    /// Effort limit per real joint.
    pub effort_limit: [f64; N],
}

impl<const N: usize> GravityCompensation<N> {
    /// From the robot's spec.
    pub fn new<const D: usize, const M: usize, R: Robot<N, D, M>>(robot: &R) -> Self {
        let info = robot.info();
        GravityCompensation {
            real_index: info.real_index,
            effort_limit: info.effort_limit,
        }
    }
}

impl<const N: usize, const D: usize, const M: usize> Controller<N, D, M>
    for GravityCompensation<N>
{
    type Workspace = ();

    fn workspace(&self) -> Self::Workspace {}

    fn kind(&self) -> CommandKind {
        CommandKind::Torque
    }

    fn step<R: Robot<N, D, M>>(
        &self,
        robot: &R,
        _ws: &mut (),
        state: &ArmState<N>,
        _target: &TaskTarget,
    ) -> ControlOutput<N> {
        let kind = CommandKind::Torque;
        let safe = control::SafeOutput::Zero;
        if !crate::linalg::all_finite(&state.q) {
            return control::faulted(robot, kind, safe, &state.q, Fault::NonFiniteInput);
        }
        let g = control::real_rows(&self.real_index, &robot.gravity(&state.q));
        control::finish(robot, kind, safe, &state.q, g, &self.effort_limit)
    }
}

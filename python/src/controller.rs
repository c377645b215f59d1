//! The controllers behind one object-safe interface: each built as `vjoint simulate` builds it
//! (`vjoint_experiments::controllers`, same defaults and gain overrides), rate controllers
//! behind the same joint velocity loop, so every `step` returns joint torques. The controller
//! owns a copy of its robot, its configuration, its workspace and its last output: a step
//! copies the state into arrays on the stack and allocates nothing.

use vjoint_experiments::controllers::{
    Gains, K_RATE, KP, KV, damp, integral_config, velocity_loop_bandwidth, virtual_osc_config,
    virtual_rrc_config,
};
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Damping, Dls, DlsConfig, Fault,
    GravityCompensation, JointVelocityLoop, PlainOsc, PlainOscConfig, Robot, SdrConfig,
    SingularDirectionRemoval, TaskTarget, VelocityToTorque, VirtualOsc, VirtualRrc,
};

use crate::arrays::array;

/// The controller period of every scenario (s).
const DT: f64 = vjoint_experiments::controllers::DT;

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

/// The controller `name` on `robot` with the scenarios' defaults overridden by `g` (as
/// `vjoint_experiments::controllers::run_configured` builds it).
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
    let (kp, kv) = (g.kp.unwrap_or(KP), g.kv.unwrap_or(KV));
    let k_rate = g.k_rate.unwrap_or(K_RATE);
    let inner = JointVelocityLoop::new(robot, velocity_loop_bandwidth(name, g), DT);
    Ok(match name {
        "virtual-osc" => owned(
            robot,
            VirtualOsc {
                config: virtual_osc_config(robot, g),
            },
        ),
        "virtual-rrc" => owned(
            robot,
            VelocityToTorque {
                outer: VirtualRrc {
                    config: virtual_rrc_config(robot, g),
                },
                inner,
            },
        ),
        "plain-osc" => {
            let mut config = PlainOscConfig::new(robot, kp, kv);
            damp(&mut config.real_null.kd_posture, g, 0.0);
            if let Some(i) = &g.integral {
                config.integral = integral_config(i);
            }
            owned(robot, PlainOsc { config })
        }
        "dls" | "dls-adaptive" => {
            let damping = if name == "dls" {
                Damping::Fixed(g.damping.unwrap_or(0.04))
            } else {
                Damping::Adaptive {
                    lambda_max: g.lambda_max.unwrap_or(0.08),
                    epsilon: g.epsilon.unwrap_or(0.08),
                }
            };
            owned(
                robot,
                VelocityToTorque {
                    outer: Dls {
                        config: DlsConfig::new(robot, k_rate, damping),
                    },
                    inner,
                },
            )
        }
        "sdr" => owned(
            robot,
            VelocityToTorque {
                outer: SingularDirectionRemoval {
                    config: SdrConfig::new(robot, k_rate, g.threshold.unwrap_or(0.04)),
                },
                inner,
            },
        ),
        "gravity-compensation" => owned(robot, GravityCompensation::new(robot)),
        _ => {
            return Err(format!(
                "controller: unknown name {name:?}; expected one of {}",
                NAMES.join(", ")
            ));
        }
    })
}

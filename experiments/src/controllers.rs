//! The controllers every scenario runs, by name, with the gains they use. Rate controllers run
//! through a joint-level velocity loop so that every run is the same torque-controlled
//! simulation.

use vjoint_runtime::{
    Damping, Dls, DlsConfig, JointVelocityLoop, PlainOsc, PlainOscConfig, Robot, SdrConfig,
    SingularDirectionRemoval, TaskIntegral, VelocityToTorque, VirtualOsc, VirtualOscConfig,
    VirtualRrc, VirtualRrcConfig,
};

pub use crate::gains::{
    ControllerSpec, DT, Gains, IntegralGains, K_RATE, KP, KV, NAMES, NULL_SPACE_DAMPING_RATE,
    RRC_VIRTUAL_RETURN, RRC_VIRTUAL_WEIGHT, VELOCITY_LOOP, describe, gain_names,
};
use crate::margins::damped;
pub use crate::margins::margins;
use crate::plant::PlantOptions;
use crate::robots::{Kernels, RobotJob, with_robot};
use crate::run::{Run, simulate};
use crate::scenario::Scenario;

/// The runtime's integral term from the scenario's [`IntegralGains`], at the controller
/// period [`DT`].
fn integral_config<const M: usize>(gains: &IntegralGains) -> TaskIntegral<M> {
    let mut t = TaskIntegral::new(gains.ki, gains.max_acceleration, DT);
    if let Some(s) = gains.lost_sigma {
        t.lost_sigma = s;
    }
    t
}

/// Run the controller called `name` on `scenario` with the default gains; `None` for an
/// unknown name.
pub fn run_named<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &vjoint_model::Model,
    name: &str,
    scenario: &Scenario,
    options: PlantOptions,
) -> Option<Run>
where
    R: Robot<N, D, M>,
{
    run_configured(
        robot,
        model,
        &ControllerSpec::named(name),
        scenario,
        options,
    )
}

/// Null-space joint damping of `virtual-osc`: the absolute `g.null_space_damping` where the
/// user wrote one, else [`NULL_SPACE_DAMPING_RATE`] times `M_jj(q)`, on [`damped`] joints.
fn damp_virtual<const N: usize, const D: usize, const M: usize>(
    config: &mut VirtualOscConfig<N, D, M>,
    g: &Gains,
) {
    for j in damped::<N>(g) {
        match g.null_space_damping {
            Some(c) => config.real_null.kd_posture[j] = c,
            None => config.null_space_damping_rate[j] = NULL_SPACE_DAMPING_RATE,
        }
    }
}

/// Null-space joint damping: `g.null_space_damping` (else `default`) on `g.damped_joints`
/// (else the last three joints of a six-joint arm).
fn damp<const N: usize>(kd: &mut [f64; N], g: &Gains, default: f64) {
    let value = g.null_space_damping.unwrap_or(default);
    match &g.damped_joints {
        Some(joints) => {
            for &j in joints {
                if let Some(k) = kd.get_mut(j) {
                    *k = value;
                }
            }
        }
        None if N == 6 => {
            for k in kd.iter_mut().skip(3) {
                *k = value;
            }
        }
        None => {}
    }
}

/// Run `spec` (a controller and its gain overrides) on `scenario`; `None` for an unknown
/// controller name.
pub fn run_configured<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &vjoint_model::Model,
    spec: &ControllerSpec,
    scenario: &Scenario,
    options: PlantOptions,
) -> Option<Run>
where
    R: Robot<N, D, M>,
{
    let name = spec.name.as_str();
    let g = &spec.gains;
    let (kp, kv) = (g.kp.unwrap_or(KP), g.kv.unwrap_or(KV));
    let k_rate = g.k_rate.unwrap_or(K_RATE);
    let inner = JointVelocityLoop::new(robot, g.velocity_loop.unwrap_or(VELOCITY_LOOP), DT);
    let run = match name {
        "virtual-osc" => {
            let mut config = VirtualOscConfig::new(robot, kp, kv, DT);
            // Damp the wrist's self-motion in the null space: near q5 = 0, q4 turning against
            // q6 moves nothing, so nothing else damps it and it rings after the pass. By
            // default only on a six-joint arm's wrist (the last three joints).
            damp_virtual(&mut config, g);
            if let Some(i) = &g.integral {
                config.integral = integral_config(i);
            }
            let c = VirtualOsc { config };
            simulate(robot, model, name, &c, scenario, options)
        }
        "virtual-rrc" => {
            let mut config = VirtualRrcConfig::new(robot, k_rate, DT);
            config.virtual_weight = RRC_VIRTUAL_WEIGHT;
            for (gain, &v) in config.virtual_gain.iter_mut().zip(&config.is_virtual) {
                if v {
                    *gain = g.virtual_return.unwrap_or(RRC_VIRTUAL_RETURN);
                }
            }
            let c = VelocityToTorque {
                outer: VirtualRrc { config },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "plain-osc" => {
            let mut config = PlainOscConfig::new(robot, kp, kv);
            damp(&mut config.real_null.kd_posture, g, 0.0);
            if let Some(i) = &g.integral {
                config.integral = integral_config(i);
            }
            let c = PlainOsc { config };
            simulate(robot, model, name, &c, scenario, options)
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
            let c = VelocityToTorque {
                outer: Dls {
                    config: DlsConfig::new(robot, k_rate, damping),
                },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "sdr" => {
            let c = VelocityToTorque {
                outer: SingularDirectionRemoval {
                    config: SdrConfig::new(robot, k_rate, g.threshold.unwrap_or(0.04)),
                },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        _ => return None,
    };
    Some(run)
}

/// Every controller of `controllers` on every plant of `plants` (in that order: plants
/// outer), on the kernels of `scenario.model` (generated if compiled, else the reference): the
/// runs and the kernels they used. The crate's `run_scenario` chooses the controllers and plants
/// from a scenario and run options, then calls this.
///
/// # Errors
/// An unknown controller name, or a spec whose dimensions the reference kernels are not
/// built for ([`crate::robots::REFERENCE_DIMENSIONS`]).
pub fn run_specs(
    scenario: &Scenario,
    controllers: &[ControllerSpec],
    plants: &[PlantOptions],
) -> Result<(Vec<Run>, Kernels), String> {
    if let Some(c) = controllers
        .iter()
        .find(|c| !NAMES.contains(&c.name.as_str()))
    {
        return Err(format!(
            "unknown controller {:?} (known: {})",
            c.name,
            NAMES.join(", ")
        ));
    }
    let job = RunAll {
        scenario,
        controllers,
        plants,
    };
    with_robot(&scenario.model, job)
}

struct RunAll<'a> {
    scenario: &'a Scenario,
    controllers: &'a [ControllerSpec],
    plants: &'a [PlantOptions],
}

impl RobotJob for RunAll<'_> {
    type Output = Vec<Run>;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Vec<Run>
    where
        R: Robot<N, D, M>,
    {
        let mut runs = Vec::new();
        for &plant in self.plants {
            for c in self.controllers {
                runs.extend(run_configured(
                    robot,
                    &self.scenario.model,
                    c,
                    self.scenario,
                    plant,
                ));
            }
        }
        runs
    }
}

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
    OSC_VIRTUAL_WEIGHT, RRC_RETURN_RATE_CAP, RRC_VELOCITY_LOOP, RRC_VIRTUAL_RETURN,
    RRC_VIRTUAL_WEIGHT, VELOCITY_LOOP, VIRTUAL_OSC_BANDWIDTH, VIRTUAL_OSC_KP, VIRTUAL_OSC_KV,
    VIRTUAL_OSC_RATE_ONSET, default_gain, describe, gain_names,
};
pub use crate::margins::margins;
use crate::margins::virtual_osc_damped;
use crate::plant::PlantOptions;
use crate::robots::{Kernels, RobotJob, with_robot};
use crate::run::{Run, simulate};
use crate::scenario::Scenario;

/// The runtime's integral term from the scenario's [`IntegralGains`], at the controller
/// period [`DT`]. Public so that every builder of these controllers (the Python package's)
/// sets them as the scenarios do.
pub fn integral_config<const M: usize>(gains: &IntegralGains) -> TaskIntegral<M> {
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
/// user wrote one, else [`NULL_SPACE_DAMPING_RATE`] times `M_jj(q)`, on
/// the joints `virtual_osc_damped` picks (a six-joint arm's wrist, every joint of a redundant arm).
pub fn damp_virtual<const N: usize, const D: usize, const M: usize>(
    config: &mut VirtualOscConfig<N, D, M>,
    g: &Gains,
) {
    for j in virtual_osc_damped::<N, M>(g) {
        match g.null_space_damping {
            Some(c) => config.real_null.kd_posture[j] = c,
            None => config.null_space_damping_rate[j] = NULL_SPACE_DAMPING_RATE,
        }
    }
}

/// `virtual-osc` as the registry runs it with the overrides `g`: the task gains
/// [`VIRTUAL_OSC_KP`], [`VIRTUAL_OSC_KV`] (bandwidth [`VIRTUAL_OSC_BANDWIDTH`]) unless
/// overridden, the rate guard from [`VIRTUAL_OSC_RATE_ONSET`] of the velocity limits, the
/// virtual joints that absorb position weighted [`OSC_VIRTUAL_WEIGHT`]
/// (`VirtualOscConfig::virtual_weight`; those with angular task rows keep the spec's), the
/// null-space damping on a six-joint arm's wrist or every joint of a redundant arm (unless
/// `g.damped_joints` says otherwise), and the integral term if asked for.
pub fn virtual_osc_config<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    g: &Gains,
) -> VirtualOscConfig<N, D, M>
where
    R: Robot<N, D, M>,
{
    let (kp, kv) = (
        g.kp.unwrap_or(VIRTUAL_OSC_KP),
        g.kv.unwrap_or(VIRTUAL_OSC_KV),
    );
    let mut config = VirtualOscConfig::new(robot, kp, kv, DT);
    config.rate_guard.onset = VIRTUAL_OSC_RATE_ONSET;
    let rotational = vjoint_runtime::rotational_virtual_joints(robot);
    for (k, w) in config.virtual_weight.iter_mut().enumerate() {
        if config.is_virtual[k] && !rotational[k] {
            *w = OSC_VIRTUAL_WEIGHT;
        }
    }
    // Damp the self-motion in the null space: near q5 = 0, q4 turning against q6 moves
    // nothing, so nothing else damps it and it rings after the pass; a redundant arm's
    // self-motion likewise.
    damp_virtual(&mut config, g);
    if let Some(i) = &g.integral {
        config.integral = integral_config(i);
    }
    config
}

/// Bandwidth (rad/s) of the joint velocity loop behind the rate controller `name`:
/// `g.velocity_loop` where the user wrote one, else [`RRC_VELOCITY_LOOP`] for `virtual-rrc` and
/// [`VELOCITY_LOOP`] for the baselines (`dls`, `dls-adaptive`, `sdr`).
pub fn velocity_loop_bandwidth(name: &str, g: &Gains) -> f64 {
    g.velocity_loop.unwrap_or(if name == "virtual-rrc" {
        RRC_VELOCITY_LOOP
    } else {
        VELOCITY_LOOP
    })
}

/// `virtual-rrc` as the registry runs it with the overrides `g`: rate gain [`K_RATE`], the
/// virtual joints weighted [`RRC_VIRTUAL_WEIGHT`], returned at [`RRC_VIRTUAL_RETURN`] with the
/// return capped at the velocity loop's bandwidth ([`velocity_loop_bandwidth`]) unless
/// overridden.
pub fn virtual_rrc_config<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    g: &Gains,
) -> VirtualRrcConfig<N, D, M>
where
    R: Robot<N, D, M>,
{
    let mut config = VirtualRrcConfig::new(robot, g.k_rate.unwrap_or(K_RATE), DT);
    config.virtual_weight = RRC_VIRTUAL_WEIGHT;
    config.return_rate_cap = g
        .return_rate_cap
        .unwrap_or(velocity_loop_bandwidth("virtual-rrc", g));
    for (gain, &v) in config.virtual_gain.iter_mut().zip(&config.is_virtual) {
        if v {
            *gain = g.virtual_return.unwrap_or(RRC_VIRTUAL_RETURN);
        }
    }
    config
}

/// Null-space joint damping: `g.null_space_damping` (else `default`) on `g.damped_joints`
/// (else the last three joints of a six-joint arm).
pub fn damp<const N: usize>(kd: &mut [f64; N], g: &Gains, default: f64) {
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
    let inner = JointVelocityLoop::new(robot, velocity_loop_bandwidth(name, g), DT);
    let run = match name {
        "virtual-osc" => {
            let c = VirtualOsc {
                config: virtual_osc_config(robot, g),
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "virtual-rrc" => {
            let c = VelocityToTorque {
                outer: VirtualRrc {
                    config: virtual_rrc_config(robot, g),
                },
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

//! The controllers every scenario runs, by name, with the gains they use. Rate controllers run
//! through a joint-level velocity loop so that every run is the same torque-controlled
//! simulation.

use vjoint_runtime::margins::{self, Margin};
use vjoint_runtime::{
    Damping, Dls, DlsConfig, JointVelocityLoop, PlainOsc, PlainOscConfig, RateGuard, Robot,
    SdrConfig, SingularDirectionRemoval, TaskIntegral, VelocityToTorque, VirtualOsc,
    VirtualOscConfig, VirtualRrc, VirtualRrcConfig,
};

pub use crate::gains::{
    ControllerSpec, DT, Gains, IntegralGains, K_RATE, KP, KV, NAMES, NULL_SPACE_DAMPING_RATE,
    RRC_VIRTUAL_RETURN, RRC_VIRTUAL_WEIGHT, VELOCITY_LOOP, describe, gain_names,
};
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

/// The real joints null-space damping acts on: `g.damped_joints`, else the last three of a
/// six-joint arm.
fn damped<const N: usize>(g: &Gains) -> Vec<usize> {
    match &g.damped_joints {
        Some(joints) => joints.iter().copied().filter(|&j| j < N).collect(),
        None if N == 6 => (3..6).collect(),
        None => Vec::new(),
    }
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

/// Configurations the workspace-wide inertia bounds of [`margins`] sample: the middle of the
/// joint ranges and 63 more, seeded and uniform within them (`[-pi, pi]` or `[-1, 1]` m where
/// a joint has no limit).
fn workspace_samples<const N: usize, const D: usize, const M: usize>(
    info: &vjoint_runtime::RobotInfo<N, D, M>,
) -> Vec<[f64; N]> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let range = |i: usize| {
        let (lo, hi) = (info.position_lower[i], info.position_upper[i]);
        if lo.is_finite() && hi.is_finite() && lo < hi {
            (lo, hi)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        }
    };
    let mut out = vec![std::array::from_fn(|i| {
        let (lo, hi) = range(i);
        0.5 * (lo + hi)
    })];
    for _ in 0..63 {
        out.push(std::array::from_fn(|i| {
            let (lo, hi) = range(i);
            lo + (hi - lo) * uniform()
        }));
    }
    out
}

/// The discrete-time stability margins ([`vjoint_runtime::margins`]) of the controller `spec`
/// as [`run_configured`] builds it for `robot` at the period [`DT`]: every gain the controller
/// uses (defaults and the user's overrides) against its bound, joint inertias at their smallest
/// over [`workspace_samples`] (the diagonal of the mass matrix; a virtual joint's own entry).
/// `vjoint check` and the scenario loader name the first that does not hold
/// ([`vjoint_runtime::margins::first_unstable`]). Empty for an unknown controller name.
pub fn margins<R, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    spec: &ControllerSpec,
) -> Vec<Margin>
where
    R: Robot<N, D, M>,
{
    let info = robot.info();
    let g = &spec.gains;
    let mut lightest = [f64::INFINITY; D];
    for q in workspace_samples(info) {
        let m = robot.mass_matrix(&q);
        for (k, l) in lightest.iter_mut().enumerate() {
            *l = l.min(m[k][k]);
        }
    }
    let mut out = Vec::new();
    let torque = |out: &mut Vec<Margin>, default_damping: Option<f64>| {
        let (kp, kv) = (g.kp.unwrap_or(KP), g.kv.unwrap_or(KV));
        out.extend(margins::second_order("kp", "kv", kp, kv, DT));
        for j in damped::<N>(g) {
            match (g.null_space_damping, default_damping) {
                (Some(c), _) => out.push(margins::joint_damping(
                    "null_space_damping",
                    j,
                    c,
                    lightest[info.real_index[j]],
                    DT,
                )),
                (None, Some(rate)) => {
                    let mut m = margins::first_order(
                        "null_space_damping (default rate)",
                        rate,
                        DT,
                        "r dt: the joint's velocity decays by that fraction of itself per period",
                    );
                    m.joint = Some(j);
                    out.push(m);
                }
                (None, None) => {}
            }
        }
        let guard = RateGuard::<N>::from_limits(info.velocity_limit);
        out.push(margins::first_order(
            "rate guard",
            guard.gain,
            DT,
            "gain dt: the braked joint's excess rate decays by that fraction per period",
        ));
        if let Some(i) = &g.integral {
            out.push(Margin {
                gain: "integral.ki",
                joint: None,
                value: i.ki,
                bound: kp * kv,
                why: "ki < kp kv: the loop s^3 + kv s^2 + kp s + ki (Routh-Hurwitz)",
            });
        }
    };
    let rate = |out: &mut Vec<Margin>| {
        let k = g.k_rate.unwrap_or(K_RATE);
        let omega = g.velocity_loop.unwrap_or(VELOCITY_LOOP);
        out.push(margins::first_order(
            "k_rate",
            k,
            DT,
            "K dt: the sampled rate loop's pole 1 - K dt",
        ));
        out.push(Margin {
            gain: "k_rate",
            joint: None,
            value: k,
            bound: 0.5 * omega,
            why: "K <= omega / 2: the rate loop at most half the velocity loop's bandwidth",
        });
        out.extend(margins::second_order(
            "velocity_loop",
            "velocity_loop",
            omega * omega,
            2.0 * omega,
            DT,
        ));
    };
    match spec.name.as_str() {
        "virtual-osc" => {
            torque(&mut out, Some(NULL_SPACE_DAMPING_RATE));
            for k in (0..D).filter(|&k| info.is_virtual[k]) {
                out.extend(margins::virtual_joint(
                    k,
                    info.virtual_stiffness[k],
                    info.virtual_damping[k],
                    lightest[k],
                    DT,
                ));
            }
        }
        "plain-osc" => torque(&mut out, None),
        "virtual-rrc" => {
            rate(&mut out);
            out.push(margins::first_order(
                "virtual_return",
                g.virtual_return.unwrap_or(RRC_VIRTUAL_RETURN),
                DT,
                "g dt: the virtual state's pole 1 - g dt",
            ));
        }
        "dls" | "dls-adaptive" | "sdr" => rate(&mut out),
        _ => {}
    }
    out
}

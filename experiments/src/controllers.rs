//! The controllers every scenario runs, by name, with the gains they use. Rate controllers run
//! through a joint-level velocity loop so that every run is the same torque-controlled
//! simulation.

use vjoint_runtime::margins::{self, Margin};
use vjoint_runtime::{
    Damping, Dls, DlsConfig, JointVelocityLoop, PlainOsc, PlainOscConfig, RateGuard, Robot,
    SdrConfig, SingularDirectionRemoval, TaskIntegral, VelocityToTorque, VirtualOsc,
    VirtualOscConfig, VirtualRrc, VirtualRrcConfig,
};

use crate::robots::{Kernels, RobotJob, with_robot};
use crate::run::{PlantOptions, Run, simulate};
use crate::scenarios::Scenario;

/// Every controller, in presentation order: the two virtual-joint controllers of the paper,
/// then the baselines.
pub const NAMES: [&str; 6] = [
    "virtual-osc",
    "virtual-rrc",
    "plain-osc",
    "dls",
    "dls-adaptive",
    "sdr",
];

/// One line per controller, for `--help` and the README.
pub fn describe(name: &str) -> &'static str {
    match name {
        "virtual-osc" => "operational-space torque control on the augmented model (paper eqs. 6-7)",
        "virtual-rrc" => "resolved-rate control with virtual joints, M-weighted (paper eqs. 8-9)",
        "plain-osc" => "operational-space torque control on the real Jacobian (Khatib 1987)",
        "dls" => "damped least squares, fixed damping 0.04",
        "dls-adaptive" => "damped least squares, damping up to 0.08 inside sigma_min < 0.08",
        "sdr" => "singular-direction removal inside sigma_min < 0.04 (switching region)",
        _ => "unknown",
    }
}

/// Operational-space gains: `kp = 400 1/s^2`, `kv = 40 1/s` (critically damped, 20 rad/s).
/// Arm-independent: the law decouples the task into unit masses (`xdd = f*`), so the gains
/// are accelerations per unit error whatever the arm; the sampled loop's margins
/// ([`vjoint_runtime::margins::second_order`]) are `kv dt = 0.04` against 1 and
/// `2 kv dt + kp dt^2 = 0.08` against 2 at 1 kHz. What the arm bounds is what the law may
/// ask of it, and the effort limits enforce that (`VirtualOscConfig::limit_scaling`).
pub const KP: f64 = 400.0;
/// See [`KP`].
pub const KV: f64 = 40.0;
/// Resolved-rate closed-loop gain (1/s): `K dt = 0.02` against 1, and half the velocity
/// loop's bandwidth (the cascade's separation, `K <= omega / 2`).
pub const K_RATE: f64 = 20.0;
/// Bandwidth of the joint velocity loop behind the rate controllers (rad/s). Arm-independent
/// as the task gains are: computed torque on the joint's own inertia makes every joint a unit
/// mass; `2 omega dt = 0.08` against 1.
pub const VELOCITY_LOOP: f64 = 40.0;
/// Joint damping in the null space of the virtual-joint torque controller, as a rate (1/s):
/// `-r M_jj(q) qd_j`, `M_jj` the mass matrix's diagonal at the current `q`
/// (`VirtualOscConfig::null_space_damping_rate`). Self-motion then decays in `1/r = 0.1 s`
/// (the ringing the wrist pass leaves dies within the settle time) on any arm, and the sampled
/// loop's margin is `r dt = 0.01` against 1, whatever the joint's inertia (an absolute 2 N m
/// s/rad, the former default and about this on the PUMA's wrist with its rotors, `M_jj` about
/// 0.2 kg m^2, is `c dt / M_jj = 2.5` on a wrist of 8e-4 kg m^2: unstable).
pub const NULL_SPACE_DAMPING_RATE: f64 = 10.0;
/// Controller period (s): 1 kHz.
pub const DT: f64 = 1e-3;
/// The virtual joints' weight in `virtual-rrc`'s inertia weighting, relative to their own
/// entries of `M` (`VirtualRrcConfig::virtual_weight`): the virtual joints take a weak
/// direction's share `beta = 1 / (1 + sigma^2 w_v / w_r)`, so they hand it back to the real arm
/// `sqrt(20)` = 4.5 times closer to the singularity than with `W = M`, and their null-space
/// return `g (1 - beta)` keeps acting that much longer. A ratio on the arm's own weighting
/// (arm-independent); the real rates it costs are bounded by the velocity-limit scaling. Measured
/// (ideal plant, max error mm / peak rate rad/s) for 1, 10, 20, 50: PUMA combined 2.30 / 0.54 /
/// 0.35 / 0.20, wrist 0.164 / 0.074 / 0.042 / 0.055 (q6 0.37 / 1.8 / 2.9 / 4.6, 1.8 % limited at
/// 50), Panda elbow 0.91 / 0.20 / 0.13 / 0.07, UR5e wrist at 5 mrad 0.11 / - / 0.41 / 0.71.
pub const RRC_VIRTUAL_WEIGHT: f64 = 20.0;
/// Rate at which the resolved-rate controller returns its virtual state to zero (1/s):
/// `qd_0 = -g q_v` on the virtual rows, `g = 0.5 / dt` (500 1/s at 1 kHz; the spec's `k/c`
/// is 50 1/s and lags every path by 1.5 mm). A kinematic integrator `q_v += dt qd_v`, so the
/// bound is on `g dt` alone (arm-independent): 0.5 against 1, fast as the period allows with
/// a margin of two.
pub const RRC_VIRTUAL_RETURN: f64 = 0.5 / DT;

/// An optional task-space integral term of a torque controller (`integral = { ... }` in a
/// scenario file; [`vjoint_runtime::TaskIntegral`]): the gain `ki` (1/s^3) on every task row,
/// the term clamped to `max_acceleration` per row (m/s^2 or rad/s^2, anti-windup with
/// conditional integration), nothing along the real Jacobian's directions with a singular
/// value below `lost_sigma`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegralGains {
    /// Integral gain (1/s^3); stable below `kv kp` (16000 with the default gains).
    pub ki: f64,
    /// Clamp of the term per task row (m/s^2 or rad/s^2).
    pub max_acceleration: f64,
    /// Lost-direction threshold in `sigma_min` (default
    /// [`vjoint_runtime::DEFAULT_LOST_SIGMA`] if `None`).
    pub lost_sigma: Option<f64>,
}

impl IntegralGains {
    fn config<const M: usize>(&self) -> TaskIntegral<M> {
        let mut t = TaskIntegral::new(self.ki, self.max_acceleration, DT);
        if let Some(s) = self.lost_sigma {
            t.lost_sigma = s;
        }
        t
    }
}

/// Gain overrides of one controller (`None`: the default constant of this module).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Gains {
    /// Task stiffness of the torque controllers (1/s^2, default [`KP`]).
    pub kp: Option<f64>,
    /// Task damping of the torque controllers (1/s, default [`KV`]).
    pub kv: Option<f64>,
    /// Closed-loop gain of the rate controllers (1/s, default [`K_RATE`]).
    pub k_rate: Option<f64>,
    /// Bandwidth of the joint velocity loop behind the rate controllers (rad/s, default
    /// [`VELOCITY_LOOP`]).
    pub velocity_loop: Option<f64>,
    /// Null-space joint damping of the torque controllers (N m s/rad, absolute) on
    /// [`Gains::damped_joints`] (default: `virtual-osc` [`NULL_SPACE_DAMPING_RATE`] times the
    /// joint's `M_jj(q)` on a six-joint arm's wrist, none otherwise).
    pub null_space_damping: Option<f64>,
    /// The real joints (indices in spec order) that `null_space_damping` acts on (default: the
    /// last three of a six-joint arm, none otherwise).
    pub damped_joints: Option<Vec<usize>>,
    /// Virtual-state return rate of `virtual-rrc` (1/s, default [`RRC_VIRTUAL_RETURN`]).
    pub virtual_return: Option<f64>,
    /// Fixed damping of `dls` (default 0.04).
    pub damping: Option<f64>,
    /// Largest damping of `dls-adaptive` (default 0.08).
    pub lambda_max: Option<f64>,
    /// Where `dls-adaptive` starts damping, in `sigma_min` (default 0.08).
    pub epsilon: Option<f64>,
    /// Switching region of `sdr`, in `sigma_min` (default 0.04).
    pub threshold: Option<f64>,
    /// The task-space integral term of `virtual-osc` and `plain-osc` (default off).
    pub integral: Option<IntegralGains>,
}

/// The gain names each controller takes (scenario files refuse the others).
pub fn gain_names(controller: &str) -> &'static [&'static str] {
    match controller {
        "virtual-osc" => &[
            "kp",
            "kv",
            "null_space_damping",
            "damped_joints",
            "integral",
        ],
        "plain-osc" => &[
            "kp",
            "kv",
            "null_space_damping",
            "damped_joints",
            "integral",
        ],
        "virtual-rrc" => &["k_rate", "velocity_loop", "virtual_return"],
        "dls" => &["k_rate", "velocity_loop", "damping"],
        "dls-adaptive" => &["k_rate", "velocity_loop", "lambda_max", "epsilon"],
        "sdr" => &["k_rate", "velocity_loop", "threshold"],
        _ => &[],
    }
}

/// A controller to run: its name (one of [`NAMES`]) and gain overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerSpec {
    /// One of [`NAMES`].
    pub name: String,
    /// Overrides of the default gains.
    pub gains: Gains,
}

impl ControllerSpec {
    /// `name` with the default gains.
    pub fn named(name: &str) -> ControllerSpec {
        ControllerSpec {
            name: name.to_string(),
            gains: Gains::default(),
        }
    }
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
                config.integral = i.config();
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
                config.integral = i.config();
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
/// outer), on the kernels of `scenario.model` (generated if compiled, else the reference).
///
/// # Errors
/// An unknown controller name, or a spec whose dimensions the reference kernels are not
/// built for ([`crate::robots::REFERENCE_DIMENSIONS`]).
pub fn run_scenario(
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

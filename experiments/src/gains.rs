//! The controller registry's vocabulary as plain data: the controller names, the gains each
//! takes, their defaults, and a controller with its overrides ([`ControllerSpec`]). A scenario
//! file parses into these; the registry (`controllers`) builds and runs the controllers from
//! them.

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

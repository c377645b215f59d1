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
pub const KP: f64 = 400.0;
/// See [`KP`].
pub const KV: f64 = 40.0;
/// Resolved-rate closed-loop gain (1/s).
pub const K_RATE: f64 = 20.0;
/// Bandwidth of the joint velocity loop behind the rate controllers (rad/s).
pub const VELOCITY_LOOP: f64 = 40.0;
/// Joint damping in the null space of the virtual-joint torque controller (N m s/rad).
pub const NULL_SPACE_DAMPING: f64 = 2.0;
/// Rate at which the resolved-rate controller returns its virtual state to zero (1/s):
/// `qd_0 = -500 q_v` on the virtual rows (the spec's `k/c` is 50 1/s).
pub const RRC_VIRTUAL_RETURN: f64 = 500.0;
/// Controller period (s): 1 kHz.
pub const DT: f64 = 1e-3;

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
    /// Null-space joint damping of the torque controllers (N m s/rad) on [`Gains::damped_joints`]
    /// (default: `virtual-osc` [`NULL_SPACE_DAMPING`] on a six-joint arm's wrist, none
    /// otherwise).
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

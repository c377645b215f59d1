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

/// Operational-space gains of `plain-osc` (the baseline; `virtual-osc` has
/// [`VIRTUAL_OSC_KP`]): `kp = 400 1/s^2`, `kv = 40 1/s` (critically damped, 20 rad/s).
/// Arm-independent: the law decouples the task into unit masses (`xdd = f*`), so the gains
/// are accelerations per unit error whatever the arm; the sampled loop's margins
/// ([`vjoint_runtime::margins::second_order`]) are `kv dt = 0.04` against 1 and
/// `2 kv dt + kp dt^2 = 0.08` against 2 at 1 kHz. What the arm bounds is what the law may
/// ask of it, and the effort limits enforce that (`VirtualOscConfig::limit_scaling`).
pub const KP: f64 = 400.0;
/// See [`KP`].
pub const KV: f64 = 40.0;
/// Task bandwidth of `virtual-osc` (rad/s): `omega = 0.08 / dt` (80 rad/s at 1 kHz), so
/// `kp = omega^2` ([`VIRTUAL_OSC_KP`]), `kv = 2 omega` ([`VIRTUAL_OSC_KV`]), critically damped.
/// The law decouples the task into unit masses, so the gains are arm-independent and bounded
/// by the period only: `kv dt = 0.16` against 1 and `2 kv dt + kp dt^2 = 0.33` against 2
/// ([`vjoint_runtime::margins::second_order`]); one period of command delay costs
/// `omega dt = 0.08` rad (4.6 degrees) of phase at the crossover. What the bandwidth buys is
/// the rejection of what the model does not know: a joint torque `d` the law does not
/// compensate (the realistic plant's viscous friction, 0.05 N m s/rad) leaves a task error
/// `J M^-1 d / omega^2`, which on light joints is not small (noisy plant, max position error:
/// planar2's forearm, `M_22` 0.04 kg m^2, 1.38 / 0.35 / 0.09 mm at 20 / 40 / 80 rad/s; the
/// UR5e tour's shoulder, wrist 3 at `M_66` about 1e-4 kg m^2, 0.59 / 0.19 mm at 20 / 40; the
/// tour's random arms with light wrists fail at 40 rad/s, 0.52 to 1.51 mm, and pass at 80).
/// The velocity noise (1e-3 rad/s) it amplifies, `kv` times, stays below the friction's
/// effect on every shipped arm.
pub const VIRTUAL_OSC_BANDWIDTH: f64 = 0.08 / DT;
/// `kp` of `virtual-osc` (1/s^2): [`VIRTUAL_OSC_BANDWIDTH`] squared.
pub const VIRTUAL_OSC_KP: f64 = VIRTUAL_OSC_BANDWIDTH * VIRTUAL_OSC_BANDWIDTH;
/// `kv` of `virtual-osc` (1/s): twice [`VIRTUAL_OSC_BANDWIDTH`].
pub const VIRTUAL_OSC_KV: f64 = 2.0 * VIRTUAL_OSC_BANDWIDTH;
/// Where `virtual-osc`'s rate guard starts braking, as a fraction of each velocity limit
/// (`RateGuard::onset`; its braking rate stays the runtime's 400 1/s, `gain dt = 0.4`). The
/// runtime's 50 % band brakes any path whose exact solution asks more than half a limit (the
/// Panda's stretched elbow asks 1.05 rad/s of q4 against 2.175, and was braked 13 % of its
/// steps; a random arm's wrist pass 12.5 %), and braking is saturation. With the virtual
/// joints weighted ([`OSC_VIRTUAL_WEIGHT`]) the real rates stay near the exact solution's, so
/// the band starts at 80 %: no run of the shipped scenarios, the tours of the shipped arms, the
/// URDF test arms or the 20 random arms crosses a limit with it (the tables count a crossing
/// as a failure).
pub const VIRTUAL_OSC_RATE_ONSET: f64 = 0.8;
/// Weight of `virtual-osc`'s virtual joints that absorb position (prismatic, or revolute
/// without angular task rows; `VirtualOscConfig::virtual_weight`): their own entries of `M`
/// and their `k`, `c` taken 50 times the spec's. The law shares a lost direction's motion
/// between the real arm (`sigma^2 / m_q`) and the virtual joint (`1 / m_v`), even at
/// `sigma* = sqrt(m_q / m_v)`; with the spec's inertia (`vjoint suggest`: a prismatic joint twice
/// the arm's link mass) `sigma*` is a fair fraction of the Jacobian's scale, and the virtual
/// joints keep position error long before and after the singularity (the Panda's stretched
/// elbow 3.3 mm, its return acting at `rho` of its rate). `w = 50` brings `sigma*` 7 times
/// closer to the singularity; the real rate it costs, `v / (2 sigma*)` for a lost-direction
/// speed `v`, grows as `sqrt(w)` and is bounded by the rate guard and the limit scaling. A
/// ratio on the spec's own inertia, so arm-independent as [`RRC_VIRTUAL_WEIGHT`] is.
/// Revolute joints that absorb orientation keep weight 1: there the virtual joint is what
/// spares the wrist its flip (the exact solution's q4 and q6 turn by pi), and the error it
/// takes lands in orientation. Measured with the other defaults of this module (ideal plant,
/// max position error mm) for w = 1 / 5 / 20 / 50 / 200: Panda elbow 4.17 / 1.03 / 0.37 /
/// 0.18 / 0.06 (saturated 10.9 / 6.1 / 0.3 / 0 / 0 %, peak q4 1.19 / 1.12 / 1.09 / 1.05 /
/// 1.05 rad/s, the path's own 1.05), PUMA combined 0.214 / 0.061 / 0.021 / 0.010 / 0.003,
/// PUMA wrist 0.113 / 0.023 / 0.006 / 0.002 / 0.001, planar2 0.88 / 0.29 / 0.11 / 0.05 /
/// 0.02; UR5e wrist at 5 mrad 0.008 at every w (its one virtual joint is a rotation). 50, not
/// 200: the weight is what lets the real arm be driven closer to the singularity, and 50 is
/// where every shipped scenario and tour is within its targets.
pub const OSC_VIRTUAL_WEIGHT: f64 = 50.0;
/// Resolved-rate closed-loop gain (1/s): `K dt = 0.02` against 1, and at most half the velocity
/// loop's bandwidth (the cascade's separation, `K <= omega / 2`: half of [`VELOCITY_LOOP`], the
/// baselines' loop; `virtual-rrc`'s is [`RRC_VELOCITY_LOOP`]). An absolute rate: the tracking
/// bandwidth the tasks ask for (the feed-forward carries the path; `K` closes what is left).
pub const K_RATE: f64 = 20.0;
/// Bandwidth of the joint velocity loop behind the rate controllers (rad/s). Arm-independent
/// as the task gains are: computed torque on the joint's own inertia makes every joint a unit
/// mass; `2 omega dt = 0.08` against 1.
pub const VELOCITY_LOOP: f64 = 40.0;
/// Joint damping in the null space of the virtual-joint torque controller, as a rate (1/s):
/// `-r M_jj(q) qd_j`, `M_jj` the mass matrix's diagonal at the current `q`
/// (`VirtualOscConfig::null_space_damping_rate`), by default on a six-joint arm's wrist and on
/// every joint of a redundant arm (more joints than task rows: its self-motion, the Panda's
/// elbow swivel or its elbow coasting through the stretched pose onto the other branch, has
/// nothing else damping it). Self-motion then decays in `1/r = 0.1 s`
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

/// The most `virtual-rrc`'s null-space return may close the virtual displacement `J_v q_v`
/// through the real arm, as a rate (1/s; `VirtualRrcConfig::return_rate_cap`): the velocity
/// loop's bandwidth [`VELOCITY_LOOP`]. Through the real arm the return is an outer-loop gain
/// of the cascade like `K`: a loop gain `G` in front of the critically damped velocity loop of
/// bandwidth `omega` keeps a phase margin of `180 - 90 - atan(2 G / omega) + 2 atan(G /
/// omega)` degrees, 63 at `G = omega`, 10 at `G = 12 omega` (the uncapped `g = 500 1/s` against
/// a 40 rad/s loop, which rang on the way out of a stretched elbow). Default: the loop's own
/// bandwidth ([`RRC_VELOCITY_LOOP`], or the user's `velocity_loop`).
pub const RRC_RETURN_RATE_CAP: f64 = RRC_VELOCITY_LOOP;
/// Bandwidth of `virtual-rrc`'s joint velocity loop (rad/s): `0.15 / dt`, 150 rad/s at 1 kHz
/// (the baselines keep [`VELOCITY_LOOP`]). The loop is computed torque on the joint's own
/// inertia, so each joint is a unit mass under `kp = omega^2`, `kv = 2 omega`: the sampled loop
/// with the realistic plant's one period of delay holds for `kv dt < 1` and `2 kv dt + kp dt^2 <
/// 2`, i.e. `omega dt < 0.449`; at `0.15` the margins are 0.30 / 1 and 0.62 / 2 (a factor 3).
/// What sets it from below is the friction the loop does not know: a viscous `c` against the
/// joint's inertia is an acceleration disturbance `(c / M_jj) qd` that the loop turns into a
/// lag `c qd / (M_jj omega^2)`; a light wrist (`M_jj` 1e-4 kg m^2, the noisy plant's 0.05 N m
/// s/rad) lags 0.31 rad per rad/s at 40 rad/s and 0.022 at 150 (random arm 4's elbow: 1.28 mm
/// noisy at 40, 0.31 at 80, 0.07 at 160; the ideal plant 0.17 / 0.12 / 0.11).
pub const RRC_VELOCITY_LOOP: f64 = 0.15 / DT;

/// An optional task-space integral term of a torque controller (`integral = { ... }` in a
/// scenario file; [`vjoint_runtime::TaskIntegral`]): the gain `ki` (1/s^3) on every task row,
/// the term clamped to `max_acceleration` per row (m/s^2 or rad/s^2, anti-windup with
/// conditional integration), nothing along the real Jacobian's directions with a singular
/// value below `lost_sigma`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegralGains {
    /// Integral gain (1/s^3); stable below `kv kp` (1.02e6 with `virtual-osc`'s default
    /// gains, 16000 with `plain-osc`'s).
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
    /// Task stiffness of the torque controllers (1/s^2, default [`VIRTUAL_OSC_KP`] for
    /// `virtual-osc`, [`KP`] for `plain-osc`).
    pub kp: Option<f64>,
    /// Task damping of the torque controllers (1/s, default [`VIRTUAL_OSC_KV`] for
    /// `virtual-osc`, [`KV`] for `plain-osc`).
    pub kv: Option<f64>,
    /// Closed-loop gain of the rate controllers (1/s, default [`K_RATE`]).
    pub k_rate: Option<f64>,
    /// Bandwidth of the joint velocity loop behind the rate controllers (rad/s, default
    /// [`VELOCITY_LOOP`]; `virtual-rrc` [`RRC_VELOCITY_LOOP`]).
    pub velocity_loop: Option<f64>,
    /// Null-space joint damping of the torque controllers (N m s/rad, absolute) on
    /// [`Gains::damped_joints`] (default: `virtual-osc` [`NULL_SPACE_DAMPING_RATE`] times the
    /// joint's `M_jj(q)` on a six-joint arm's wrist and on every joint of a redundant arm;
    /// `plain-osc` none).
    pub null_space_damping: Option<f64>,
    /// The real joints (indices in spec order) that `null_space_damping` acts on (default: the
    /// last three of a six-joint arm; for `virtual-osc` every joint of a redundant arm).
    pub damped_joints: Option<Vec<usize>>,
    /// Virtual-state return rate of `virtual-rrc` (1/s, default [`RRC_VIRTUAL_RETURN`]).
    pub virtual_return: Option<f64>,
    /// The most `virtual-rrc`'s return may close the virtual displacement through the real
    /// arm (1/s, default the velocity loop's bandwidth, [`RRC_RETURN_RATE_CAP`] unless
    /// `velocity_loop` is given; `VirtualRrcConfig::return_rate_cap`).
    pub return_rate_cap: Option<f64>,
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

/// The default of gain `key` of controller `name` as the registry builds it, or `None` where
/// the default is derived from the arm at run time (`null_space_damping` of `virtual-osc`:
/// [`NULL_SPACE_DAMPING_RATE`] times each damped joint's `M_jj(q)`) or the key is not a number
/// (`damped_joints`, `integral`) or not the controller's.
pub fn default_gain(name: &str, key: &str) -> Option<f64> {
    let osc = name == "virtual-osc";
    let rrc = name == "virtual-rrc";
    let loop_bandwidth = if rrc {
        RRC_VELOCITY_LOOP
    } else {
        VELOCITY_LOOP
    };
    if !gain_names(name).contains(&key) {
        return None;
    }
    match key {
        "kp" => Some(if osc { VIRTUAL_OSC_KP } else { KP }),
        "kv" => Some(if osc { VIRTUAL_OSC_KV } else { KV }),
        "k_rate" => Some(K_RATE),
        "velocity_loop" => Some(loop_bandwidth),
        "return_rate_cap" => Some(loop_bandwidth),
        "null_space_damping" if osc => None,
        "null_space_damping" => Some(0.0),
        "virtual_return" => Some(RRC_VIRTUAL_RETURN),
        "damping" | "threshold" => Some(0.04),
        "lambda_max" | "epsilon" => Some(0.08),
        _ => None,
    }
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
        "virtual-rrc" => &[
            "k_rate",
            "velocity_loop",
            "virtual_return",
            "return_rate_cap",
        ],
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

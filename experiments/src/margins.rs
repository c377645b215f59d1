//! The discrete-time stability margins ([`vjoint_runtime::margins`]) of a controller
//! configuration on an arm at the controller period [`DT`]: what `vjoint check` prints and
//! what the scenario loader refuses an override on.

use vjoint_runtime::margins::{self, Margin};
use vjoint_runtime::{RateGuard, Robot};

use crate::gains::{
    ControllerSpec, DT, Gains, K_RATE, KP, KV, NAMES, NULL_SPACE_DAMPING_RATE, RRC_RETURN_RATE_CAP,
    RRC_VELOCITY_LOOP, RRC_VIRTUAL_RETURN, VELOCITY_LOOP, VIRTUAL_OSC_KP, VIRTUAL_OSC_KV,
};
use crate::robots::{RobotJob, with_robot};

/// The real joints null-space damping acts on: `g.damped_joints`, else the last three of a
/// six-joint arm.
pub(crate) fn damped<const N: usize>(g: &Gains) -> Vec<usize> {
    match &g.damped_joints {
        Some(joints) => joints.iter().copied().filter(|&j| j < N).collect(),
        None if N == 6 => (3..6).collect(),
        None => Vec::new(),
    }
}

/// The real joints `virtual-osc`'s null-space damping acts on: `g.damped_joints`, else every
/// joint of a redundant arm (`N > M`: its self-motion has nothing else damping it), else the
/// last three of a six-joint arm.
pub(crate) fn virtual_osc_damped<const N: usize, const M: usize>(g: &Gains) -> Vec<usize> {
    match &g.damped_joints {
        None if N > M => (0..N).collect(),
        _ => damped::<N>(g),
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
/// as [`run_configured`](crate::controllers::run_configured) builds it for `robot` at the period [`DT`]: every gain the controller
/// uses (defaults and the user's overrides) against its bound, joint inertias at their smallest
/// over `workspace_samples` (the diagonal of the mass matrix; a virtual joint's own entry).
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
        // virtual-osc (the one with a default damping rate) has its own task gains.
        let (kp, kv, joints) = match default_damping {
            Some(_) => (
                g.kp.unwrap_or(VIRTUAL_OSC_KP),
                g.kv.unwrap_or(VIRTUAL_OSC_KV),
                virtual_osc_damped::<N, M>(g),
            ),
            None => (g.kp.unwrap_or(KP), g.kv.unwrap_or(KV), damped::<N>(g)),
        };
        out.extend(margins::second_order("kp", "kv", kp, kv, DT));
        for j in joints {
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
        let omega = g.velocity_loop.unwrap_or(if spec.name == "virtual-rrc" {
            RRC_VELOCITY_LOOP
        } else {
            VELOCITY_LOOP
        });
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
            out.push(Margin {
                gain: "return_rate_cap",
                joint: None,
                value: g
                    .return_rate_cap
                    .or(g.velocity_loop)
                    .unwrap_or(RRC_RETURN_RATE_CAP),
                bound: g.velocity_loop.unwrap_or(RRC_VELOCITY_LOOP),
                why: "the return closes the virtual displacement through the real arm, an outer loop like K: at most the velocity loop's bandwidth (phase margin 63 degrees there)",
            });
        }
        "dls" | "dls-adaptive" | "sdr" => rate(&mut out),
        _ => {}
    }
    out
}

/// The first gain of `specs` on `model` that is outside its margin: the spec's index and the
/// margin.
///
/// # Errors
/// A model whose dimensions no kernels are built for ([`crate::robots::with_robot`]).
pub fn first_unstable_gain(
    model: &vjoint_model::Model,
    specs: &[ControllerSpec],
) -> Result<Option<(usize, Margin)>, String> {
    struct Job<'a>(&'a [ControllerSpec]);
    impl RobotJob for Job<'_> {
        type Output = Option<(usize, Margin)>;
        fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Self::Output
        where
            R: Robot<N, D, M>,
        {
            self.0.iter().enumerate().find_map(|(i, spec)| {
                margins::first_unstable(&margins(robot, spec)).map(|m| (i, *m))
            })
        }
    }
    with_robot(model, Job(specs)).map(|(found, _)| found)
}

/// The margins of every controller's defaults ([`NAMES`], in order) on `model` at the period
/// [`DT`]: what `vjoint check` prints.
///
/// # Errors
/// A model whose dimensions no kernels are built for ([`crate::robots::with_robot`]).
pub fn default_margins(
    model: &vjoint_model::Model,
) -> Result<Vec<(&'static str, Vec<Margin>)>, String> {
    struct Job;
    impl RobotJob for Job {
        type Output = Vec<(&'static str, Vec<Margin>)>;
        fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Self::Output
        where
            R: Robot<N, D, M>,
        {
            NAMES
                .iter()
                .map(|&name| (name, margins(robot, &ControllerSpec::named(name))))
                .collect()
        }
    }
    with_robot(model, Job).map(|(found, _)| found)
}

/// The product a margin bounds, as its `why` names it (`kv dt`, `c dt / M_jj`).
pub fn product(m: &Margin) -> &'static str {
    m.why.split(':').next().unwrap_or(m.gain)
}

/// A margin that does not hold, in the words of the scenario loader and `vjoint check`:
/// `unstable at the 1 ms control period on joint 4: c dt / M_jj = 2.500 > 1 (c dt / M_jj: the
/// joint's velocity decays ...)`.
pub fn unstable_words(m: &Margin) -> String {
    let joint = m
        .joint
        .map_or(String::new(), |j| format!(" on joint {}", j + 1));
    format!(
        "unstable at the {} ms control period{joint}: {} = {:.3} > {} ({})",
        DT * 1e3,
        product(m),
        m.value,
        m.bound,
        m.why
    )
}

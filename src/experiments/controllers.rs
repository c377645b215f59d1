//! The controllers every scenario runs, by name, with the gains they use. Rate controllers run
//! through a joint-level velocity loop so that every run is the same torque-controlled
//! simulation.

use vjoint_runtime::{
    Damping, Dls, DlsConfig, JointVelocityLoop, PlainOsc, PlainOscConfig, Robot, SdrConfig,
    SingularDirectionRemoval, VelocityToTorque, VirtualOsc, VirtualOscConfig, VirtualRrc,
    VirtualRrcConfig,
};

use super::run::{PlantOptions, Run, simulate};
use super::scenarios::Scenario;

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

/// Run the controller called `name` on `scenario`; `None` for an unknown name.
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
    let inner = JointVelocityLoop::new(robot, VELOCITY_LOOP, DT);
    let run = match name {
        "virtual-osc" => {
            let mut config = VirtualOscConfig::new(robot, KP, KV, DT);
            // Damp the wrist's self-motion in the null space: near q5 = 0, q4 turning against
            // q6 moves nothing, so nothing else damps it and it rings after the pass. Only on a
            // six-joint arm's wrist (the last three joints).
            if N == 6 {
                for k in 3..N {
                    config.real_null.kd_posture[k] = NULL_SPACE_DAMPING;
                }
            }
            let c = VirtualOsc { config };
            simulate(robot, model, name, &c, scenario, options)
        }
        "virtual-rrc" => {
            let mut config = VirtualRrcConfig::new(robot, K_RATE, DT);
            for (g, &v) in config.virtual_gain.iter_mut().zip(&config.is_virtual) {
                if v {
                    *g = RRC_VIRTUAL_RETURN;
                }
            }
            let c = VelocityToTorque {
                outer: VirtualRrc { config },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "plain-osc" => {
            let c = PlainOsc {
                config: PlainOscConfig::new(robot, KP, KV),
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "dls" | "dls-adaptive" => {
            let damping = if name == "dls" {
                Damping::Fixed(0.04)
            } else {
                Damping::Adaptive {
                    lambda_max: 0.08,
                    epsilon: 0.08,
                }
            };
            let c = VelocityToTorque {
                outer: Dls {
                    config: DlsConfig::new(robot, K_RATE, damping),
                },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        "sdr" => {
            let c = VelocityToTorque {
                outer: SingularDirectionRemoval {
                    config: SdrConfig::new(robot, K_RATE, 0.04),
                },
                inner,
            };
            simulate(robot, model, name, &c, scenario, options)
        }
        _ => return None,
    };
    Some(run)
}

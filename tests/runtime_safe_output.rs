//! Issue 11, "safe output within limits": a faulted step sends the configured safe output
//! clipped to the spec's limits (effort limits for torque commands, velocity limits for rate
//! commands), the clipped joints reported as saturated, the unclipped safe output in `raw`.
//!
//! The PUMA 560 spec with every effort limit lowered to 5 N m, so that its gravity torques at a
//! generic configuration (up to about 40 N m on the shoulder) exceed the limits, runs on the
//! faer reference (`ReferenceRobot`); the expected command is the gravity of the GENERATED
//! kernels (which do not depend on the limits), clipped to the limits the reference robot's
//! `RobotInfo` reports: two routes to the same numbers.

use vjoint_generated::puma560::Puma560;
use vjoint_runtime::{
    ArmState, CommandKind, ControlOutput, Controller, Damping, Dls, DlsConfig, Fault,
    JointVelocityLoop, PlainOsc, PlainOscConfig, Robot, TaskTarget, VelocityToTorque, VirtualOsc,
    VirtualOscConfig, control,
};
use vjoint_sim::ReferenceRobot;

const EFFORT: f64 = 5.0;
const Q: [f64; 6] = [0.3, -0.6, 0.5, 0.4, 0.9, 0.2];

/// The shipped spec `name` with every `effort = ...` limit replaced by [`EFFORT`].
fn low_effort_model(name: &str) -> vjoint_model::Model {
    let file = format!("generated/robots/{name}.toml");
    let path = format!("{}/{file}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).expect("shipped spec reads");
    let mut replaced = 0;
    let lines: Vec<String> = src
        .lines()
        .map(|line| match line.find("effort = ") {
            Some(at) => {
                let value = at + "effort = ".len();
                let end = line[value..]
                    .find([',', ' ', '}'])
                    .map_or(line.len(), |e| value + e);
                replaced += 1;
                format!("{}{EFFORT:?}{}", &line[..value], &line[end..])
            }
            None => line.to_string(),
        })
        .collect();
    assert_eq!(replaced, 6, "one effort limit per real joint");
    vjoint_model::from_toml_str(&lines.join("\n"), &file)
        .expect("edited spec validates")
        .model
}

/// The real gravity torques of the generated kernels at `q`.
fn generated_gravity(q: &[f64; 6]) -> [f64; 6] {
    control::real_rows(&Puma560.info().real_index, &Puma560.gravity(q))
}

/// A fault whose safe output is the gravity torque: the command is that torque clipped to the
/// robot's effort limits, with exactly the clipped joints flagged.
fn assert_clipped_gravity(out: &ControlOutput<6>, q: &[f64; 6], limit: &[f64; 6], what: &str) {
    assert_eq!(out.kind, CommandKind::Torque, "{what}");
    let g = generated_gravity(q);
    let mut clipped = 0;
    for i in 0..6 {
        let want = g[i].clamp(-limit[i], limit[i]);
        let scale = g[i].abs().max(1.0);
        assert!(
            (out.command[i] - want).abs() <= 1e-12 * scale,
            "{what}: joint {} command {} want {want} (gravity {}, limit {})",
            i + 1,
            out.command[i],
            g[i],
            limit[i]
        );
        assert!(
            (out.raw[i] - g[i]).abs() <= 1e-12 * scale,
            "{what}: raw is the unclipped safe output"
        );
        assert!(out.command[i].abs() <= limit[i], "{what}: within the limit");
        let over = g[i].abs() > limit[i];
        assert_eq!(out.saturated[i], over, "{what}: joint {} flag", i + 1);
        clipped += usize::from(over);
    }
    // The case is only a test if some joints clip and some do not (q1 carries no gravity).
    assert!(
        (1..6).contains(&clipped),
        "{what}: {clipped} joints clipped"
    );
}

/// One step of `controller` on `robot` from a fresh workspace.
fn step<const D: usize, R: Robot<6, D, 6>, C: Controller<6, D, 6>>(
    robot: &R,
    controller: &C,
    state: &ArmState<6>,
    target: &TaskTarget,
) -> ControlOutput<6> {
    let mut ws = controller.workspace();
    controller.step(robot, &mut ws, state, target)
}

fn nan_velocity() -> ArmState<6> {
    let mut state = ArmState::at_rest(Q);
    state.qd[2] = f64::NAN;
    state
}

#[test]
fn torque_safe_output_is_clipped_to_the_effort_limits() {
    let model = low_effort_model("puma560");
    let robot = ReferenceRobot::<6, 10, 6>::new(&model).expect("dimensions");
    let limit = robot.info().effort_limit;
    assert_eq!(
        limit, [EFFORT; 6],
        "the edited spec's limits reach RobotInfo"
    );
    let g = generated_gravity(&Q);
    assert!(g.iter().any(|x| x.abs() > 4.0 * EFFORT), "gravity {g:?}");
    let target = TaskTarget::hold(&robot.pose(&Q));
    let state = nan_velocity();

    let vosc = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let out = step(&robot, &vosc, &state, &target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_clipped_gravity(&out, &Q, &limit, "virtual-osc");

    let posc = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let out = step(&robot, &posc, &state, &target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_clipped_gravity(&out, &Q, &limit, "plain-osc");

    let wrapped = VelocityToTorque {
        outer: Dls {
            config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.04)),
        },
        inner: JointVelocityLoop::new(&robot, 40.0, 1e-3),
    };
    let out = step(&robot, &wrapped, &state, &target);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_clipped_gravity(&out, &Q, &limit, "velocity-to-torque");
}

#[test]
fn kernel_fault_safe_output_is_clipped_too() {
    // The plain arm at its wrist singularity (q5 = 0): the factorisation of J M^-1 J^T fails.
    let model = low_effort_model("puma560_plain");
    let robot = ReferenceRobot::<6, 6, 6>::new(&model).expect("dimensions");
    let limit = robot.info().effort_limit;
    let mut q = Q;
    q[4] = 0.0;
    let posc = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let target = TaskTarget::hold(&robot.pose(&q));
    let out = step(&robot, &posc, &ArmState::at_rest(q), &target);
    assert!(
        matches!(out.fault, Some(Fault::Kernel(_))),
        "fault {:?}",
        out.fault
    );
    assert_clipped_gravity(&out, &q, &limit, "plain-osc at the wrist singularity");
}

#[test]
fn rate_safe_output_stays_zero_and_unflagged() {
    let model = low_effort_model("puma560");
    let robot = ReferenceRobot::<6, 10, 6>::new(&model).expect("dimensions");
    let dls = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.04)),
    };
    let target = TaskTarget::hold(&robot.pose(&Q));
    let out = step(&robot, &dls, &nan_velocity(), &target);
    assert_eq!(out.kind, CommandKind::Velocity);
    assert_eq!(out.fault, Some(Fault::NonFiniteInput));
    assert_eq!(out.command, [0.0; 6]);
    assert!(!out.any_saturated());
}

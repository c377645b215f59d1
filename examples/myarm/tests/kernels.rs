//! The user's generated kernels against the reference, straight from the user's own spec, and
//! the virtual joints doing their job at the arm's singularities.

use vjoint_example_myarm::myarm;
use vjoint_reference as reference;

fn model() -> vjoint_model::Model {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/myarm.toml");
    vjoint_model::load(p).unwrap().model
}

fn close(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-10 * scale, "{what}: {g} vs {w}");
    }
}

#[test]
fn kernels_match_the_reference() {
    let model = model();
    assert_eq!(model.dof(), myarm::DOF);
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    };
    for _ in 0..200 {
        let q = [next(), next(), next()];
        let qd: [f64; myarm::DOF] = std::array::from_fn(|_| next());
        let qa = model.augment(&q, 0.0);
        let flat = |m: &[Vec<f64>]| m.concat();
        close(
            "jacobian",
            &myarm::jacobian(&q).concat(),
            &flat(&reference::to_rows(&reference::task_jacobian(&model, &qa))),
        );
        close(
            "mass",
            &myarm::mass_matrix(&q).concat(),
            &flat(&reference::to_rows(&reference::mass_matrix(&model, &qa))),
        );
        close(
            "gravity",
            &myarm::gravity(&q),
            &reference::gravity_torques(&model, &qa),
        );
        close(
            "bias",
            &myarm::bias(&q, &qd),
            &reference::bias_torques(&model, &qa, &qd),
        );
    }
}

#[test]
fn virtual_joints_keep_lambda_at_both_singularities() {
    // The elbow stretched (q3 = 0), and the arm straight up (q2 = pi/2, q3 = 0), where the
    // tip is on the turret axis as well: elbow and shoulder singular at once.
    for q in [[0.3, 0.4, 0.0], [0.3, std::f64::consts::FRAC_PI_2, 0.0]] {
        let l = myarm::operational_space_inertia(&q).expect("augmented Lambda exists");
        assert!(l.concat().iter().all(|x| x.is_finite()));
        // The real 3x3 Jacobian is singular there.
        let j = myarm::jacobian(&q);
        let real: Vec<[f64; 3]> = (0..3)
            .map(|r| std::array::from_fn(|c| j[r][myarm::REAL_INDEX[c]]))
            .collect();
        let det = real[0][0] * (real[1][1] * real[2][2] - real[1][2] * real[2][1])
            - real[0][1] * (real[1][0] * real[2][2] - real[1][2] * real[2][0])
            + real[0][2] * (real[1][0] * real[2][1] - real[1][1] * real[2][0]);
        assert!(det.abs() < 1e-12, "q = {q:?}: det J_real = {det}");
    }
}

#[test]
fn info_describes_the_spec_through_the_kernel_contract() {
    use vjoint_kernel::Robot;
    let model = model();
    let info = myarm::Myarm.info();
    let rows: Vec<usize> = info.task_rows.iter().map(|r| r.index()).collect();
    let spec_rows: Vec<usize> = model.task_rows.iter().map(|r| r.index()).collect();
    assert_eq!(rows, spec_rows, "typed task rows in the spec's order");
    let names: Vec<&str> = info.task_rows.iter().map(|r| r.name()).collect();
    let spec_names: Vec<&str> = model.task_rows.iter().map(|r| r.name()).collect();
    assert_eq!(names, spec_names);
    assert_eq!(info.real_index.to_vec(), model.real_chain_indices());
    assert_eq!(
        myarm::RELATIVE_PIVOT_TOLERANCE,
        vjoint_kernel::RELATIVE_PIVOT_TOLERANCE
    );
    // The virtual gains by chain index hold each virtual joint's spec values, 0 elsewhere.
    for (i, v) in model.virtual_joints.iter().enumerate() {
        let k = model.virtual_chain_indices()[i];
        assert_eq!(info.virtual_stiffness[k], v.stiffness);
        assert_eq!(info.virtual_damping[k], v.damping);
        assert!(info.is_virtual[k]);
    }
    for &k in &model.real_chain_indices() {
        assert_eq!(
            (info.virtual_stiffness[k], info.virtual_damping[k]),
            (0.0, 0.0)
        );
    }
}

/// The builder emits the control step for a user's arm too: `Myarm` overrides the `Robot`
/// methods `VirtualOsc` and `PlainOsc` call, and the step's Lambda and mass diagonal equal the
/// Lambda and mass-matrix kernels (two routes through the same factors' inputs).
#[test]
fn the_generated_step_is_provided_and_matches_the_kernels() {
    use vjoint_kernel::{OscStepInput, Robot};
    let robot = myarm::Myarm;
    let q = [0.3, 0.4, 1.0];
    let pose = myarm::pose(&q);
    let input = OscStepInput {
        q,
        qd: [0.1; myarm::DOF],
        q_virtual: [0.0; myarm::DOF],
        gamma0: [0.0; myarm::DOF],
        position: [pose[0][3], pose[1][3], pose[2][3]],
        rotation: [
            [pose[0][0], pose[0][1], pose[0][2]],
            [pose[1][0], pose[1][1], pose[1][2]],
            [pose[2][0], pose[2][1], pose[2][2]],
        ],
        velocity: [0.0; myarm::TASK_DIM],
        acceleration: [0.0; myarm::TASK_DIM],
        force: [0.0; myarm::TASK_DIM],
        kp: [400.0; myarm::TASK_DIM],
        kv: [40.0; myarm::TASK_DIM],
        motion: [true; myarm::TASK_DIM],
        virtual_weight: [1.0; myarm::DOF],
        rotation_only: [false; myarm::DOF],
        pivot_tolerance: vjoint_kernel::RELATIVE_PIVOT_TOLERANCE,
    };
    let out = robot
        .virtual_osc_step(&input)
        .expect("the builder emits the step")
        .expect("generic configuration");
    let lambda = myarm::operational_space_inertia(&q).unwrap();
    close("Lambda", &out.lambda.concat(), &lambda.concat());
    let m = myarm::mass_matrix(&q);
    let diag: Vec<f64> = (0..myarm::DOF).map(|k| m[k][k]).collect();
    close("mass diagonal", &out.mass_diagonal, &diag);
    assert_eq!(out.error, [0.0; myarm::TASK_DIM], "the target is the pose");
}

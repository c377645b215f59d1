//! The two builds of every generated kernel and step (`vjoint_kernel::dispatch`: the target's
//! baseline and AVX2 with FMA, picked at run time) give the same bits: every kernel, the fused
//! `dynamics_terms`, both control steps and the batch kernels of every shipped arm, over random
//! states, singular ones and non-finite inputs, once on the path the CPU picks and once with
//! `set_baseline_only(true)`. Outputs are compared through `{:?}`, which writes every `f64` so
//! that it reads back to the same bits (signed zeros included).
//!
//! One test in its own binary: the switch is process-wide.

use vjoint_generated::{panda, panda_plain, planar2, puma560, puma560_plain, ur5e, ur5e_plain};
use vjoint_kernel::{OscStepInput, Robot, dispatch};
use vjoint_test_support::Rng;

fn vector<const K: usize>(rng: &mut Rng, scale: f64) -> [f64; K] {
    core::array::from_fn(|_| rng.range(-scale, scale))
}

/// Everything one robot computes at `STATES` random states (and a few faulty ones), as text.
fn outputs<const N: usize, const D: usize, const M: usize>(
    robot: &impl Robot<N, D, M>,
    seed: u64,
) -> Vec<String> {
    const STATES: usize = 40;
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    for s in 0..STATES {
        let mut q: [f64; N] = vector(&mut rng, 2.5);
        let (qd, qdd, tau): ([f64; D], [f64; D], [f64; D]) = (
            vector(&mut rng, 1.0),
            vector(&mut rng, 2.0),
            vector(&mut rng, 20.0),
        );
        match s {
            // A straight elbow and wrist on most arms: pivots near zero.
            0 => q = [0.0; N],
            1 => q[0] = f64::NAN,
            _ => {}
        }
        out.push(format!("{:?}", robot.pose(&q)));
        out.push(format!("{:?}", robot.jacobian(&q)));
        out.push(format!("{:?}", robot.mass_matrix(&q)));
        out.push(format!("{:?}", robot.gravity(&q)));
        out.push(format!("{:?}", robot.bias(&q, &qd)));
        out.push(format!("{:?}", robot.jdot_qdot(&q, &qd)));
        out.push(format!("{:?}", robot.operational_space_inertia(&q)));
        out.push(format!("{:?}", robot.dynamics_terms(&q, &qd)));
        out.push(format!("{:?}", robot.inverse_dynamics(&q, &qd, &qdd)));
        out.push(format!("{:?}", robot.mass_matrix_inverse(&q)));
        out.push(format!("{:?}", robot.forward_dynamics(&q, &qd, &tau)));
        let pose = robot.pose(&q);
        let input = OscStepInput::<N, D, M> {
            q,
            qd,
            q_virtual: vector(&mut rng, 0.1),
            gamma0: vector(&mut rng, 1.0),
            position: [pose[0][3] + 0.01, pose[1][3] - 0.02, pose[2][3]],
            rotation: [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            velocity: vector(&mut rng, 0.1),
            acceleration: vector(&mut rng, 0.1),
            force: vector(&mut rng, 1.0),
            kp: [100.0; M],
            kv: [20.0; M],
            motion: [true; M],
            virtual_weight: [1.0; D],
            rotation_only: [false; D],
            pivot_tolerance: 1e-10,
        };
        out.push(format!("{:?}", robot.virtual_osc_step(&input)));
        let plain = OscStepInput::<N, N, M> {
            q,
            qd: vector(&mut rng, 1.0),
            q_virtual: [0.0; N],
            gamma0: vector(&mut rng, 1.0),
            position: input.position,
            rotation: input.rotation,
            velocity: input.velocity,
            acceleration: input.acceleration,
            force: input.force,
            kp: input.kp,
            kv: input.kv,
            motion: input.motion,
            virtual_weight: [1.0; N],
            rotation_only: [false; N],
            pivot_tolerance: input.pivot_tolerance,
        };
        out.push(format!("{:?}", robot.plain_osc_step(&plain)));
    }
    out
}

/// The batch kernels of a module of `BATCH_ROBOTS` over 43 states (a remainder), as text.
macro_rules! batch_outputs {
    ($m:ident, $seed:expr) => {{
        use $m::{DOF, N_REAL, TASK_DIM};
        let mut rng = Rng::new($seed);
        let n = 43;
        let mut q: Vec<[f64; N_REAL]> = (0..n).map(|_| vector(&mut rng, 2.5)).collect();
        let qd: Vec<[f64; DOF]> = (0..n).map(|_| vector(&mut rng, 1.0)).collect();
        let tau: Vec<[f64; DOF]> = (0..n).map(|_| vector(&mut rng, 20.0)).collect();
        q[2] = [0.0; N_REAL];
        q[6][1] = f64::INFINITY;
        let mut mass = vec![[[0.0; DOF]; DOF]; n];
        $m::mass_matrix_batch(&q, &mut mass);
        let mut gravity = vec![[0.0; DOF]; n];
        $m::gravity_batch(&q, &mut gravity);
        let mut id = vec![[0.0; DOF]; n];
        $m::inverse_dynamics_batch(&q, &qd, &tau, &mut id);
        let mut minv = vec![Ok([[0.0; DOF]; DOF]); n];
        $m::mass_matrix_inverse_batch(&q, &mut minv);
        let mut fd = vec![Ok([0.0; DOF]); n];
        $m::forward_dynamics_batch(&q, &qd, &tau, &mut fd);
        let mut lambda = vec![Ok([[0.0; TASK_DIM]; TASK_DIM]); n];
        $m::operational_space_inertia_batch(&q, &mut lambda);
        vec![
            format!("{mass:?}"),
            format!("{gravity:?}"),
            format!("{id:?}"),
            format!("{minv:?}"),
            format!("{fd:?}"),
            format!("{lambda:?}"),
        ]
    }};
}

/// Every output of every shipped robot, labelled.
fn everything() -> Vec<(&'static str, Vec<String>)> {
    vec![
        ("puma560", outputs(&puma560::Puma560, 1)),
        ("puma560_plain", outputs(&puma560_plain::Puma560Plain, 2)),
        ("planar2", outputs(&planar2::Planar2, 3)),
        ("ur5e", outputs(&ur5e::Ur5e, 4)),
        ("ur5e_plain", outputs(&ur5e_plain::Ur5ePlain, 5)),
        ("panda", outputs(&panda::Panda, 6)),
        ("panda_plain", outputs(&panda_plain::PandaPlain, 7)),
        ("puma560 batch", batch_outputs!(puma560, 8)),
        ("puma560_plain batch", batch_outputs!(puma560_plain, 9)),
    ]
}

#[test]
fn the_avx2_and_the_baseline_builds_give_the_same_bits() {
    // The detection agrees with std's, an independent route to the same `cpuid` bits.
    #[cfg(target_arch = "x86_64")]
    let cpu_has_avx2 =
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    let cpu_has_avx2 = false;
    assert_eq!(dispatch::uses_avx2(), cpu_has_avx2);
    if !cpu_has_avx2 {
        eprintln!("this CPU has no AVX2 and FMA: both runs take the baseline build");
    }
    let picked = everything();
    dispatch::set_baseline_only(true);
    assert!(!dispatch::uses_avx2());
    let baseline = everything();
    dispatch::set_baseline_only(false);
    assert_eq!(dispatch::uses_avx2(), cpu_has_avx2);
    let mut compared = 0;
    for ((robot, a), (_, b)) in picked.iter().zip(&baseline) {
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                x == y,
                "{robot}, output {i}: the two builds differ\n{x}\n{y}"
            );
            compared += 1;
        }
    }
    // The faulty states did reach the comparison (errors are outputs too).
    assert!(
        picked
            .iter()
            .any(|(_, o)| o.iter().any(|s| s.contains("NonFiniteInput")))
    );
    eprintln!("{compared} outputs equal on both builds (AVX2 taken: {cpu_has_avx2})");
}

//! The generated batch kernels (`<kernel>_lanes`, `<kernel>_batch`) against the one-state
//! kernels, bit for bit: the lane kernels are the same expressions in the same order on each
//! lane, so every output must have the same bits (not merely agree to a tolerance), over many
//! random states of every shipped arm that has them (`vjoint_generated::BATCH_ROBOTS`: the
//! PUMA 560 with and without virtual joints), with slices whose length is not a multiple of
//! the lane count (the remainder), non-finite inputs in some lanes and singular configurations
//! (the rank test of Lambda failing in one lane, not in the others).

use vjoint_generated::{puma560, puma560_plain};
use vjoint_kernel::KernelError;
use vjoint_kernel::lanes::{LANES, Lanes, gather, lane, lane_matrix};
use vjoint_test_support::Rng;
use vjoint_test_support::puma::singular_configurations;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn states<const K: usize>(rng: &mut Rng, n: usize, scale: f64) -> Vec<[f64; K]> {
    (0..n)
        .map(|_| core::array::from_fn(|_| rng.range(-scale, scale)))
        .collect()
}

/// Every batch kernel of one robot module against its one-state kernels.
macro_rules! check_module {
    ($m:ident, $seed:expr, $extra:expr) => {{
        use $m::{DOF, N_REAL, TASK_DIM};
        let mut rng = Rng::new($seed);
        // 203 states: not a multiple of any lane count (the remainder path runs).
        let mut q: Vec<[f64; N_REAL]> = states(&mut rng, 203, 2.5);
        let extra: Vec<[f64; N_REAL]> = $extra;
        q.extend(extra);
        let n = q.len();
        let qd: Vec<[f64; DOF]> = states(&mut rng, n, 1.0);
        let qdd: Vec<[f64; DOF]> = states(&mut rng, n, 2.0);
        let tau: Vec<[f64; DOF]> = states(&mut rng, n, 20.0);
        // Non-finite inputs in a few states (each lane reports its own fault).
        let (mut q, mut qd, mut tau) = (q, qd, tau);
        q[5][0] = f64::NAN;
        qd[9][DOF - 1] = f64::INFINITY;
        tau[14][0] = f64::NEG_INFINITY;

        let mut mass = vec![[[0.0; DOF]; DOF]; n];
        assert_eq!($m::mass_matrix_batch(&q, &mut mass), n);
        let mut gravity = vec![[0.0; DOF]; n];
        assert_eq!($m::gravity_batch(&q, &mut gravity), n);
        let mut id = vec![[0.0; DOF]; n];
        assert_eq!($m::inverse_dynamics_batch(&q, &qd, &qdd, &mut id), n);
        let mut minv = vec![Ok([[0.0; DOF]; DOF]); n];
        assert_eq!($m::mass_matrix_inverse_batch(&q, &mut minv), n);
        let mut fd = vec![Ok([0.0; DOF]); n];
        assert_eq!($m::forward_dynamics_batch(&q, &qd, &tau, &mut fd), n);
        let mut lambda = vec![Ok([[0.0; TASK_DIM]; TASK_DIM]); n];
        assert_eq!($m::operational_space_inertia_batch(&q, &mut lambda), n);
        let mut faults = 0;
        for i in 0..n {
            let same = |a: &[f64], b: &[f64], what: &str| {
                assert_eq!(bits(a), bits(b), "{} state {i}: {what}", stringify!($m));
            };
            same(&mass[i].concat(), &$m::mass_matrix(&q[i]).concat(), "M");
            same(&gravity[i], &$m::gravity(&q[i]), "g");
            same(&id[i], &$m::inverse_dynamics(&q[i], &qd[i], &qdd[i]), "ID");
            let results = [
                (
                    minv[i].map(|m| m.concat()),
                    $m::mass_matrix_inverse(&q[i]).map(|m| m.concat()),
                    "M^-1",
                ),
                (
                    fd[i].map(|v| v.to_vec()),
                    $m::forward_dynamics(&q[i], &qd[i], &tau[i]).map(|v| v.to_vec()),
                    "FD",
                ),
                (
                    lambda[i].map(|m| m.concat()),
                    $m::operational_space_inertia(&q[i]).map(|m| m.concat()),
                    "Lambda",
                ),
            ];
            for (got, want, what) in results {
                match (got, want) {
                    (Ok(a), Ok(b)) => same(&a, &b, what),
                    (a, b) => {
                        faults += 1;
                        assert_eq!(
                            a.err(),
                            b.err(),
                            "{} state {i}: {what} fault",
                            stringify!($m)
                        );
                    }
                }
            }
        }
        assert!(faults >= 3, "the non-finite states fault");
        // Straight through the lane kernels, states 4..8 (the NaN of state 5 in lane 1).
        let q4: [Lanes; N_REAL] = gather(&q[4..4 + LANES]);
        let qd4: [Lanes; DOF] = gather(&qd[4..4 + LANES]);
        let tau4: [Lanes; DOF] = gather(&tau[4..4 + LANES]);
        let m4 = $m::mass_matrix_lanes(&q4);
        let (fd4, st4) = $m::forward_dynamics_lanes(&q4, &qd4, &tau4);
        let (lam4, _) = $m::operational_space_inertia_lanes(&q4);
        for l in 0..LANES {
            same_bits(&lane_matrix(&m4, l).concat(), &mass[4 + l].concat());
            match (st4[l], fd[4 + l]) {
                (Ok(()), Ok(v)) => same_bits(&lane(&fd4, l), &v),
                (Err(a), Err(b)) => assert_eq!(a, b),
                (a, b) => panic!("lane {l}: status {a:?} against {b:?}"),
            }
            if let Ok(want) = lambda[4 + l] {
                same_bits(&lane_matrix(&lam4, l).concat(), &want.concat());
            }
        }
        assert!(st4[1].is_err(), "state 5's NaN faults in lane 1");
        faults
    }};
}

fn same_bits(a: &[f64], b: &[f64]) {
    assert_eq!(bits(a), bits(b));
}

#[test]
fn puma560_batches_equal_the_one_state_kernels_bit_for_bit() {
    let singular: Vec<[f64; 6]> = singular_configurations().iter().map(|s| s.q).collect();
    let faults = check_module!(puma560_plain, 31, singular.clone());
    // The singular configurations: Lambda's rank test fails in their lanes.
    assert!(faults >= 3 + singular.len().min(4));
    check_module!(puma560, 32, singular);
}

#[test]
fn a_failing_lane_does_not_touch_the_others() {
    use puma560_plain::{N_REAL, forward_dynamics, forward_dynamics_lanes};
    let mut rng = Rng::new(38);
    let mut q: Vec<[f64; N_REAL]> = states(&mut rng, 4, 2.5);
    q[2][3] = f64::NAN;
    let qd: Vec<[f64; 6]> = states(&mut rng, 4, 1.0);
    let tau: Vec<[f64; 6]> = states(&mut rng, 4, 20.0);
    let (out, status) = forward_dynamics_lanes(&gather(&q), &gather(&qd), &gather(&tau));
    assert_eq!(status[2], Err(KernelError::NonFiniteInput));
    for l in [0, 1, 3] {
        assert_eq!(status[l], Ok(()));
        let want = forward_dynamics(&q[l], &qd[l], &tau[l]).unwrap();
        same_bits(&lane(&out, l), &want);
    }
    // Short and mismatched slices: the shortest length is written, nothing panics.
    let mut short = vec![Ok([0.0; 6]); 3];
    assert_eq!(
        puma560_plain::forward_dynamics_batch(&q, &qd[..2], &tau, &mut short),
        2
    );
}

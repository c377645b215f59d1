//! `VirtualOscConfig::virtual_weight` and `VirtualOscConfig::rotation_only` against a second
//! route: the same controller, unweighted and without rotation-only joints, on a robot whose
//! kernels ARE the weighted (or re-placed) model, built here by wrapping the generated
//! kernels. The first route runs the robot's generated step (which takes the weights and
//! flags as inputs), the second the runtime's algebra on the wrapped kernels (the wrapper has
//! no generated step), so the two agree to rounding when the config
//! fields mean what their docs say: a weight `w` is a virtual joint `w` times as heavy, as
//! stiff and as damped; a rotation-only joint is one whose Jacobian column has no position rows.

use vjoint_generated::puma560::Puma560;
use vjoint_generated::ur5e::Ur5e;
use vjoint_runtime::{
    ArmState, Controller, KernelError, Robot, RobotInfo, TaskTarget, VirtualOsc, VirtualOscConfig,
};

/// `(J M^-1 J^T)^-1` by Gauss-Jordan with partial pivoting (the test's own algebra).
fn lambda<const D: usize, const M: usize>(
    j: &[[f64; D]; M],
    m: &[[f64; D]; D],
) -> Result<[[f64; M]; M], KernelError> {
    fn invert(a: Vec<Vec<f64>>) -> Option<Vec<Vec<f64>>> {
        let n = a.len();
        let mut aug: Vec<Vec<f64>> = a
            .into_iter()
            .enumerate()
            .map(|(i, mut row)| {
                row.extend((0..n).map(|k| if k == i { 1.0 } else { 0.0 }));
                row
            })
            .collect();
        for c in 0..n {
            let p = (c..n).max_by(|&x, &y| aug[x][c].abs().total_cmp(&aug[y][c].abs()))?;
            aug.swap(c, p);
            let pivot = aug[c][c];
            if pivot.abs() < 1e-300 {
                return None;
            }
            for x in aug[c].iter_mut() {
                *x /= pivot;
            }
            for r in 0..n {
                if r != c {
                    let f = aug[r][c];
                    let pivot_row = aug[c].clone();
                    for (x, p) in aug[r].iter_mut().zip(pivot_row) {
                        *x -= f * p;
                    }
                }
            }
        }
        Some(aug.into_iter().map(|row| row[n..].to_vec()).collect())
    }
    let minv = invert(m.iter().map(|r| r.to_vec()).collect())
        .ok_or(KernelError::NotPositiveDefinite { index: 0 })?;
    let mut a = vec![vec![0.0; M]; M];
    for r in 0..M {
        for c in 0..M {
            for k in 0..D {
                for l in 0..D {
                    a[r][c] += j[r][k] * minv[k][l] * j[c][l];
                }
            }
        }
    }
    let inv = invert(a).ok_or(KernelError::RankDeficient { row: 0 })?;
    Ok(core::array::from_fn(|r| {
        core::array::from_fn(|c| inv[r][c])
    }))
}

/// The kernels of `inner` with the virtual joints' own mass-matrix entries and their `V_0`
/// stiffness and damping times `weight`, and the position rows of the `through_point`
/// columns of the Jacobian zero.
struct Reweighted<'a, R, const N: usize, const D: usize, const M: usize> {
    inner: &'a R,
    info: RobotInfo<N, D, M>,
    weight: [f64; D],
    through_point: [bool; D],
}

impl<'a, R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>
    Reweighted<'a, R, N, D, M>
{
    fn new(inner: &'a R, weight: [f64; D], through_point: [bool; D]) -> Self {
        let mut info = *inner.info();
        for (k, w) in weight.iter().enumerate() {
            info.virtual_stiffness[k] *= w;
            info.virtual_damping[k] *= w;
        }
        Reweighted {
            inner,
            info,
            weight,
            through_point,
        }
    }
}

impl<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize> Robot<N, D, M>
    for Reweighted<'_, R, N, D, M>
{
    fn info(&self) -> &RobotInfo<N, D, M> {
        &self.info
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        self.inner.pose(q)
    }
    fn jacobian(&self, q: &[f64; N]) -> [[f64; D]; M] {
        let mut j = self.inner.jacobian(q);
        for (row, r) in j.iter_mut().zip(self.info.task_rows.iter()) {
            if r.index() < 3 {
                for (x, &t) in row.iter_mut().zip(self.through_point.iter()) {
                    if t {
                        *x = 0.0;
                    }
                }
            }
        }
        j
    }
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; D]; D] {
        let mut m = self.inner.mass_matrix(q);
        for (k, row) in m.iter_mut().enumerate() {
            row[k] *= self.weight[k];
        }
        m
    }
    fn gravity(&self, q: &[f64; N]) -> [f64; D] {
        self.inner.gravity(q)
    }
    fn bias(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; D] {
        self.inner.bias(q, qd)
    }
    fn jdot_qdot(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; M] {
        self.inner.jdot_qdot(q, qd)
    }
    fn operational_space_inertia(&self, q: &[f64; N]) -> Result<[[f64; M]; M], KernelError> {
        lambda(&self.jacobian(q), &self.mass_matrix(q))
    }
}

/// 200 steps of `a` on `ra` and `b` on `rb` from `q` at rest towards a target 2 cm and
/// 20 mrad off, the arm's state advanced by the same fixed increments for both (the
/// controllers see the same states): the largest difference of the commands and of the
/// virtual states, relative to their size.
fn compare<R1, R2, const N: usize, const D: usize, const M: usize>(
    a: (&R1, &VirtualOsc<N, D, M>),
    b: (&R2, &VirtualOsc<N, D, M>),
    q: [f64; N],
) -> (f64, f64)
where
    R1: Robot<N, D, M>,
    R2: Robot<N, D, M>,
{
    let (mut wa, mut wb) = (a.1.workspace(), b.1.workspace());
    let mut target = TaskTarget::hold(&a.0.pose(&q));
    target.position[0] += 0.02;
    target.position[2] -= 0.01;
    target.rotation =
        vjoint_test_support::pose::displace(&a.0.pose(&q), [0.0; 3], [0.02, 0.0, -0.01]).1;
    let (mut worst_tau, mut worst_qv, mut scale_tau, mut scale_qv) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut state = ArmState::at_rest(q);
    for k in 0..200 {
        let oa = a.1.step(a.0, &mut wa, &state, &target);
        let ob = b.1.step(b.0, &mut wb, &state, &target);
        assert!(oa.fault.is_none() && ob.fault.is_none(), "step {k}");
        for (x, y) in oa.command.iter().zip(ob.command.iter()) {
            worst_tau = worst_tau.max((x - y).abs());
            scale_tau = scale_tau.max(x.abs());
        }
        for (x, y) in wa.virtual_state.q.iter().zip(wb.virtual_state.q.iter()) {
            worst_qv = worst_qv.max((x - y).abs());
            scale_qv = scale_qv.max(x.abs());
        }
        for (i, (qi, qdi)) in state.q.iter_mut().zip(state.qd.iter_mut()).enumerate() {
            *qdi = 0.05 * ((k + i) as f64 * 0.1).sin();
            *qi += 1e-3 * *qdi;
        }
    }
    assert!(
        scale_tau > 0.0 && scale_qv > 0.0,
        "the comparison moved nothing"
    );
    (worst_tau / scale_tau, worst_qv / scale_qv)
}

/// A weight is a heavier, stiffer, more damped virtual joint: the PUMA's position joints
/// weighted 50 (its wrist joint 3) near the elbow and wrist singularities, against the
/// unweighted controller on the reweighted kernels.
#[test]
fn a_weight_is_a_heavier_stiffer_virtual_joint() {
    let robot = Puma560;
    let info = *robot.info();
    let weight: [f64; 10] = core::array::from_fn(|k| {
        if !info.is_virtual[k] {
            1.0
        } else if vjoint_runtime::rotational_virtual_joints(&robot)[k] {
            3.0
        } else {
            50.0
        }
    });
    assert!(weight.contains(&50.0) && weight.contains(&3.0));
    let mut weighted = VirtualOscConfig::new(&robot, 1600.0, 80.0, 1e-3);
    weighted.virtual_weight = weight;
    let twin = Reweighted::new(&robot, weight, [false; 10]);
    let plain = VirtualOscConfig::new(&twin, 1600.0, 80.0, 1e-3);
    assert_eq!(plain.virtual_weight, [1.0; 10]);
    assert_eq!(weighted.rotation_only, plain.rotation_only);
    for q in [
        [0.1, -0.4, 1.5, 0.2, 0.05, 0.3],
        [0.3, 0.2, -0.05, 0.4, 0.8, -0.2],
    ] {
        let (tau, qv) = compare(
            (&robot, &VirtualOsc { config: weighted }),
            (&twin, &VirtualOsc { config: plain }),
            q,
        );
        assert!(tau < 1e-9 && qv < 1e-9, "{q:?}: {tau:e} {qv:e}");
    }
    // The weight changes the step (the comparison can fail).
    let (tau, _) = compare(
        (&robot, &VirtualOsc { config: weighted }),
        (
            &robot,
            &VirtualOsc {
                config: VirtualOscConfig::new(&robot, 1600.0, 80.0, 1e-3),
            },
        ),
        [0.1, -0.4, 1.5, 0.2, 0.05, 0.3],
    );
    assert!(tau > 1e-3, "{tau:e}");
}

/// A rotation-only joint is a revolute joint about a parallel axis through the control point:
/// the UR5e's offset wrist joint, against the same controller without rotation-only joints on
/// kernels whose Jacobian has that column's position rows zero.
#[test]
fn a_rotation_only_joint_turns_about_the_control_point() {
    let robot = Ur5e;
    let config = VirtualOscConfig::new(&robot, 1600.0, 80.0, 1e-3);
    let offset = config.rotation_only;
    assert!(offset.iter().any(|&x| x), "the UR5e's v1 misses the flange");
    let twin = Reweighted::new(&robot, [1.0; 9], offset);
    let plain = VirtualOscConfig::new(&twin, 1600.0, 80.0, 1e-3);
    assert!(!plain.rotation_only.iter().any(|&x| x));
    let q = [0.2, -1.2, 1.4, -1.5, 0.02, 0.3];
    let (tau, qv) = compare(
        (&robot, &VirtualOsc { config }),
        (&twin, &VirtualOsc { config: plain }),
        q,
    );
    assert!(tau < 1e-9 && qv < 1e-9, "{tau:e} {qv:e}");
    // Without it, the offset column's position rows change the step.
    let mut off = config;
    off.rotation_only = [false; 9];
    let (tau, _) = compare(
        (&robot, &VirtualOsc { config }),
        (&robot, &VirtualOsc { config: off }),
        q,
    );
    assert!(tau > 1e-6, "{tau:e}");
}

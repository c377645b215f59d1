//! The kernels compiled from the imported URDF specs against independent routes:
//! - the faer reference on the same spec (placements walked as `origin * motion about axis`),
//!   1000 seeded configurations per arm, every kernel, 1e-12 relative to the largest entry;
//! - the committed specs are exactly what `vjoint import` writes for the URDF test data today;
//! - the PUMA 560 written as URDF against the shipped DH spec's compiled kernels
//!   (`vjoint_generated::puma560_plain`);
//! - the UR5 from URDF against the UR5 from its published DH table.

use vjoint_example_ur5 as arms;
use vjoint_kernel::Robot;
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_test_support::Rng;

const TOL: f64 = 1e-12;

fn robots_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots")
}

fn load(file: &str) -> Model {
    let p = robots_dir().join(file);
    vjoint_model::load(&p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .model
}

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

/// Largest entry difference relative to the largest entry of `want` (at least 1e-300).
fn rel(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs() / scale)
        .fold(0.0, f64::max)
}

/// Worst relative error per kernel.
#[derive(Default, Debug)]
struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    fn check(&mut self, what: &'static str, got: &[f64], want: &[f64], tol: f64, ctx: &str) {
        let err = rel(got, want);
        assert!(
            err <= tol,
            "{what}: relative error {err:e} at {ctx}\n got  {got:?}\n want {want:?}"
        );
        match self.0.iter_mut().find(|(w, _)| *w == what) {
            Some((_, e)) => *e = e.max(err),
            None => self.0.push((what, err)),
        }
    }
}

/// Every kernel of `robot` against the reference on `model` at 1000 seeded configurations.
fn sweep<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &Model,
    seed: u64,
) -> Worst {
    assert_eq!((model.n_real(), model.dof(), model.task_dim()), (N, D, M));
    let mut rng = Rng::new(seed);
    let mut worst = Worst::default();
    for _ in 0..1000 {
        let q: [f64; N] = std::array::from_fn(|i| match model.joints[i].kind {
            vjoint_model::JointKind::Revolute => rng.range(-3.2, 3.2),
            vjoint_model::JointKind::Prismatic => rng.range(-0.2, 0.2),
        });
        let qd: [f64; D] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("{} q = {q:?}", model.name);
        let qa = model.augment(&q, 0.0);
        let rows = |m: &faer::Mat<f64>| reference::to_rows(m).concat();
        worst.check(
            "pose",
            &flat(&robot.pose(&q)),
            &rows(&reference::pose(model, &qa)),
            TOL,
            &ctx,
        );
        worst.check(
            "jacobian",
            &flat(&robot.jacobian(&q)),
            &rows(&reference::task_jacobian(model, &qa)),
            TOL,
            &ctx,
        );
        worst.check(
            "mass_matrix",
            &flat(&robot.mass_matrix(&q)),
            &rows(&reference::mass_matrix(model, &qa)),
            TOL,
            &ctx,
        );
        worst.check(
            "gravity",
            &robot.gravity(&q),
            &reference::gravity_torques(model, &qa),
            TOL,
            &ctx,
        );
        worst.check(
            "bias",
            &robot.bias(&q, &qd),
            &reference::bias_torques(model, &qa, &qd),
            TOL,
            &ctx,
        );
        worst.check(
            "jdot_qdot",
            &robot.jdot_qdot(&q, &qd),
            &reference::jdot_qdot(model, &qa, &qd),
            TOL,
            &ctx,
        );
        // Lambda inverts A = J M^-1 J^T: only determined to about cond(A) eps by any
        // implementation, so the bound is max(1e-12, 100 cond(A) eps).
        match (
            robot.operational_space_inertia(&q),
            reference::lambda(model, &qa),
        ) {
            (Ok(l), Ok(r)) => {
                let jr = reference::task_jacobian(model, &qa);
                let minv =
                    reference::spd_inverse(&reference::mass_matrix(model, &qa)).expect("M is SPD");
                let a = &jr * &minv * jr.transpose();
                let norm = |m: &faer::Mat<f64>| {
                    (0..m.nrows())
                        .map(|i| (0..m.ncols()).map(|j| m[(i, j)].abs()).sum::<f64>())
                        .fold(0.0, f64::max)
                };
                let tol = TOL.max(100.0 * norm(&a) * norm(&r) * f64::EPSILON);
                worst.check("lambda", &flat(&l), &rows(&r), tol, &ctx);
            }
            (Err(_), Err(_)) => {}
            (g, r) => panic!("Lambda: generated {g:?} but reference {r:?} at {ctx}"),
        }
    }
    println!("{}: {:?}", model.name, worst.0);
    worst
}

#[test]
fn ur5_kernels_match_the_reference() {
    sweep(&arms::ur5::Ur5, &load("ur5.toml"), 0x5eed_0005);
}

#[test]
fn puma560_urdf_kernels_match_the_reference() {
    sweep(
        &arms::puma560_urdf::Puma560Urdf,
        &load("puma560_urdf.toml"),
        0x5eed_0560,
    );
}

#[test]
fn scara_kernels_match_the_reference() {
    sweep(&arms::scara_600::Scara600, &load("scara.toml"), 0x5eed_0600);
}

#[test]
fn arm_gripper_kernels_match_the_reference() {
    sweep(
        &arms::arm_gripper::ArmGripper,
        &load("arm_gripper.toml"),
        0x5eed_0a9e,
    );
}

#[test]
fn skew6_kernels_match_the_reference() {
    sweep(&arms::skew6::Skew6, &load("skew6.toml"), 0x5eed_0006);
}

#[test]
fn ur5_dh_kernels_match_the_reference() {
    sweep(&arms::ur5_dh::Ur5Dh, &load("ur5_dh.toml"), 0x5eed_00d5);
}

/// The committed specs are what the importer writes for the URDF test data, byte for byte.
#[test]
fn committed_specs_are_fresh_imports() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../urdf/tests/data");
    for (urdf, tip, name, spec) in [
        ("ur5_robot.urdf", Some("tool0"), None, "ur5.toml"),
        (
            "puma560.urdf",
            None,
            Some("puma560_urdf"),
            "puma560_urdf.toml",
        ),
        ("scara.urdf", None, None, "scara.toml"),
        ("arm_gripper.urdf", Some("tcp"), None, "arm_gripper.toml"),
        ("skew6.urdf", None, None, "skew6.toml"),
    ] {
        let text = std::fs::read_to_string(data.join(urdf)).unwrap();
        let opts = vjoint_urdf::ImportOptions {
            base: None,
            tip: tip.map(str::to_string),
            name: name.map(str::to_string),
        };
        let imported = vjoint_urdf::import(&text, urdf, &opts).unwrap_or_else(|e| panic!("{e}"));
        let committed = std::fs::read_to_string(robots_dir().join(spec)).unwrap();
        assert_eq!(
            imported.spec_toml, committed,
            "{spec} is stale: re-run `vjoint import` (robots/README.md)"
        );
    }
}

/// The PUMA 560 as URDF (compiled here) and as the shipped modified-DH spec (compiled in
/// `vjoint-generated`): the same arm, so the same kernels, except that URDF has no rotor
/// inertia (the DH spec's `rotor_inertia` sits on M's diagonal only) and link 1's
/// ixx = iyy = 0.175, which cannot show: link 1 only turns about z.
#[test]
fn puma560_as_urdf_and_as_dh_table_give_the_same_kernels() {
    use vjoint_generated::puma560_plain as dh;
    let urdf = arms::puma560_urdf::Puma560Urdf;
    let dh_model = vjoint_model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../generated/robots/puma560_plain.toml"
    ))
    .unwrap()
    .model;
    let rotor: Vec<f64> = dh_model.joints.iter().map(|j| j.rotor_inertia).collect();
    let mut rng = Rng::new(0x0dd_5eed);
    let mut worst = Worst::default();
    for _ in 0..1000 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; 6] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("q = {q:?}");
        worst.check(
            "pose",
            &flat(&urdf.pose(&q)),
            &flat(&dh::Puma560Plain.pose(&q)),
            TOL,
            &ctx,
        );
        worst.check(
            "jacobian",
            &flat(&urdf.jacobian(&q)),
            &flat(&dh::Puma560Plain.jacobian(&q)),
            TOL,
            &ctx,
        );
        let mut m_dh = dh::Puma560Plain.mass_matrix(&q);
        for (i, r) in rotor.iter().enumerate() {
            m_dh[i][i] -= r;
        }
        worst.check(
            "mass_matrix",
            &flat(&urdf.mass_matrix(&q)),
            &flat(&m_dh),
            TOL,
            &ctx,
        );
        worst.check(
            "gravity",
            &urdf.gravity(&q),
            &dh::Puma560Plain.gravity(&q),
            TOL,
            &ctx,
        );
        // b has no rotor term (the rotor inertia only multiplies qdd).
        worst.check(
            "bias",
            &urdf.bias(&q, &qd),
            &dh::Puma560Plain.bias(&q, &qd),
            TOL,
            &ctx,
        );
        worst.check(
            "jdot_qdot",
            &urdf.jdot_qdot(&q, &qd),
            &dh::Puma560Plain.jdot_qdot(&q, &qd),
            TOL,
            &ctx,
        );
    }
    println!("puma560 URDF vs DH: {:?}", worst.0);
}

/// The UR5 imported from URDF and written from its published DH table: the same arm, up to
/// the URDF's pi/2 written as 1.57079632679 (5e-12 off) and the DH spec's inertias rounded to
/// 12 decimals, so they agree to 1e-9, not to rounding (worst seen: bias 1.1e-10).
#[test]
fn ur5_as_urdf_and_as_dh_table_agree() {
    let (u, d) = (arms::ur5::Ur5, arms::ur5_dh::Ur5Dh);
    let mut rng = Rng::new(0x0005_5eed_00d5);
    let mut worst = Worst::default();
    for _ in 0..1000 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; 6] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("q = {q:?}");
        worst.check("pose", &flat(&u.pose(&q)), &flat(&d.pose(&q)), 1e-9, &ctx);
        worst.check(
            "jacobian",
            &flat(&u.jacobian(&q)),
            &flat(&d.jacobian(&q)),
            1e-9,
            &ctx,
        );
        worst.check(
            "mass_matrix",
            &flat(&u.mass_matrix(&q)),
            &flat(&d.mass_matrix(&q)),
            1e-9,
            &ctx,
        );
        worst.check("gravity", &u.gravity(&q), &d.gravity(&q), 1e-9, &ctx);
        worst.check("bias", &u.bias(&q, &qd), &d.bias(&q, &qd), 1e-9, &ctx);
    }
    println!("ur5 URDF vs DH: {:?}", worst.0);
}

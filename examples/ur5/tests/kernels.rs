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
use vjoint_test_support::kernels::{KernelValues, Worst, flat};
use vjoint_test_support::mat::norm_inf;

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

/// Every kernel of `robot` against the reference on `model` at 1000 seeded configurations.
fn sweep<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &Model,
    seed: u64,
) -> Worst {
    assert_eq!((model.n_real(), model.dof(), model.task_dim()), (N, D, M));
    let mut rng = Rng::new(seed);
    // Relative to the largest entry of the reference however small (at least 1e-300).
    let mut worst = Worst::relative_to(1e-300);
    for _ in 0..1000 {
        let q: [f64; N] = std::array::from_fn(|i| match model.joints[i].kind {
            vjoint_model::JointKind::Revolute => rng.range(-3.2, 3.2),
            vjoint_model::JointKind::Prismatic => rng.range(-0.2, 0.2),
        });
        let qd: [f64; D] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("{} q = {q:?}", model.name);
        let qa = model.augment(&q, 0.0);
        let rows = |m: &faer::Mat<f64>| reference::to_rows(m).concat();
        let want = KernelValues {
            pose: rows(&reference::pose(model, &qa)),
            jacobian: rows(&reference::task_jacobian(model, &qa)),
            mass_matrix: rows(&reference::mass_matrix(model, &qa)),
            gravity: reference::gravity_torques(model, &qa),
            bias: reference::bias_torques(model, &qa, &qd),
            jdot_qdot: reference::jdot_qdot(model, &qa, &qd),
        };
        worst.check_kernels(&KernelValues::of(robot, &q, &qd), &want, TOL, &ctx);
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
                let tol = TOL.max(100.0 * norm_inf(&a) * norm_inf(&r) * f64::EPSILON);
                worst.check("lambda", &flat(&l), &rows(&r), tol, &ctx);
            }
            (Err(_), Err(_)) => {}
            (g, r) => panic!("Lambda: generated {g:?} but reference {r:?} at {ctx}"),
        }
    }
    println!("{}: {:?}", model.name, worst.entries);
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
    let mut worst = Worst::relative_to(1e-300);
    for _ in 0..1000 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; 6] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("q = {q:?}");
        let mut want = KernelValues::of(&dh::Puma560Plain, &q, &qd);
        for (i, r) in rotor.iter().enumerate() {
            want.mass_matrix[i * 6 + i] -= r;
        }
        // b has no rotor term (the rotor inertia only multiplies qdd).
        worst.check_kernels(&KernelValues::of(&urdf, &q, &qd), &want, TOL, &ctx);
    }
    println!("puma560 URDF vs DH: {:?}", worst.entries);
}

/// The UR5 imported from URDF and written from its published DH table: the same arm, up to
/// the URDF's pi/2 written as 1.57079632679 (5e-12 off) and the DH spec's inertias rounded to
/// 12 decimals, so they agree to 1e-9, not to rounding (worst seen: bias 1.1e-10).
#[test]
fn ur5_as_urdf_and_as_dh_table_agree() {
    let (u, d) = (arms::ur5::Ur5, arms::ur5_dh::Ur5Dh);
    let mut rng = Rng::new(0x0005_5eed_00d5);
    let mut worst = Worst::relative_to(1e-300);
    for _ in 0..1000 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; 6] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let ctx = format!("q = {q:?}");
        let (got, want) = (KernelValues::of(&u, &q, &qd), KernelValues::of(&d, &q, &qd));
        worst.check("pose", &got.pose, &want.pose, 1e-9, &ctx);
        worst.check("jacobian", &got.jacobian, &want.jacobian, 1e-9, &ctx);
        worst.check(
            "mass_matrix",
            &got.mass_matrix,
            &want.mass_matrix,
            1e-9,
            &ctx,
        );
        worst.check("gravity", &got.gravity, &want.gravity, 1e-9, &ctx);
        worst.check("bias", &got.bias, &want.bias, 1e-9, &ctx);
    }
    println!("ur5 URDF vs DH: {:?}", worst.entries);
}

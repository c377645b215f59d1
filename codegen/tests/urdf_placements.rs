//! URDF-style placements through the symbolic stage: seeded random URDF-form specs (written as
//! TOML and validated, with virtual joints on random links and a control point with an
//! orientation), evaluated by the graph interpreter against the faer reference; the folding of
//! right angles (no multiplication by 0 or +-1 in the emitted code); and the operation counts of
//! the same arm written both ways.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;

use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_test_support::Rng;

/// A right angle (multiple of pi/2, as hand-written URDF has) or a general one.
fn angle(rng: &mut Rng, right: bool) -> f64 {
    if right {
        (rng.below(8) as f64 - 4.0) * FRAC_PI_2
    } else {
        rng.range(-3.0, 3.0)
    }
}

/// A signed frame axis, or (if `general`) any direction (not normalised: the loader does).
fn axis(rng: &mut Rng, general: bool) -> [f64; 3] {
    if general {
        return [
            rng.range(0.1, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ];
    }
    let mut a = [0.0; 3];
    a[rng.below(3)] = if rng.coin(0.5) { 1.0 } else { -1.0 };
    a
}

/// A random URDF-form spec: `right` = right angles and frame axes only.
fn random_spec(rng: &mut Rng, right: bool) -> String {
    let n = 2 + rng.below(6);
    let mut s = String::from("name = \"rnd\"\nplacement = \"urdf\"\n\n");
    for i in 0..n {
        let kind = if rng.unit() < 0.75 {
            "revolute"
        } else {
            "prismatic"
        };
        let xyz = rng.vec3(0.4);
        let rpy = [angle(rng, right), angle(rng, right), angle(rng, right)];
        let general = !right && rng.coin(0.5);
        let axis = axis(rng, general);
        let com = rng.vec3(0.2);
        let (d0, d1, d2) = (
            rng.range(0.01, 0.2),
            rng.range(0.01, 0.2),
            rng.range(0.01, 0.2),
        );
        let off = [
            rng.range(-0.01, 0.01),
            rng.range(-0.01, 0.01),
            rng.range(-0.01, 0.01),
        ];
        let _ = write!(
            s,
            "[[joints]]\nname = \"j{i}\"\nkind = \"{kind}\"\norigin = {{ xyz = {xyz:?}, rpy = {rpy:?} }}\naxis = {axis:?}\n\
             [joints.link]\nmass = {}\ncom = {com:?}\ninertia = {{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}\n\n",
            rng.range(0.2, 3.0),
            d0 + d1,
            d1 + d2,
            d0 + d2,
            off[0],
            off[1],
            off[2]
        );
    }
    for v in 0..rng.below(4) {
        let after = if rng.unit() < 0.25 {
            "base".to_string()
        } else {
            format!("j{}", rng.below(n))
        };
        let kind = if rng.coin(0.5) {
            "revolute"
        } else {
            "prismatic"
        };
        let general = rng.coin(0.5);
        let axis = axis(rng, general);
        let origin = rng.vec3(0.3);
        let _ = write!(
            s,
            "[[virtual_joints]]\nname = \"v{v}\"\nkind = \"{kind}\"\nafter = \"{after}\"\naxis = {axis:?}\norigin = {origin:?}\ninertia = 2.0\nstiffness = 10.0\n\n"
        );
    }
    let frame = if rng.unit() < 0.8 {
        format!("j{}", n - 1)
    } else {
        format!("j{}", rng.below(n))
    };
    let rpy = [angle(rng, right), angle(rng, right), angle(rng, right)];
    let _ = write!(
        s,
        "[control_point]\nframe = \"{frame}\"\noffset = {:?}\nrpy = {rpy:?}\n",
        rng.vec3(0.2)
    );
    s
}

fn close(what: &str, got: &[f64], want: &[f64], tol: f64, spec: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}[{i}]: generated {g} vs reference {w} (scale {scale})\n{spec}"
        );
    }
}

fn rows(m: &faer::Mat<f64>) -> Vec<f64> {
    reference::to_rows(m).concat()
}

fn check(model: &Model, spec: &str, rng: &mut Rng, samples: usize) {
    let k = Kernels::build(model);
    for _ in 0..samples {
        let q: Vec<f64> = (0..model.n_real()).map(|_| rng.range(-3.0, 3.0)).collect();
        let qd: Vec<f64> = (0..model.dof()).map(|_| rng.range(-2.0, 2.0)).collect();
        let qa = model.augment(&q, 0.0);
        let pose = k.eval_matrix(&k.pose, &q, &qd).concat();
        close(
            "pose",
            &pose,
            &rows(&reference::pose(model, &qa))[..12],
            1e-12,
            spec,
        );
        let j = k.eval_matrix(&k.jacobian, &q, &qd).concat();
        close(
            "jacobian",
            &j,
            &rows(&reference::task_jacobian(model, &qa)),
            1e-12,
            spec,
        );
        let m = k.eval_matrix(&k.mass, &q, &qd).concat();
        close(
            "mass",
            &m,
            &rows(&reference::mass_matrix(model, &qa)),
            1e-12,
            spec,
        );
        let g = k.eval_vector(&k.gravity, &q, &qd);
        close(
            "gravity",
            &g,
            &reference::gravity_torques(model, &qa),
            1e-12,
            spec,
        );
        let b = k.eval_vector(&k.bias, &q, &qd);
        close(
            "bias",
            &b,
            &reference::bias_torques(model, &qa, &qd),
            1e-11,
            spec,
        );
        let a = k.eval_vector(&k.jdot_qdot, &q, &qd);
        close(
            "jdot_qdot",
            &a,
            &reference::jdot_qdot(model, &qa, &qd),
            1e-11,
            spec,
        );
    }
}

#[test]
fn random_urdf_chains_match_the_reference() {
    let mut rng = Rng::new(0x00c0_ffee_1234_5678);
    for case in 0..60 {
        let spec = random_spec(&mut rng, case % 2 == 0);
        let model = vjoint_model::from_toml_str(&spec, "rnd.toml")
            .unwrap_or_else(|e| panic!("{e}\n{spec}"))
            .model;
        check(&model, &spec, &mut rng, 20);
    }
}

/// Right angles and frame axes fold to permutations and sign flips: the emitted code of such a
/// spec never multiplies by 0 or +-1.
#[test]
fn right_angles_fold_to_permutations() {
    let mut rng = Rng::new(0x0f01_d0f0_1d00_0001);
    for _ in 0..20 {
        let spec = random_spec(&mut rng, true);
        let model = vjoint_model::from_toml_str(&spec, "rnd.toml")
            .unwrap()
            .model;
        let src = vjoint_codegen::generate::generate(&model)
            .expect("generates")
            .source;
        for pat in [
            "* 0.0",
            "0.0 *",
            "* 1.0",
            "1.0 *",
            "* -1.0",
            "6.123233995736766e-17",
        ] {
            assert!(!src.contains(pat), "emitted {pat:?}\n{spec}\n{src}");
        }
    }
}

fn robot(path: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    vjoint_model::load(&p)
        .unwrap_or_else(|e| panic!("{e}"))
        .model
}

/// The PUMA 560 as modified-DH spec and as URDF (imported): the URDF form costs no more per
/// kinematic kernel (its M differs only by the rotor inertias, which cost nothing, and link 1's
/// unused ixx = iyy).
#[test]
fn the_same_arm_costs_the_same_both_ways() {
    let dh = Kernels::build(&robot("../generated/robots/puma560_plain.toml"));
    let urdf = Kernels::build(&robot("../examples/ur5/robots/puma560_urdf.toml"));
    for kernel in [
        Kernel::Pose,
        Kernel::Jacobian,
        Kernel::Gravity,
        Kernel::Bias,
        Kernel::JdotQdot,
    ] {
        let (d, u) = (dh.op_count(kernel), urdf.op_count(kernel));
        let total = |c: vjoint_codegen::expr::OpCount| c.add + c.mul + c.div;
        eprintln!(
            "puma560 {}: DH {} URDF {}",
            kernel.name(),
            total(d),
            total(u)
        );
        assert!(
            total(u) <= total(d),
            "{}: URDF {u:?} vs DH {d:?}",
            kernel.name()
        );
    }
}

/// The UR5 imported from URDF against the UR5 written from its published DH table (same
/// masses and inertias): operations per kernel after sharing. Measured (generator 0.1.0):
/// J 93 vs 76 (1.22x), M 187 vs 179 (1.04x); the URDF form keeps the file's pi/2 written as
/// 1.57079632679 exactly (it does not snap at 1e-12), which costs two angle offsets and a
/// general control-frame rotation in `pose`. Guards: M within the 1.15x, J within 1.25x.
#[test]
fn ur5_urdf_form_costs_about_the_dh_form() {
    let dh = Kernels::build(&robot("../examples/ur5/robots/ur5_dh.toml"));
    let urdf = Kernels::build(&robot("../examples/ur5/robots/ur5.toml"));
    let total = |c: vjoint_codegen::expr::OpCount| (c.add + c.mul + c.div) as f64;
    for kernel in Kernel::ALL {
        let (d, u) = (total(dh.op_count(kernel)), total(urdf.op_count(kernel)));
        eprintln!("ur5 {}: DH {d} URDF {u} ({:.3}x)", kernel.name(), u / d);
    }
    let ratio = |k: Kernel| total(urdf.op_count(k)) / total(dh.op_count(k));
    assert!(
        ratio(Kernel::MassMatrix) <= 1.15,
        "M: {}",
        ratio(Kernel::MassMatrix)
    );
    assert!(
        ratio(Kernel::Jacobian) <= 1.25,
        "J: {}",
        ratio(Kernel::Jacobian)
    );
}

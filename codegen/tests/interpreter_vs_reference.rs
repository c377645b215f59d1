//! The symbolic stage, evaluated by the graph interpreter, against the independent faer
//! reference: shipped robots and seeded random chains.

use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_test_support::{Rng, shipped::load};

fn close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}[{i}]: generated {g} vs reference {w} (scale {scale})"
        );
    }
}

fn rows(m: &faer::Mat<f64>) -> Vec<f64> {
    reference::to_rows(m).concat()
}

fn check_model(model: &Model, rng: &mut Rng, samples: usize) {
    let k = Kernels::build(model);
    let n = model.n_real();
    for _ in 0..samples {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
        let qd: Vec<f64> = (0..model.dof()).map(|_| rng.range(-2.0, 2.0)).collect();
        let qa = model.augment(&q, 0.0);
        let name = &model.name;
        let pose = k.eval_matrix(&k.pose, &q, &qd).concat();
        let want = rows(&reference::pose(model, &qa));
        close(&format!("{name} pose"), &pose, &want[..12], 1e-12);
        let j = k.eval_matrix(&k.jacobian, &q, &qd).concat();
        close(
            &format!("{name} jacobian"),
            &j,
            &rows(&reference::task_jacobian(model, &qa)),
            1e-12,
        );
        let m = k.eval_matrix(&k.mass, &q, &qd).concat();
        close(
            &format!("{name} mass"),
            &m,
            &rows(&reference::mass_matrix(model, &qa)),
            1e-12,
        );
        let gv = k.eval_vector(&k.gravity, &q, &qd);
        close(
            &format!("{name} gravity"),
            &gv,
            &reference::gravity_torques(model, &qa),
            1e-12,
        );
        let b = k.eval_vector(&k.bias, &q, &qd);
        close(
            &format!("{name} bias"),
            &b,
            &reference::bias_torques(model, &qa, &qd),
            1e-11,
        );
        let a = k.eval_vector(&k.jdot_qdot, &q, &qd);
        close(
            &format!("{name} jdot_qdot"),
            &a,
            &reference::jdot_qdot(model, &qa, &qd),
            1e-11,
        );
        if let Ok(l) = reference::lambda(model, &qa) {
            let lam = k.eval_matrix(&k.lambda, &q, &qd).concat();
            close(&format!("{name} lambda"), &lam, &rows(&l), 1e-8);
        }
    }
    for kernel in Kernel::ALL {
        eprintln!("{}: {} {}", model.name, kernel.name(), k.op_count(kernel));
    }
}

#[test]
fn shipped_robots_match_the_reference() {
    let mut rng = Rng::new(0x9e3779b97f4a7c15);
    for name in ["puma560", "puma560_plain", "planar2"] {
        check_model(&load(name), &mut rng, 200);
    }
}

/// Parallel-axis merging must carry a constant angle: a prismatic joint with a `theta` offset
/// followed by a revolute joint on a parallel axis (`alpha = 0`) composes into
/// `Rz(theta_1 + q_2 + theta_2)`, not `Rz(q_2 + theta_2)`.
#[test]
fn merged_angles_keep_constant_offsets() {
    for dh in ["modified", "standard"] {
        let src = format!(
            r#"
name = "merge"
dh = "{dh}"
[[joints]]
name = "q1"
kind = "prismatic"
theta = 0.7
a = 0.2
[joints.link]
mass = 1.0
com = [0.1, 0.0, 0.0]
inertia = {{ xx = 0.01, yy = 0.01, zz = 0.01 }}
[[joints]]
name = "q2"
kind = "revolute"
theta = 0.3
a = 0.4
[joints.link]
mass = 1.0
com = [0.1, 0.05, 0.0]
inertia = {{ xx = 0.01, yy = 0.02, zz = 0.02 }}
[[joints]]
name = "q3"
kind = "revolute"
a = 0.3
[joints.link]
mass = 0.5
com = [0.1, 0.0, 0.0]
inertia = {{ xx = 0.01, yy = 0.01, zz = 0.01 }}
[control_point]
frame = "q3"
offset = [0.1, 0.0, 0.0]
"#
        );
        let model = vjoint_model::from_toml_str(&src, "merge.toml")
            .unwrap()
            .model;
        let mut rng = Rng::new(7);
        check_model(&model, &mut rng, 50);
    }
}

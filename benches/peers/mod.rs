//! The Rust peers on the same PUMA 560, built from the same `Model` (feature `peers`):
//!
//! - `k` 0.32 (openrr): a kinematic chain of `k::Node`s, one per modified-DH row
//!   (`origin = RotX(alpha) TransX(a) TransZ(d) RotZ(theta)`, joint about z); Jacobian by
//!   `k::jacobian` after `update_transforms` (the forward kinematics is part of the cost, as in
//!   the generated kernel).
//! - `dynibo` 0.5: a URDF written from the model (same frames; inertial block at the COM), then
//!   `mass_matrix` (CRBA), `jacobian`, `gravity`, `velocity_product_forces` and
//!   `inverse_dynamics` (RNEA) into caller-owned buffers.
//!
//! Neither models reflected rotor inertia, so their mass matrix and inverse dynamics are compared
//! with `diag(rotor_inertia)` added (the time to add six numbers is not charged to them), and
//! dynibo's gravity is fixed at 9.80665 m/s^2 (ours: 9.81 from the spec), so its gravity terms
//! are compared after scaling by 9.81 / 9.80665.

use std::hint::black_box;

use criterion::Criterion;
use vjoint_model::{JointKind, Model};
use vjoint_reference as reference;

use super::{Inputs, NCFG, rel_err, rows};

fn k_chain(model: &Model) -> (k::SerialChain<f64>, Vec<k::Node<f64>>) {
    use k::nalgebra::{Translation3, UnitQuaternion, Vector3};
    let mut nodes: Vec<k::Node<f64>> = Vec::new();
    for (i, j) in model.joints.iter().enumerate() {
        assert_eq!(j.kind, JointKind::Revolute, "PUMA joints are revolute");
        let r = j
            .placement
            .dh()
            .copied()
            .expect("the PUMA spec is a DH table");
        let (sa, ca) = r.alpha.sin_cos();
        let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r.alpha)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r.theta);
        let node = k::NodeBuilder::new()
            .name(&format!("j{}", i + 1))
            .translation(Translation3::new(r.a, -sa * r.d, ca * r.d))
            .rotation(rot)
            .joint_type(k::JointType::Rotational {
                axis: Vector3::z_axis(),
            })
            .into_node();
        if let Some(parent) = nodes.last() {
            node.set_parent(parent);
        }
        nodes.push(node);
    }
    let chain = k::SerialChain::from_end(nodes.last().expect("joints"));
    (chain, nodes)
}

fn urdf(model: &Model) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"puma560\">\n  <link name=\"link0\"/>\n",
    );
    for (i, j) in model.joints.iter().enumerate() {
        let r = j
            .placement
            .dh()
            .copied()
            .expect("the PUMA spec is a DH table");
        assert_eq!(r.theta, 0.0, "URDF rpy below assumes theta = 0");
        let (sa, ca) = r.alpha.sin_cos();
        let l = &j.link;
        let t = &l.inertia;
        s += &format!(
            "  <link name=\"link{n}\">\n    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n  </link>\n",
            l.com[0],
            l.com[1],
            l.com[2],
            l.mass,
            t[0][0],
            t[0][1],
            t[0][2],
            t[1][1],
            t[1][2],
            t[2][2],
            n = i + 1
        );
        s += &format!(
            "  <joint name=\"j{n}\" type=\"revolute\">\n    <parent link=\"link{p}\"/>\n    <child link=\"link{n}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{} 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"-10\" upper=\"10\" effort=\"1000\" velocity=\"100\"/>\n  </joint>\n",
            r.a,
            -sa * r.d,
            ca * r.d,
            r.alpha,
            n = i + 1,
            p = i
        );
    }
    s + "</robot>\n"
}

pub fn bench(c: &mut Criterion, model: &Model, inp: &Inputs<6, 6>, qdd: &[[f64; 6]]) {
    assert!(model.virtual_joints.is_empty());
    let rotor: Vec<f64> = model.joints.iter().map(|j| j.rotor_inertia).collect();
    let gscale = 9.81 / 9.80665;

    // --- k -----------------------------------------------------------------------------------
    let (chain, _nodes) = k_chain(model);
    let k_jac = |q: &[f64; 6]| {
        chain.set_joint_positions_unchecked(q);
        chain.update_transforms();
        k::jacobian(&chain)
    };
    let mut worst = 0.0f64;
    for i in 0..NCFG {
        let jk = k_jac(&inp.q[i]);
        let got: Vec<f64> = (0..6)
            .flat_map(|r| (0..6).map(move |c| (r, c)))
            .map(|(r, c)| jk[(r, c)])
            .collect();
        worst = worst.max(rel_err(
            &got,
            &rows(&reference::task_jacobian(model, &inp.qa[i])),
        ));
    }
    eprintln!("k: Jacobian vs reference on {NCFG} configurations, worst {worst:.1e}");
    assert!(
        worst < 1e-9,
        "k Jacobian disagrees with the reference ({worst:e})"
    );

    // --- dynibo ------------------------------------------------------------------------------
    let path =
        std::env::temp_dir().join(format!("vjoint-bench-puma560-{}.urdf", std::process::id()));
    std::fs::write(&path, urdf(model)).expect("write URDF");
    let mut dy = dynibo::Robot::from_urdf(&path).expect("dynibo loads the PUMA URDF");
    let _ = std::fs::remove_file(&path);
    let tip = dy.link_id("link6").expect("link6");
    let n = dy.generalized_count();
    assert_eq!(n, 6);
    let mut buf36 = vec![0.0; 36];
    let mut buf6 = vec![0.0; 6];
    let (mut wm, mut wj, mut wg, mut wb, mut wid) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..NCFG {
        let (q, qd, qa, qda) = (&inp.q[i], &inp.qd[i], &inp.qa[i], &inp.qda[i]);
        dy.mass_matrix(q, &mut buf36).unwrap();
        // column-major -> row-major, plus the rotor inertia
        let m: Vec<f64> = (0..36)
            .map(|k| buf36[(k % 6) * 6 + k / 6] + if k % 7 == 0 { rotor[k / 7] } else { 0.0 })
            .collect();
        wm = wm.max(rel_err(&m, &rows(&reference::mass_matrix(model, qa))));
        dy.jacobian(q, tip, &mut buf36).unwrap();
        // column-major, each column [w; v] -> row-major [v; w]
        let jac: Vec<f64> = (0..6)
            .flat_map(|r| (0..6).map(move |c| (r, c)))
            .map(|(r, c)| buf36[c * 6 + (r + 3) % 6])
            .collect();
        wj = wj.max(rel_err(&jac, &rows(&reference::task_jacobian(model, qa))));
        dy.gravity(q, &[], &mut buf6).unwrap();
        let g: Vec<f64> = buf6.iter().map(|x| x * gscale).collect();
        wg = wg.max(rel_err(&g, &reference::gravity_torques(model, qa)));
        dy.velocity_product_forces(q, qd, &mut buf6).unwrap();
        wb = wb.max(rel_err(&buf6, &reference::bias_torques(model, qa, qda)));
        dy.inverse_dynamics(q, qd, &qdd[i], &[], &mut buf6).unwrap();
        // add the rotor term and rescale the gravity part
        dy.gravity(q, &[], &mut buf36[..6]).unwrap();
        let tau: Vec<f64> = (0..6)
            .map(|r| buf6[r] + rotor[r] * qdd[i][r] + (gscale - 1.0) * buf36[r])
            .collect();
        wid = wid.max(rel_err(
            &tau,
            &reference::inverse_dynamics(model, qa, qda, &qdd[i]),
        ));
    }
    eprintln!(
        "dynibo vs reference on {NCFG} configurations: M {wm:.1e}, J {wj:.1e}, g {wg:.1e}, \
         b {wb:.1e}, RNEA {wid:.1e}"
    );
    assert!(
        wm.max(wj).max(wg).max(wb).max(wid) < 1e-9,
        "dynibo disagrees with the reference"
    );

    // --- timing --------------------------------------------------------------------------------
    macro_rules! one {
        ($group:literal, $id:literal, |$i:ident| $body:expr) => {{
            let mut g = c.benchmark_group(concat!("puma560_plain/", $group));
            g.bench_function($id, |b| {
                let mut $i = 0usize;
                b.iter(|| {
                    $i = ($i + 1) & (NCFG - 1);
                    black_box($body)
                })
            });
            g.finish();
        }};
    }
    one!("jacobian", "k", |i| k_jac(black_box(&inp.q[i])));
    one!("mass_matrix", "dynibo", |i| {
        dy.mass_matrix(black_box(&inp.q[i]), &mut buf36).unwrap();
        black_box(&buf36);
    });
    one!("jacobian", "dynibo", |i| {
        dy.jacobian(black_box(&inp.q[i]), tip, &mut buf36).unwrap();
        black_box(&buf36);
    });
    one!("gravity", "dynibo", |i| {
        dy.gravity(black_box(&inp.q[i]), &[], &mut buf6).unwrap();
        black_box(&buf6);
    });
    one!("bias", "dynibo", |i| {
        dy.velocity_product_forces(black_box(&inp.q[i]), black_box(&inp.qd[i]), &mut buf6)
            .unwrap();
        black_box(&buf6);
    });
    one!("inverse_dynamics", "dynibo", |i| {
        dy.inverse_dynamics(
            black_box(&inp.q[i]),
            black_box(&inp.qd[i]),
            black_box(&qdd[i]),
            &[],
            &mut buf6,
        )
        .unwrap();
        black_box(&buf6);
    });
}

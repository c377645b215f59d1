//! Forward kinematics against closed forms: the planar arm (standard DH), the virtual
//! displacement semantics, and the control point attachment rules.

use vjoint_model::{
    Attachment, ControlPoint, DhConvention, JointKind, Placement, TwistRow, VirtualJoint,
};
use vjoint_reference::{forward_kinematics, jacobian, pose};
use vjoint_test_support::{
    Rng,
    chain::{RandomOptions, build_model, random_model, random_q},
    shipped::load,
};

#[test]
fn planar2_tip_is_the_closed_form() {
    let model = load("planar2");
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let (q1, q2, v) = (
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-0.3, 0.3),
        );
        let q = [q1, q2, v]; // chain q1 q2 v1
        let p = pose(&model, &q);
        // The virtual prismatic joint slides the tip along link 2.
        let l2 = 0.4 + v;
        let x = 0.5 * q1.cos() + l2 * (q1 + q2).cos();
        let y = 0.5 * q1.sin() + l2 * (q1 + q2).sin();
        assert!((p[(0, 3)] - x).abs() < 1e-14 && (p[(1, 3)] - y).abs() < 1e-14);
        assert!(p[(2, 3)].abs() < 1e-14);
        assert!((p[(0, 0)] - (q1 + q2).cos()).abs() < 1e-14);
        // Standard DH: joint 1's axis is base z through the origin, joint 2's is z of frame 1.
        let k = forward_kinematics(&model, &q);
        assert_eq!(k.axes[0].point, [0.0; 3]);
        assert!((k.axes[1].point[0] - 0.5 * q1.cos()).abs() < 1e-15);
        // Link 2's frame is not moved by the virtual joint riding on it.
        let k0 = forward_kinematics(&model, &[q1, q2, 0.0]);
        assert_eq!(k.link_frames, k0.link_frames);
    }
}

#[test]
fn virtual_revolute_rotates_about_its_origin_and_moves_only_downstream() {
    // Two-link modified-DH arm with a revolute virtual joint on link 1 about z through (0.3, 0, 0).
    let mut rng = Rng::new(3);
    let mut m = random_model(
        &mut rng,
        &RandomOptions {
            max_virtual: 0,
            task_rows: None,
        },
    );
    m.joints.truncate(2);
    for j in &mut m.joints {
        j.kind = JointKind::Revolute;
    }
    let vj = VirtualJoint {
        name: "v".into(),
        kind: JointKind::Revolute,
        after: Attachment::Joint(0),
        axis: [0.0, 0.0, 1.0],
        origin: [0.3, 0.0, 0.0],
        inertia: 1.0,
        stiffness: 0.0,
        damping: 0.0,
    };
    let forms = match m.placement {
        Placement::Urdf => vec![Placement::Urdf],
        Placement::Dh(_) => vec![
            Placement::Dh(DhConvention::Modified),
            Placement::Dh(DhConvention::Standard),
        ],
    };
    for dh in forms {
        let model = build_model(
            "rv",
            dh,
            m.joints.clone(),
            vec![vj.clone()],
            ControlPoint {
                frame: Attachment::Joint(0),
                offset: [0.3, 0.0, 0.0],
                rpy: [0.0; 3],
            },
            TwistRow::ALL.to_vec(),
        );
        let (q0, q1) = (0.4, -0.7);
        let a = forward_kinematics(&model, &[q0, 0.0, q1]);
        let b = forward_kinematics(&model, &[q0, 0.9, q1]);
        // The control point sits on the virtual axis: it does not move, but turns by 0.9.
        for r in 0..3 {
            assert!((a.control_point[r] - b.control_point[r]).abs() < 1e-15);
        }
        let f0 = a.link_frames[0];
        let expect = f0.compose(&vjoint_reference::Transform::rot_z(0.9));
        for r in 0..3 {
            for c in 0..3 {
                assert!((b.control_frame.rotation[r][c] - expect.rotation[r][c]).abs() < 1e-15);
            }
        }
        // Link 0's frame does not move, link 1's does.
        assert_eq!(a.link_frames[0], b.link_frames[0]);
        assert_ne!(a.link_frames[1], b.link_frames[1]);
        // Real joint 1 does not move a control point on link 0: its column is zero.
        let j = jacobian(&model, &[q0, 0.0, q1]);
        for r in 0..6 {
            assert_eq!(j[(r, 2)], 0.0);
        }
    }
}

#[test]
fn control_point_on_the_base_moves_only_with_base_virtual_joints() {
    let mut rng = Rng::new(5);
    for _ in 0..50 {
        let mut model = random_model(
            &mut rng,
            &RandomOptions {
                max_virtual: 5,
                task_rows: None,
            },
        );
        model.control_point.frame = Attachment::Base;
        let q = random_q(&mut rng, &model, 0.5);
        let j = jacobian(&model, &q);
        let n_base = model
            .virtual_joints
            .iter()
            .filter(|v| v.after == Attachment::Base)
            .count();
        for c in n_base..model.dof() {
            for r in 0..6 {
                assert_eq!(j[(r, c)], 0.0);
            }
        }
        if n_base == 0 {
            assert_eq!(
                forward_kinematics(&model, &q).control_point,
                model.control_point.offset
            );
        }
    }
}

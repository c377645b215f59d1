//! `docs/design.md`, section 1: with six virtual joints at the control point (prismatic along and
//! revolute about three orthogonal axes) of equal weight `w`, unit weights on the real joints,
//! the virtual-joint resolved-rate controller (diagonal weighting) equals damped least
//! squares with `lambda^2 = 1/w`, to 1e-12. The PUMA with such a layout has no generated
//! kernels: both controllers run on the faer reference ([`ReferenceRobot`]).

use vjoint_runtime::{
    ArmState, Controller, Damping, Dls, DlsConfig, Robot, TaskTarget, VirtualRrc, VirtualRrcConfig,
    Weighting, linalg,
};
use vjoint_sim::ReferenceRobot;
use vjoint_test_support::{
    pose::displace,
    puma::{Q_GENERIC, singular_configurations},
};

/// A target at `pose` displaced by `dp` (m) and turned by the rotation vector `dr` (rad), moving
/// with twist `v`.
fn displaced(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3], v: [f64; 6]) -> TaskTarget {
    let (position, rotation) = displace(pose, dp, dr);
    TaskTarget {
        position,
        rotation,
        velocity: v,
        ..TaskTarget::hold(pose)
    }
}

fn six_virtual_joints_at_the_control_point() -> vjoint_model::Model {
    let base = std::fs::read_to_string(format!(
        "{}/generated/robots/puma560_plain.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let mut spec = base.replace("name = \"puma560_plain\"", "name = \"puma560_six\"");
    for (i, (kind, axis)) in [
        ("prismatic", "[1.0, 0.0, 0.0]"),
        ("prismatic", "[0.0, 1.0, 0.0]"),
        ("prismatic", "[0.0, 0.0, 1.0]"),
        ("revolute", "[1.0, 0.0, 0.0]"),
        ("revolute", "[0.0, 1.0, 0.0]"),
        ("revolute", "[0.0, 0.0, 1.0]"),
    ]
    .iter()
    .enumerate()
    {
        spec.push_str(&format!(
            "\n[[virtual_joints]]\nname = \"w{i}\"\nkind = \"{kind}\"\nafter = \"q6\"\n\
             axis = {axis}\norigin = [0.0, 0.0, 0.0]\ninertia = 1.0\nstiffness = 1.0\n"
        ));
    }
    vjoint_model::from_toml_str(&spec, "puma560_six.toml")
        .expect("spec with six virtual joints validates")
        .model
}

#[test]
fn resolved_rate_with_six_equal_virtual_joints_is_dls() {
    let model = six_virtual_joints_at_the_control_point();
    let robot = ReferenceRobot::<6, 12, 6>::new(&model).unwrap();
    assert!(ReferenceRobot::<6, 10, 6>::new(&model).is_err());
    let w = 100.0;
    let mut rrc = VirtualRrcConfig::new(&robot, 20.0, 1e-3);
    let mut weights = [1.0; 12];
    for (k, x) in weights.iter_mut().enumerate() {
        if robot.info().is_virtual[k] {
            *x = w;
        }
    }
    rrc.weighting = Weighting::Diagonal(weights);
    // Without virtual feedback and null-space gain, every step (not only the first) is DLS.
    rrc.virtual_feedback = false;
    rrc.virtual_gain = [0.0; 12];
    let rrc = VirtualRrc { config: rrc };
    let dls = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed((1.0 / w).sqrt())),
    };
    let mut configs: Vec<[f64; 6]> = singular_configurations().iter().map(|s| s.q).collect();
    configs.push(Q_GENERIC);
    configs.push([-1.0, 0.2, -0.3, 1.2, -0.7, 2.0]);
    let mut worst: f64 = 0.0;
    for q in &configs {
        let mut ws_r = rrc.workspace();
        let mut ws_d = Controller::<6, 12, 6>::workspace(&dls);
        let mut state = ArmState::at_rest(*q);
        state.qd = [0.1, -0.2, 0.05, 0.3, 0.0, -0.1];
        let target = displaced(
            &robot.pose(q),
            [0.02, -0.01, 0.03],
            [0.05, -0.02, 0.04],
            [0.1, 0.0, -0.05, 0.2, 0.1, 0.0],
        );
        for _ in 0..3 {
            let a = rrc.step(&robot, &mut ws_r, &state, &target);
            let b = dls.step(&robot, &mut ws_d, &state, &target);
            assert!(a.fault.is_none() && b.fault.is_none());
            let scale = linalg::max_abs(&b.raw).max(1.0);
            for i in 0..6 {
                worst = worst.max((a.raw[i] - b.raw[i]).abs() / scale);
            }
        }
    }
    println!("max |qd_rrc - qd_dls| / max(|qd_dls|, 1) = {worst:.2e}");
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn the_equivalence_needs_equal_weights() {
    // Sanity: the test above can fail. Unequal virtual weights break the identity.
    let model = six_virtual_joints_at_the_control_point();
    let robot = ReferenceRobot::<6, 12, 6>::new(&model).unwrap();
    let mut rrc = VirtualRrcConfig::new(&robot, 20.0, 1e-3);
    let mut weights = [1.0; 12];
    let mut k_v = 0;
    for (k, x) in weights.iter_mut().enumerate() {
        if robot.info().is_virtual[k] {
            *x = if k_v == 0 { 10.0 } else { 100.0 };
            k_v += 1;
        }
    }
    rrc.weighting = Weighting::Diagonal(weights);
    let rrc = VirtualRrc { config: rrc };
    let dls = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.1)),
    };
    let q = singular_configurations()[1].q;
    let state = ArmState::at_rest(q);
    let target = displaced(&robot.pose(&q), [0.02, -0.01, 0.03], [0.0; 3], [0.0; 6]);
    let a = rrc.step(&robot, &mut rrc.workspace(), &state, &target);
    let b = dls.step(
        &robot,
        &mut Controller::<6, 12, 6>::workspace(&dls),
        &state,
        &target,
    );
    let diff = (0..6)
        .map(|i| (a.raw[i] - b.raw[i]).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1e-6, "{diff}");
}

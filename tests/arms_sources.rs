//! The modern arms' specs against their sources, by routes independent of the spec's own
//! frame conventions (the provenance is in `generated/robots/SOURCES.md`).
//!
//! - UR5e: the inertial parameters exactly as Universal Robots' ROS 2 description places them
//!   (`config/ur5e/physical_parameters.yaml`: centres of mass in the URDF link frames, tensors
//!   turned by the inertial origin's `rotation` rpy), on the URDF-style chain of
//!   `urdf/ur_macro.xacro` built from the DH table, give the same flange position, M(q) and
//!   g(q) as `ur5e_plain.toml` (UR's DH frames, tensors used unchanged) at random
//!   configurations. A wrong frame map for any tensor or centre of mass changes M.
//! - Panda: `panda_plain.toml`'s gravity torques against the gravity vector of Gaz et al.'s own
//!   model (`matlab/dyn_model_panda/get_GravityVector.m`, evaluated at three configurations;
//!   the values are written below). Their model uses the identified base parameters, the spec
//!   the retrieved feasible ones, so the two agree to 0.2 N m, not to rounding.

use vjoint_reference as reference;
use vjoint_test_support::{Rng, shipped::load};

/// `Rx(roll)` applied to a tensor: `R I R^T`.
fn turn_x(roll: f64, i: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let (s, c) = roll.sin_cos();
    let r = [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]];
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = (0..3)
                .map(|k| (0..3).map(|l| r[a][k] * i[k][l] * r[b][l]).sum::<f64>())
                .sum();
        }
    }
    out
}

fn tensor(xx: f64, xy: f64, xz: f64, yy: f64, yz: f64, zz: f64) -> [[f64; 3]; 3] {
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

/// The UR5e as a URDF-style spec: joint origins of `ur_macro.xacro` with the UR5e's DH
/// lengths, inertials as `physical_parameters.yaml` gives them.
fn ur5e_urdf() -> String {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let pi = std::f64::consts::PI;
    let (d1, a2, a3, d4, d5, d6) = (0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996);
    // (name, origin xyz, origin rpy, mass, cog (URDF link frame), rotation roll, tensor).
    let links = [
        (
            "shoulder_pan_joint",
            [0.0, 0.0, d1],
            [0.0, 0.0, 0.0],
            3.761,
            [0.0, -0.00193, -0.02561],
            half_pi,
            tensor(
                0.0070021,
                0.00000073,
                -0.00001053,
                0.00648091,
                0.00049994,
                0.00657286,
            ),
        ),
        (
            "shoulder_lift_joint",
            [0.0, 0.0, 0.0],
            [half_pi, 0.0, 0.0],
            8.058,
            [-0.2125, 0.0, 0.11336],
            0.0,
            tensor(
                0.01505885,
                -0.000054,
                0.00000563,
                0.33388086,
                -0.00000181,
                0.33247207,
            ),
        ),
        (
            "elbow_joint",
            [a2, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            2.846,
            [-0.2422, 0.0, 0.0265],
            0.0,
            tensor(
                0.00399632,
                -0.00001365,
                0.00137272,
                0.07879254,
                -0.0000066,
                0.0784851,
            ),
        ),
        (
            "wrist_1_joint",
            [a3, 0.0, d4],
            [0.0, 0.0, 0.0],
            1.37,
            [0.0, -0.01634, -0.0018],
            half_pi,
            tensor(
                0.00165491,
                -0.00000282,
                -0.00000438,
                0.00135962,
                0.00010157,
                0.00126279,
            ),
        ),
        (
            "wrist_2_joint",
            [0.0, -d5, 0.0],
            [half_pi, 0.0, 0.0],
            1.3,
            [0.0, 0.01634, -0.0018],
            -half_pi,
            tensor(
                0.00135617,
                -0.00000274,
                0.00000444,
                0.00127827,
                -0.00005048,
                0.00096614,
            ),
        ),
        (
            "wrist_3_joint",
            [0.0, d6, 0.0],
            [half_pi, pi, pi],
            0.365,
            [0.0, 0.0, -0.001159],
            0.0,
            tensor(
                0.00018694,
                0.00000006,
                -0.00000017,
                0.00018908,
                -0.00000092,
                0.00025756,
            ),
        ),
    ];
    let v = |x: [f64; 3]| format!("[{:?}, {:?}, {:?}]", x[0], x[1], x[2]);
    let mut s =
        String::from("name = \"ur5e_urdf\"\nplacement = \"urdf\"\ngravity = [0.0, 0.0, -9.81]\n");
    for (name, xyz, rpy, mass, cog, roll, t) in links {
        let i = turn_x(roll, t);
        s.push_str(&format!(
            "[[joints]]\nname = \"{name}\"\nkind = \"revolute\"\norigin = {{ xyz = {}, rpy = {} }}\naxis = [0.0, 0.0, 1.0]\n[joints.link]\nmass = {mass:?}\ncom = {}\ninertia = {{ xx = {:?}, yy = {:?}, zz = {:?}, xy = {:?}, xz = {:?}, yz = {:?} }}\n\n",
            v(xyz),
            v(rpy),
            v(cog),
            i[0][0],
            i[1][1],
            i[2][2],
            i[0][1],
            i[0][2],
            i[1][2]
        ));
    }
    s.push_str("[control_point]\nframe = \"wrist_3_joint\"\noffset = [0.0, 0.0, 0.0]\n");
    s
}

#[test]
fn ur5e_inertials_in_urdf_frames_give_the_dh_specs_dynamics() {
    let dh = load("ur5e_plain");
    let urdf = vjoint_model::from_toml_str(&ur5e_urdf(), "ur5e_urdf.toml")
        .unwrap_or_else(|e| panic!("{e}\n{}", ur5e_urdf()))
        .model;
    let mut rng = Rng::new(42);
    let (mut worst_p, mut worst_m, mut worst_g) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..200 {
        let q: Vec<f64> = (0..6).map(|_| rng.range(-3.2, 3.2)).collect();
        let (pd, pu) = (reference::pose(&dh, &q), reference::pose(&urdf, &q));
        for r in 0..3 {
            worst_p = worst_p.max((pd[(r, 3)] - pu[(r, 3)]).abs());
        }
        let (md, mu) = (
            reference::mass_matrix(&dh, &q),
            reference::mass_matrix(&urdf, &q),
        );
        for r in 0..6 {
            for c in 0..6 {
                worst_m = worst_m.max((md[(r, c)] - mu[(r, c)]).abs());
            }
        }
        let (gd, gu) = (
            reference::gravity_torques(&dh, &q),
            reference::gravity_torques(&urdf, &q),
        );
        for k in 0..6 {
            worst_g = worst_g.max((gd[k] - gu[k]).abs());
        }
    }
    eprintln!("UR5e DH vs URDF frames: flange {worst_p:e} m, M {worst_m:e}, g {worst_g:e}");
    assert!(worst_p < 1e-12, "flange position differs by {worst_p:e} m");
    assert!(worst_m < 1e-12, "M differs by {worst_m:e}");
    assert!(worst_g < 1e-11, "g differs by {worst_g:e}");
}

/// Guards the URDF route above: with one tensor left in its URDF axes instead of turned, M
/// differs by far more than the route's 1e-12 (so the comparison can fail).
#[test]
fn a_wrong_tensor_frame_changes_m() {
    let right = ur5e_urdf();
    // The shoulder's tensor left in its URDF axes: its zz (about the axis of q1) is the
    // published izz instead of the turned one (the published iyy).
    let i = turn_x(
        std::f64::consts::FRAC_PI_2,
        tensor(
            0.0070021,
            0.00000073,
            -0.00001053,
            0.00648091,
            0.00049994,
            0.00657286,
        ),
    );
    let wrong = right.replacen(&format!("zz = {:?}", i[2][2]), "zz = 0.00657286", 1);
    assert_ne!(wrong, right);
    let (a, b) = (
        vjoint_model::from_toml_str(&right, "a.toml").unwrap().model,
        vjoint_model::from_toml_str(&wrong, "b.toml").unwrap().model,
    );
    let q = [0.3, -1.1, 0.8, 0.4, 1.2, -0.5];
    let (ma, mb) = (
        reference::mass_matrix(&a, &q),
        reference::mass_matrix(&b, &q),
    );
    assert!((ma[(0, 0)] - mb[(0, 0)]).abs() > 1e-6);
}

#[test]
fn panda_gravity_matches_gaz_et_al_own_model() {
    let m = load("panda_plain");
    // get_GravityVector.m of marcocognetti/FrankaEmikaPandaDynModel at these q (N m).
    let published: [([f64; 7], [f64; 7]); 3] = [
        (
            [0.0, 0.5, 0.0, -1.5, 0.0, 1.8, 0.0],
            [
                0.0, -39.336356, 0.474472, 18.880157, 0.691451, 1.520351, -0.000951,
            ],
        ),
        (
            [0.3, -0.7, 0.9, -2.2, -1.1, 2.5, 0.6],
            [
                0.0, 4.402836, -12.873011, 16.28865, 0.989323, 0.02386, 0.05644,
            ],
        ),
        (
            [-1.2, 1.1, -0.4, -0.8, 1.7, 0.4, -2.0],
            [
                0.0, -47.761029, -3.704351, 16.714229, 1.707807, -0.469174, 0.010865,
            ],
        ),
    ];
    let mut worst = 0.0f64;
    for (q, want) in &published {
        let got = reference::gravity_torques(&m, q);
        for k in 0..7 {
            worst = worst.max((got[k] - want[k]).abs());
        }
    }
    eprintln!("Panda g(q) against Gaz et al.'s model: worst {worst:.4} N m");
    assert!(worst < 0.2, "worst {worst} N m");
}

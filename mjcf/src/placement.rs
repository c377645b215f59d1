//! Where each body and its joint sit: vjoint's placement forms rewritten as MuJoCo's
//! "body frame at q = 0, then a motion about an axis through a point of that frame".
//!
//! For a real joint with transform `A(q)` from the parent frame (see `vjoint-reference`,
//! `kinematics`), the body frame is `A(0)` and the joint must satisfy `A(q) = A(0) X(q)`, with
//! `X(q)` a rotation about (or translation along) an axis fixed in the body frame:
//! - modified DH (Craig): `A(q) = RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d)`; `RotZ(q)`
//!   commutes with `TransZ(d)`, so `X` is about the body's own z axis through its origin;
//! - standard DH: `A(q) = RotZ(q) A(0)`, a motion about the PARENT's z axis through the
//!   parent's origin; in the body frame that axis is `R^T z` through `-R^T t`
//!   (`A(0) = [R, t]`), since `A(0)^-1 RotZ(q) A(0)` is that rotation;
//! - URDF-style: `A(q) = Trans(xyz) Rpy(rpy) Motion(axis, q)`: `X` is about the spec's axis
//!   through the body origin.
//!
//! Prismatic joints are the same with a translation along the axis (the point does not matter).

use vjoint_model::{DhConvention, DhRow, Joint, JointKind, JointPlacement, Placement, rpy_matrix};

/// A rigid transform `p -> R p + t`.
type Frame = ([[f64; 3]; 3], [f64; 3]);

/// One body of the exported arm: its frame in the parent body at `q = 0` and its joint's axis
/// and point in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPlacement {
    /// Rotation of the body frame in the parent body (row-major).
    pub rotation: [[f64; 3]; 3],
    /// Origin of the body frame in the parent body (m).
    pub position: [f64; 3],
    /// Unit joint axis in the body frame.
    pub joint_axis: [f64; 3],
    /// A point of the joint axis in the body frame (m): the joint origin.
    pub joint_pos: [f64; 3],
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn mat_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

fn transpose_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[0][i] * v[0] + a[1][i] * v[1] + a[2][i] * v[2])
}

fn compose(a: &Frame, b: &Frame) -> Frame {
    let t = mat_vec(&a.0, b.1);
    (
        mat_mul(&a.0, &b.0),
        [t[0] + a.1[0], t[1] + a.1[1], t[2] + a.1[2]],
    )
}

fn rot_x(angle: f64) -> Frame {
    let (s, c) = angle.sin_cos();
    ([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]], [0.0; 3])
}

fn rot_z(angle: f64) -> Frame {
    let (s, c) = angle.sin_cos();
    ([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], [0.0; 3])
}

fn trans(t: [f64; 3]) -> Frame {
    ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], t)
}

/// The DH transform at `q = 0`, in either convention.
fn dh_at_zero(convention: DhConvention, row: &DhRow) -> Frame {
    let rx = rot_x(row.alpha);
    let tx = trans([row.a, 0.0, 0.0]);
    let rz = rot_z(row.theta);
    let tz = trans([0.0, 0.0, row.d]);
    match convention {
        DhConvention::Modified => compose(&compose(&compose(&rx, &tx), &rz), &tz),
        DhConvention::Standard => compose(&compose(&compose(&rz, &tz), &tx), &rx),
    }
}

/// The body frame and joint of real joint `joint` in a model placed as `placement` (see the
/// module documentation for the three cases).
pub fn body_placement(placement: Placement, joint: &Joint) -> BodyPlacement {
    match (placement, &joint.placement) {
        (Placement::Dh(DhConvention::Standard), JointPlacement::Dh(row)) => {
            let (r, t) = dh_at_zero(DhConvention::Standard, row);
            let back = transpose_vec(&r, t);
            BodyPlacement {
                rotation: r,
                position: t,
                joint_axis: transpose_vec(&r, [0.0, 0.0, 1.0]),
                joint_pos: [-back[0], -back[1], -back[2]],
            }
        }
        (Placement::Dh(convention), JointPlacement::Dh(row)) => {
            let (r, t) = dh_at_zero(convention, row);
            BodyPlacement {
                rotation: r,
                position: t,
                joint_axis: [0.0, 0.0, 1.0],
                joint_pos: [0.0; 3],
            }
        }
        (_, JointPlacement::Urdf(p)) => BodyPlacement {
            rotation: rpy_matrix(p.rpy),
            position: p.xyz,
            joint_axis: p.axis,
            joint_pos: [0.0; 3],
        },
        // A validated model never mixes placement forms; a DH row read as URDF-style would be
        // a bug upstream, so place it by its own row in the modified convention.
        (Placement::Urdf, JointPlacement::Dh(row)) => {
            let (r, t) = dh_at_zero(DhConvention::Modified, row);
            BodyPlacement {
                rotation: r,
                position: t,
                joint_axis: [0.0, 0.0, 1.0],
                joint_pos: [0.0; 3],
            }
        }
    }
}

/// The unit quaternion `[w, x, y, z]` (MuJoCo's order) of a rotation matrix, by Shepperd's
/// method (the largest of `w, x, y, z` is computed from the trace, the others from the
/// off-diagonal sums), so it is accurate for every rotation.
pub fn quaternion(r: &[[f64; 3]; 3]) -> [f64; 4] {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let q = if trace >= r[0][0] && trace >= r[1][1] && trace >= r[2][2] {
        let s = 2.0 * (1.0 + trace).sqrt();
        [
            0.25 * s,
            (r[2][1] - r[1][2]) / s,
            (r[0][2] - r[2][0]) / s,
            (r[1][0] - r[0][1]) / s,
        ]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
        [
            (r[2][1] - r[1][2]) / s,
            0.25 * s,
            (r[0][1] + r[1][0]) / s,
            (r[0][2] + r[2][0]) / s,
        ]
    } else if r[1][1] >= r[2][2] {
        let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
        [
            (r[0][2] - r[2][0]) / s,
            (r[0][1] + r[1][0]) / s,
            0.25 * s,
            (r[1][2] + r[2][1]) / s,
        ]
    } else {
        let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
        [
            (r[1][0] - r[0][1]) / s,
            (r[0][2] + r[2][0]) / s,
            (r[1][2] + r[2][1]) / s,
            0.25 * s,
        ]
    };
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    q.map(|x| x / norm)
}

/// The child's joint origin (a point of its axis) in the parent body's frame.
pub(crate) fn child_origin_in_parent(child: &BodyPlacement) -> [f64; 3] {
    let p = mat_vec(&child.rotation, child.joint_pos);
    [
        child.position[0] + p[0],
        child.position[1] + p[1],
        child.position[2] + p[2],
    ]
}

/// MuJoCo's joint type for a vjoint joint kind.
pub(crate) fn mujoco_type(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "hinge",
        JointKind::Prismatic => "slide",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quaternion rotates vectors as the matrix does: `q v q*` against `R v`, for
    /// rotations that exercise each branch of Shepperd's method.
    #[test]
    fn quaternion_reproduces_the_matrix() {
        for rpy in [
            [0.1, 0.2, 0.3],
            [3.1, 0.0, 0.0],
            [0.0, 3.1, 0.0],
            [0.0, 0.0, 3.1],
            [std::f64::consts::FRAC_PI_2, -1.2, 2.9],
        ] {
            let r = rpy_matrix(rpy);
            let [w, x, y, z] = quaternion(&r);
            // The rotation matrix of the unit quaternion (w, x, y, z).
            let from_q = [
                [
                    1.0 - 2.0 * (y * y + z * z),
                    2.0 * (x * y - w * z),
                    2.0 * (x * z + w * y),
                ],
                [
                    2.0 * (x * y + w * z),
                    1.0 - 2.0 * (x * x + z * z),
                    2.0 * (y * z - w * x),
                ],
                [
                    2.0 * (x * z - w * y),
                    2.0 * (y * z + w * x),
                    1.0 - 2.0 * (x * x + y * y),
                ],
            ];
            for i in 0..3 {
                for j in 0..3 {
                    assert!((from_q[i][j] - r[i][j]).abs() < 1e-14, "{rpy:?} {i}{j}");
                }
            }
        }
    }

    /// Standard DH: the body frame moved by the joint motion about (axis, point) equals the
    /// DH transform at q, `RotZ(q) A(0)`.
    #[test]
    fn standard_dh_joint_reproduces_the_transform() {
        let row = DhRow {
            a: 0.4,
            alpha: 0.7,
            d: 0.2,
            theta: 0.3,
        };
        let (r0, t0) = dh_at_zero(DhConvention::Standard, &row);
        let q = 0.9;
        let (rq, tq) = dh_at_zero(
            DhConvention::Standard,
            &DhRow {
                theta: row.theta + q,
                ..row
            },
        );
        let joint = Joint {
            name: "j".into(),
            kind: JointKind::Revolute,
            placement: JointPlacement::Dh(row),
            rotor_inertia: 0.0,
            limits: Default::default(),
            link: vjoint_model::Link {
                mass: 1.0,
                com: [0.0; 3],
                inertia: [[0.0; 3]; 3],
            },
        };
        let b = body_placement(Placement::Dh(DhConvention::Standard), &joint);
        assert_eq!((b.rotation, b.position), (r0, t0));
        // X(q): rotation by q about joint_axis through joint_pos, in the body frame.
        let [kx, ky, kz] = b.joint_axis;
        let (s, c) = q.sin_cos();
        let v = 1.0 - c;
        let rot = [
            [c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s],
            [ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s],
            [kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v],
        ];
        let p = b.joint_pos;
        let rp = mat_vec(&rot, p);
        let x: Frame = (rot, [p[0] - rp[0], p[1] - rp[1], p[2] - rp[2]]);
        let (r, t) = compose(&(r0, t0), &x);
        for i in 0..3 {
            assert!((t[i] - tq[i]).abs() < 1e-14);
            for j in 0..3 {
                assert!((r[i][j] - rq[i][j]).abs() < 1e-14);
            }
        }
    }
}

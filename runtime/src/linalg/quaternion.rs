//! Unit quaternions of rotation matrices.
//!
//! A quaternion is `[w, x, y, z]` (scalar first), a rotation matrix 3 x 3 row-major. The
//! function lives in `vjoint_kernel::rotation` (the generated control step computes the same
//! orientation error); this module re-exports it and keeps its tests.

pub use vjoint_kernel::rotation::quaternion_from_rotation;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::rotation_about;

    #[test]
    fn quaternion_matches_axis_angle() {
        // q = [cos(angle/2), sin(angle/2) axis], on each branch of Shepperd's choice: small
        // angles (trace largest) and angles near pi about each axis (one diagonal entry
        // largest).
        let cases = [
            ([1.0 / 3.0_f64.sqrt(); 3], 1.1_f64),
            ([1.0, 0.0, 0.0], 3.0),
            ([0.0, 1.0, 0.0], 3.0),
            ([0.0, 0.0, 1.0], 3.0),
            ([0.6, 0.0, 0.8], 2.9),
        ];
        for (axis, angle) in cases {
            let q = quaternion_from_rotation(&rotation_about(axis, angle));
            assert!(
                ((q[0] - (angle / 2.0).cos()).abs()) <= 1e-14,
                "{axis:?} {angle}"
            );
            for k in 0..3 {
                let want = axis[k] * (angle / 2.0).sin();
                assert!((q[k + 1] - want).abs() <= 1e-14, "{axis:?} {angle}: {q:?}");
            }
        }
    }
}

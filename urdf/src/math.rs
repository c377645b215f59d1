//! Small rigid-body arithmetic for the importer: 3x3 rotations, rigid transforms, URDF's
//! roll-pitch-yaw, and inertia tensors. Plain arrays; no allocation.

/// A 3x3 matrix, row major.
pub(crate) type Mat3 = [[f64; 3]; 3];
/// A 3-vector.
pub(crate) type Vec3 = [f64; 3];

/// Rotation entries within this of 0 or +-1 are snapped, so that right angles stay exact.
pub(crate) const SNAP: f64 = 1e-12;

pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

pub(crate) fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

pub(crate) fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// URDF's rotation `R = Rz(yaw) Ry(pitch) Rx(roll)` for `rpy = [roll, pitch, yaw]`.
pub(crate) fn rpy_to_mat(rpy: &Vec3) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Roll, pitch, yaw of a rotation in the canonical range: roll and yaw in `(-pi, pi]`, pitch
/// in `[-pi/2, pi/2]`; at gimbal lock (pitch = +-pi/2) yaw is 0.
///
/// Yaw is read first and removed, so roll and pitch come from `Rz(-yaw) R = Ry(pitch) Rx(roll)`:
/// the three angles reproduce `R` to rounding even near gimbal lock.
pub(crate) fn mat_to_rpy(r: &Mat3) -> Vec3 {
    let yaw = if r[0][0] == 0.0 && r[1][0] == 0.0 {
        0.0
    } else {
        r[1][0].atan2(r[0][0])
    };
    let (sy, cy) = yaw.sin_cos();
    // Rows of Rz(-yaw) R that carry pitch and roll.
    let r00 = cy * r[0][0] + sy * r[1][0];
    let r11 = -sy * r[0][1] + cy * r[1][1];
    let r12 = -sy * r[0][2] + cy * r[1][2];
    let pitch = (-r[2][0]).atan2(r00);
    let roll = (-r12).atan2(r11);
    [canonical(roll), canonical(pitch), canonical(yaw)]
}

/// Map an angle from `atan2` into `(-pi, pi]` and drop a negative zero.
fn canonical(a: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else if a <= -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        a
    }
}

/// Snap rotation entries within [`SNAP`] of 0 to 0, and those within [`SNAP`] of +-1 to +-1
/// when the rest of their row is then 0 (so the matrix stays a rotation).
pub(crate) fn snap_rotation(r: &Mat3) -> Mat3 {
    let mut s = *r;
    for row in s.iter_mut() {
        for x in row.iter_mut() {
            if x.abs() < SNAP {
                *x = 0.0;
            }
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            let others_zero = (0..3).filter(|&k| k != j).all(|k| s[i][k] == 0.0);
            if others_zero && (s[i][j].abs() - 1.0).abs() < SNAP {
                s[i][j] = s[i][j].signum();
            }
        }
    }
    s
}

/// A rigid transform: `x_parent = r x_child + p`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Iso {
    pub r: Mat3,
    pub p: Vec3,
}

impl Iso {
    pub(crate) const IDENTITY: Iso = Iso {
        r: IDENTITY,
        p: [0.0; 3],
    };

    /// The transform of a URDF `<origin xyz rpy>`, its rotation snapped.
    pub(crate) fn from_xyz_rpy(xyz: &Vec3, rpy: &Vec3) -> Iso {
        Iso {
            r: snap_rotation(&rpy_to_mat(rpy)),
            p: *xyz,
        }
    }

    /// `self * other`.
    pub(crate) fn then(&self, other: &Iso) -> Iso {
        Iso {
            r: mat_mul(&self.r, &other.r),
            p: add(&self.p, &mat_vec(&self.r, &other.p)),
        }
    }
}

/// `R I R^T`.
pub(crate) fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    let ri = mat_mul(r, i);
    let mut out = mat_mul(&ri, &transpose(r));
    // Symmetrise against rounding.
    for a in 0..3 {
        for b in (a + 1)..3 {
            let m = 0.5 * (out[a][b] + out[b][a]);
            out[a][b] = m;
            out[b][a] = m;
        }
    }
    out
}

/// The parallel-axis term `m (|d|^2 E - d d^T)`.
pub(crate) fn steiner(m: f64, d: &Vec3) -> Mat3 {
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = m * (if a == b { dd } else { 0.0 } - d[a] * d[b]);
        }
    }
    out
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form, Smith 1961).
pub(crate) fn symmetric_eigenvalues(m: &Mat3) -> Vec3 {
    let p1 = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    if p1 == 0.0 {
        let mut e = [m[0][0], m[1][1], m[2][2]];
        e.sort_by(f64::total_cmp);
        return e;
    }
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = |i: usize, j: usize| (m[i][j] - if i == j { q } else { 0.0 }) / p;
    let det_b = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1))
        - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() <= tol))
    }

    #[test]
    fn rpy_round_trips_including_gimbal_lock() {
        let h = std::f64::consts::FRAC_PI_2;
        for rpy in [
            [0.3, -0.7, 1.1],
            [-3.0, 1.2, 2.9],
            [0.4, h, -0.2],
            [0.4, -h, 0.9],
            [0.1, h - 1e-9, 0.2],
            [0.0, 0.0, 0.0],
            [h, 0.0, 0.0],
        ] {
            let r = rpy_to_mat(&rpy);
            let back = mat_to_rpy(&r);
            assert!(close(&rpy_to_mat(&back), &r, 1e-15), "{rpy:?} -> {back:?}");
            assert!(back[1].abs() <= h && back[0].abs() <= std::f64::consts::PI);
        }
        // An exact right angle comes back as the f64 nearest pi/2.
        let r = snap_rotation(&rpy_to_mat(&[0.0, 0.0, h]));
        assert_eq!(r, [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(mat_to_rpy(&r), [0.0, 0.0, h]);
    }

    #[test]
    fn eigenvalues_of_a_rotated_tensor_are_its_principal_moments() {
        let r = rpy_to_mat(&[0.3, -0.7, 1.1]);
        let i = rotate_tensor(&r, &[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.5]]);
        let e = symmetric_eigenvalues(&i);
        for (got, want) in e.iter().zip([1.0, 2.0, 2.5]) {
            assert!((got - want).abs() < 1e-14, "{e:?}");
        }
    }
}

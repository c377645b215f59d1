//! Small fixed-size 3-D and spatial (6-D) helpers used by the textbook algorithms.
//!
//! Plain arrays, no generics: `[f64; 3]` vectors, `[[f64; 3]; 3]` row-major matrices, and
//! spatial vectors `[f64; 6]` in Featherstone's Plücker order `[angular; linear]`, all expressed
//! in the base frame about the base origin.

/// 3-vector.
pub(crate) type V3 = [f64; 3];
/// Row-major 3x3 matrix.
pub(crate) type M3 = [[f64; 3]; 3];
/// Spatial vector `[angular; linear]` (Featherstone 2008, section 2.2).
pub(crate) type V6 = [f64; 6];
/// Spatial 6x6 matrix, row-major.
pub(crate) type M6 = [[f64; 6]; 6];

pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}

pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn mat_vec(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

pub(crate) fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

pub(crate) fn transpose(a: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            out[j][i] = *x;
        }
    }
    out
}

pub(crate) const IDENTITY3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
pub(crate) fn axis_angle(axis: V3, angle: f64) -> M3 {
    let n = dot(axis, axis).sqrt();
    let [x, y, z] = scale(1.0 / n, axis);
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}

/// Spatial motion cross product `v x m` (Featherstone eq. 2.31).
pub(crate) fn crm(v: V6, m: V6) -> V6 {
    let (w, vo) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    let (mw, mo) = ([m[0], m[1], m[2]], [m[3], m[4], m[5]]);
    let a = cross(w, mw);
    let b = add(cross(w, mo), cross(vo, mw));
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// Spatial force cross product `v x* f` (Featherstone eq. 2.32).
pub(crate) fn crf(v: V6, f: V6) -> V6 {
    let (w, vo) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    let (n, fl) = ([f[0], f[1], f[2]], [f[3], f[4], f[5]]);
    let a = add(cross(w, n), cross(vo, fl));
    let b = cross(w, fl);
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

pub(crate) fn dot6(a: V6, b: V6) -> f64 {
    (0..6).map(|i| a[i] * b[i]).sum()
}

pub(crate) fn add6(a: V6, b: V6) -> V6 {
    std::array::from_fn(|i| a[i] + b[i])
}

pub(crate) fn scale6(s: f64, a: V6) -> V6 {
    std::array::from_fn(|i| s * a[i])
}

pub(crate) fn mat6_vec(m: &M6, v: V6) -> V6 {
    std::array::from_fn(|i| dot6(m[i], v))
}

pub(crate) fn add_mat6(a: &M6, b: &M6) -> M6 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// Skew-symmetric matrix `[c]x` with `[c]x v = c x v`.
pub(crate) fn skew(c: V3) -> M3 {
    [[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]]
}

/// Spatial inertia about the base origin of a body with mass `m`, centre of mass `c` and
/// rotational inertia `ic` about the centre of mass, all in base coordinates (Featherstone
/// eq. 2.63): `[[Ic + m [c]x [c]x^T, m [c]x], [m [c]x^T, m 1]]`.
pub(crate) fn spatial_inertia(m: f64, c: V3, ic: &M3) -> M6 {
    let cx = skew(c);
    let cxt = transpose(&cx);
    let cc = mat_mul(&cx, &cxt);
    let mut out = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = ic[i][j] + m * cc[i][j];
            out[i][j + 3] = m * cx[i][j];
            out[i + 3][j] = m * cxt[i][j];
        }
        out[i + 3][i + 3] = m;
    }
    out
}

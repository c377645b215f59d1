//! Symbolic 3-vectors, joint rotations and rigid-body inertias on the expression graph.
//!
//! Everything here builds graph nodes; constant entries (DH right angles, link parameters) fold
//! as they are multiplied in, so a signed-permutation rotation costs nothing and a zero COM
//! component removes its terms.

use crate::expr::{ExprId, Graph, Node};

/// A symbolic 3-vector.
pub type V3 = [ExprId; 3];
/// A constant 3x3 matrix, row-major.
pub type C3 = [[f64; 3]; 3];

/// Constant vector.
pub fn vconst(g: &mut Graph, v: [f64; 3]) -> V3 {
    v.map(|x| g.constant(x))
}

/// The zero vector.
pub fn vzero(g: &mut Graph) -> V3 {
    vconst(g, [0.0; 3])
}

/// `a + b`.
pub fn vadd(g: &mut Graph, a: V3, b: V3) -> V3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

/// `a - b`.
pub fn vsub(g: &mut Graph, a: V3, b: V3) -> V3 {
    [g.sub(a[0], b[0]), g.sub(a[1], b[1]), g.sub(a[2], b[2])]
}

/// `s a` for a scalar `s`.
pub fn vscale(g: &mut Graph, s: ExprId, a: V3) -> V3 {
    a.map(|x| g.mul(s, x))
}

/// `a x b`.
pub fn cross(g: &mut Graph, a: V3, b: V3) -> V3 {
    let x1 = g.mul(a[1], b[2]);
    let x2 = g.mul(a[2], b[1]);
    let y1 = g.mul(a[2], b[0]);
    let y2 = g.mul(a[0], b[2]);
    let z1 = g.mul(a[0], b[1]);
    let z2 = g.mul(a[1], b[0]);
    [g.sub(x1, x2), g.sub(y1, y2), g.sub(z1, z2)]
}

/// `a . b`.
pub fn dot(g: &mut Graph, a: V3, b: V3) -> ExprId {
    g.dot(&a, &b)
}

/// `K v` for a constant matrix `K`.
pub fn cmul(g: &mut Graph, k: &C3, v: V3) -> V3 {
    let mut out = [g.zero(); 3];
    for (i, row) in k.iter().enumerate() {
        let mut acc = g.zero();
        for (j, &kij) in row.iter().enumerate() {
            let c = g.constant(kij);
            let t = g.mul(c, v[j]);
            acc = g.add(acc, t);
        }
        out[i] = acc;
    }
    out
}

/// `K^T v` for a constant matrix `K`.
pub fn cmul_t(g: &mut Graph, k: &C3, v: V3) -> V3 {
    cmul(g, &transpose(k), v)
}

/// Transpose of a constant matrix.
pub fn transpose(k: &C3) -> C3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = k[j][i];
        }
    }
    t
}

/// Product of constant matrices.
pub fn cmatmul(a: &C3, b: &C3) -> C3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Constant matrix times constant vector.
pub fn cmatvec(a: &C3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// The identity rotation.
pub const IDENTITY: C3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `RotX(alpha)` with exact entries for multiples of pi/2.
pub fn rot_x(alpha: f64) -> C3 {
    let (s, c) = crate::expr::sin_cos_of_const_angle(alpha);
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// `RotZ(theta)` with exact entries for multiples of pi/2.
pub fn rot_z(theta: f64) -> C3 {
    let (s, c) = crate::expr::sin_cos_of_const_angle(theta);
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// A rotation about z by a symbolic angle, given by its sine and cosine.
#[derive(Clone, Copy, Debug)]
pub struct RotZ {
    /// `sin(angle)`.
    pub s: ExprId,
    /// `cos(angle)`.
    pub c: ExprId,
}

impl RotZ {
    /// `Rz v`.
    pub fn apply(&self, g: &mut Graph, v: V3) -> V3 {
        let a = g.mul(self.c, v[0]);
        let b = g.mul(self.s, v[1]);
        let x = g.sub(a, b);
        let a = g.mul(self.s, v[0]);
        let b = g.mul(self.c, v[1]);
        let y = g.add(a, b);
        [x, y, v[2]]
    }

    /// `Rz^T v`.
    pub fn apply_t(&self, g: &mut Graph, v: V3) -> V3 {
        let a = g.mul(self.c, v[0]);
        let b = g.mul(self.s, v[1]);
        let x = g.add(a, b);
        let a = g.mul(self.c, v[1]);
        let b = g.mul(self.s, v[0]);
        let y = g.sub(a, b);
        [x, y, v[2]]
    }
}

/// The rotation of a child body frame in its parent: `R = K Rz(angle)`, `K` constant.
#[derive(Clone, Copy, Debug)]
pub struct JointRot {
    /// Constant part (a DH `RotX(alpha)`; a signed permutation for right angles).
    pub k: C3,
    /// Joint-variable part.
    pub z: RotZ,
}

impl JointRot {
    /// `R v` (child coordinates to parent coordinates).
    pub fn apply(&self, g: &mut Graph, v: V3) -> V3 {
        let w = self.z.apply(g, v);
        cmul(g, &self.k, w)
    }
    /// `R^T v` (parent coordinates to child coordinates).
    pub fn apply_t(&self, g: &mut Graph, v: V3) -> V3 {
        let w = cmul_t(g, &self.k, v);
        self.z.apply_t(g, w)
    }
}

/// A symmetric 3x3 tensor as its six components.
#[derive(Clone, Copy, Debug)]
pub struct Sym3 {
    /// `xx`.
    pub xx: ExprId,
    /// `yy`.
    pub yy: ExprId,
    /// `zz`.
    pub zz: ExprId,
    /// `xy`.
    pub xy: ExprId,
    /// `xz`.
    pub xz: ExprId,
    /// `yz`.
    pub yz: ExprId,
}

impl Sym3 {
    /// Row-major full matrix.
    pub fn full(&self) -> [[ExprId; 3]; 3] {
        [
            [self.xx, self.xy, self.xz],
            [self.xy, self.yy, self.yz],
            [self.xz, self.yz, self.zz],
        ]
    }
    /// From the upper triangle of a full matrix.
    pub fn from_full(m: &[[ExprId; 3]; 3]) -> Sym3 {
        Sym3 {
            xx: m[0][0],
            yy: m[1][1],
            zz: m[2][2],
            xy: m[0][1],
            xz: m[0][2],
            yz: m[1][2],
        }
    }
    /// `I v`.
    pub fn mul_vec(&self, g: &mut Graph, v: V3) -> V3 {
        let m = self.full();
        [0, 1, 2].map(|i| g.dot(&m[i], &v))
    }
}

/// Rigid-body inertia about a frame's origin: mass, first moment `h = m c`, and the rotational
/// inertia `I_O` about the origin, all in that frame (the ten standard inertial parameters).
#[derive(Clone, Copy, Debug)]
pub struct BodyInertia {
    /// Mass.
    pub m: ExprId,
    /// First moment of mass `m c`.
    pub h: V3,
    /// Rotational inertia about the frame origin.
    pub i: Sym3,
}

impl BodyInertia {
    /// A constant inertia from mass, COM and inertia about the COM (parallel-axis theorem
    /// folded at generation time).
    pub fn constant(g: &mut Graph, mass: f64, com: [f64; 3], ic: &C3) -> BodyInertia {
        let c2 = com[0] * com[0] + com[1] * com[1] + com[2] * com[2];
        let mut io = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                io[a][b] = ic[a][b] + mass * (c2 * delta - com[a] * com[b]);
            }
        }
        let full = io.map(|row| row.map(|x| g.constant(x)));
        BodyInertia {
            m: g.constant(mass),
            h: vconst(g, com.map(|c| mass * c)),
            i: Sym3::from_full(&full),
        }
    }

    /// Sum of two inertias in the same frame.
    pub fn add(&self, g: &mut Graph, o: &BodyInertia) -> BodyInertia {
        BodyInertia {
            m: g.add(self.m, o.m),
            h: vadd(g, self.h, o.h),
            i: Sym3 {
                xx: g.add(self.i.xx, o.i.xx),
                yy: g.add(self.i.yy, o.i.yy),
                zz: g.add(self.i.zz, o.i.zz),
                xy: g.add(self.i.xy, o.i.xy),
                xz: g.add(self.i.xz, o.i.xz),
                yz: g.add(self.i.yz, o.i.yz),
            },
        }
    }

    /// The same body described in a frame whose origin is at `-p` from this one, i.e. the body
    /// translated by `p`: `h' = h + m p`,
    /// `I' = I + m (|p|^2 1 - p p^T) + 2 (p . h) 1 - p h^T - h p^T`.
    pub fn translate(&self, g: &mut Graph, p: V3) -> BodyInertia {
        let full = self.i.full();
        let h = self.h;
        let pp = dot(g, p, p);
        let mpp = g.mul(self.m, pp);
        let ph = dot(g, p, h);
        let two_ph = {
            let two = g.constant(2.0);
            g.mul(two, ph)
        };
        let diag = g.add(mpp, two_ph);
        let mut out = full;
        for a in 0..3 {
            for b in a..3 {
                let mut v = full[a][b];
                if a == b {
                    v = g.add(v, diag);
                }
                let mpa = g.mul(self.m, p[a]);
                let t = g.mul(mpa, p[b]);
                v = g.sub(v, t);
                let t1 = g.mul(p[a], h[b]);
                let t2 = g.mul(h[a], p[b]);
                let t = g.add(t1, t2);
                v = g.sub(v, t);
                out[a][b] = v;
                out[b][a] = v;
            }
        }
        let mp = vscale(g, self.m, p);
        BodyInertia {
            m: self.m,
            h: vadd(g, h, mp),
            i: Sym3::from_full(&out),
        }
    }

    /// The body rotated by a constant rotation `K`: `h' = K h`, `I' = K I K^T`.
    pub fn rotate_const(&self, g: &mut Graph, k: &C3) -> BodyInertia {
        let full = self.i.full();
        // A = K I, then A K^T.
        let mut a = [[g.zero(); 3]; 3];
        for i in 0..3 {
            let col: V3 = [full[0][i], full[1][i], full[2][i]];
            let kc = cmul(g, k, col);
            for r in 0..3 {
                a[r][i] = kc[r];
            }
        }
        let mut out = a;
        for r in 0..3 {
            let row = cmul(g, k, a[r]);
            out[r] = row;
        }
        BodyInertia {
            m: self.m,
            h: cmul(g, k, self.h),
            i: Sym3::from_full(&out),
        }
    }

    /// The body rotated about z by a symbolic angle, with the double-angle forms
    /// (`C = c^2 - s^2`, `S = 2 s c`):
    /// `I'xx = (xx+yy)/2 + u`, `I'yy = (xx+yy)/2 - u`, `u = C (xx-yy)/2 - S xy`,
    /// `I'xy = S (xx-yy)/2 + C xy`, `I'xz = c xz - s yz`, `I'yz = s xz + c yz`, `I'zz = zz`.
    pub fn rotate_z(&self, g: &mut Graph, rz: &RotZ, dbl: &DoubleAngle) -> BodyInertia {
        let i = &self.i;
        let half = g.constant(0.5);
        let sum = g.add(i.xx, i.yy);
        let half_sum = g.mul(half, sum);
        let diff = g.sub(i.xx, i.yy);
        // u = (C/2) diff - (2 sc) xy ; I'xy = sc diff + C xy
        let a = g.mul(dbl.half_c2, diff);
        let b = g.mul(dbl.s2, i.xy);
        let u = g.sub(a, b);
        let a = g.mul(dbl.sc, diff);
        let b = g.mul(dbl.c2, i.xy);
        let xy = g.add(a, b);
        let xx = g.add(half_sum, u);
        let yy = g.sub(half_sum, u);
        let a = g.mul(rz.c, i.xz);
        let b = g.mul(rz.s, i.yz);
        let xz = g.sub(a, b);
        let a = g.mul(rz.s, i.xz);
        let b = g.mul(rz.c, i.yz);
        let yz = g.add(a, b);
        BodyInertia {
            m: self.m,
            h: rz.apply(g, self.h),
            i: Sym3 {
                xx,
                yy,
                zz: i.zz,
                xy,
                xz,
                yz,
            },
        }
    }

    /// Spatial inertia times a spatial motion `(w, v)` (v = velocity of the frame origin):
    /// `(I_O w + h x v, m v - h x w)`.
    pub fn mul_motion(&self, g: &mut Graph, w: V3, v: V3) -> (V3, V3) {
        let iw = self.i.mul_vec(g, w);
        let hv = cross(g, self.h, v);
        let n = vadd(g, iw, hv);
        let mv = vscale(g, self.m, v);
        let hw = cross(g, self.h, w);
        let f = vsub(g, mv, hw);
        (n, f)
    }
}

/// The products of one joint's sine and cosine that rotating an inertia about z needs, built
/// once per joint and shared.
#[derive(Clone, Copy, Debug)]
pub struct DoubleAngle {
    /// `s c`.
    pub sc: ExprId,
    /// `2 s c = sin(2q)`.
    pub s2: ExprId,
    /// `c^2 - s^2 = cos(2q)`.
    pub c2: ExprId,
    /// `cos(2q) / 2`.
    pub half_c2: ExprId,
}

impl DoubleAngle {
    /// Build the double-angle products of `rz`.
    pub fn new(g: &mut Graph, rz: &RotZ) -> DoubleAngle {
        let sc = g.mul(rz.s, rz.c);
        let two = g.constant(2.0);
        let s2 = g.mul(two, sc);
        let cc = g.mul(rz.c, rz.c);
        let ss = g.mul(rz.s, rz.s);
        let c2 = g.sub(cc, ss);
        let half = g.constant(0.5);
        let half_c2 = g.mul(half, c2);
        DoubleAngle {
            sc,
            s2,
            c2,
            half_c2,
        }
    }
}

/// Name the components of `v` `{stem}_x`, `{stem}_y`, `{stem}_z` (a frame origin `p4`, an
/// angular velocity `w3`, ...) where they are computed values without a name yet; the emitter
/// then binds them under that name.
pub fn name_v3(g: &mut Graph, v: V3, stem: &str) {
    for (e, axis) in v.into_iter().zip(["x", "y", "z"]) {
        name_once(g, e, &format!("{stem}_{axis}"));
    }
}

/// Name `e` if it is a computed value (not a constant or an input) without a name yet.
pub fn name_once(g: &mut Graph, e: ExprId, name: &str) {
    if g.name(e).is_none() && g.as_const(e).is_none() && !matches!(g.node(e), Node::Input(_)) {
        g.set_name(e, name);
    }
}

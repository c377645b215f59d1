//! Test helpers, written apart from the importer: 4x4 homogeneous transforms, a direct walk of
//! the raw `urdf-rs` tree, the emitted spec parsed back with its exact shape, and a chain walk
//! over it.
#![allow(dead_code, clippy::needless_range_loop)]

use std::collections::HashMap;

use serde::Deserialize;

pub type M4 = [[f64; 4]; 4];

pub fn data(name: &str) -> String {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Seeded generator (splitmix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

pub fn identity() -> M4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        m[i][i] = 1.0;
    }
    m
}

pub fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

pub fn translation(v: [f64; 3]) -> M4 {
    let mut m = identity();
    for i in 0..3 {
        m[i][3] = v[i];
    }
    m
}

/// Rotation by `angle` about the unit vector `u` (Rodrigues).
pub fn rotation(u: [f64; 3], angle: f64) -> M4 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = u;
    let mut m = identity();
    let r = [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = r[i][j];
        }
    }
    m
}

/// URDF origin: `Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)`, as a product of elementary rotations.
pub fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> M4 {
    let rx = rotation([1.0, 0.0, 0.0], rpy[0]);
    let ry = rotation([0.0, 1.0, 0.0], rpy[1]);
    let rz = rotation([0.0, 0.0, 1.0], rpy[2]);
    mul(&translation(xyz), &mul(&rz, &mul(&ry, &rx)))
}

pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

pub fn motion(prismatic: bool, axis: [f64; 3], q: f64) -> M4 {
    if prismatic {
        translation([axis[0] * q, axis[1] * q, axis[2] * q])
    } else {
        rotation(axis, q)
    }
}

pub fn max_diff(a: &M4, b: &M4) -> f64 {
    let mut d = 0.0f64;
    for i in 0..3 {
        for j in 0..4 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

// --- the emitted spec, parsed back with its exact shape -----------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub name: String,
    pub placement: String,
    pub gravity: [f64; 3],
    pub joints: Vec<SpecJoint>,
    pub control_point: SpecControlPoint,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecJoint {
    pub name: String,
    pub kind: String,
    pub origin: SpecOrigin,
    pub axis: [f64; 3],
    pub limits: Option<SpecLimits>,
    pub link: SpecLink,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecOrigin {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecLimits {
    pub position: Option<[f64; 2]>,
    pub velocity: Option<f64>,
    pub effort: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecLink {
    pub mass: f64,
    pub com: [f64; 3],
    pub inertia: SpecInertia,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecInertia {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecControlPoint {
    pub frame: String,
    pub offset: [f64; 3],
    pub rpy: [f64; 3],
}

pub fn parse_spec(text: &str) -> Spec {
    toml::from_str(text).unwrap_or_else(|e| panic!("emitted spec does not parse: {e}\n{text}"))
}

/// Joint frames (after their motion) and the tip frame, walking the spec's placements.
pub fn chain_frames(spec: &Spec, q: &[f64]) -> (Vec<M4>, M4) {
    let mut t = identity();
    let mut frames = Vec::new();
    for (j, &qj) in spec.joints.iter().zip(q) {
        t = mul(&t, &origin(j.origin.xyz, j.origin.rpy));
        t = mul(&t, &motion(j.kind == "prismatic", j.axis, qj));
        frames.push(t);
    }
    let cp = &spec.control_point;
    let frame = if cp.frame == "base" {
        identity()
    } else {
        let k = spec
            .joints
            .iter()
            .position(|j| j.name == cp.frame)
            .expect("control point frame names a joint");
        frames[k]
    };
    let tip = mul(&frame, &origin(cp.offset, cp.rpy));
    (frames, tip)
}

// --- the raw URDF, walked directly ----------------------------------------------------------

pub struct Urdf {
    pub robot: urdf_rs::Robot,
    /// Joint index by child link name.
    parent_of: HashMap<String, usize>,
}

impl Urdf {
    pub fn new(text: &str) -> Urdf {
        let robot = urdf_rs::read_from_string(text).expect("test URDF parses");
        let parent_of = robot
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.child.link.clone(), i))
            .collect();
        Urdf { robot, parent_of }
    }

    pub fn root(&self) -> String {
        self.robot
            .links
            .iter()
            .find(|l| !self.parent_of.contains_key(&l.name))
            .unwrap()
            .name
            .clone()
    }

    /// The joints from `base` down to `link`, base first.
    pub fn path(&self, base: &str, link: &str) -> Vec<usize> {
        let mut out = Vec::new();
        let mut l = link.to_string();
        while l != base {
            let j = self.parent_of[&l];
            out.push(j);
            l = self.robot.joints[j].parent.link.clone();
        }
        out.reverse();
        out
    }

    /// Movable joints on the path: the spec's joint order.
    pub fn movable(&self, base: &str, tip: &str) -> Vec<usize> {
        self.path(base, tip)
            .into_iter()
            .filter(|&j| self.robot.joints[j].joint_type != urdf_rs::JointType::Fixed)
            .collect()
    }

    fn joint_transform(&self, j: usize, q: &HashMap<String, f64>) -> M4 {
        let joint = &self.robot.joints[j];
        let o = origin(joint.origin.xyz.0, joint.origin.rpy.0);
        let qj = q.get(&joint.name).copied().unwrap_or(0.0);
        let m = match joint.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                rotation(unit(joint.axis.xyz.0), qj)
            }
            urdf_rs::JointType::Prismatic => motion(true, unit(joint.axis.xyz.0), qj),
            _ => identity(),
        };
        mul(&o, &m)
    }

    /// The pose of `link` in `base`'s frame, with the named joints at `q`, all others at 0.
    pub fn pose(&self, base: &str, link: &str, q: &HashMap<String, f64>) -> M4 {
        let mut t = identity();
        for j in self.path(base, link) {
            t = mul(&t, &self.joint_transform(j, q));
        }
        t
    }

    /// Every link below `link` (itself included).
    pub fn subtree(&self, link: &str) -> Vec<String> {
        let mut out = vec![link.to_string()];
        let mut i = 0;
        while i < out.len() {
            for j in &self.robot.joints {
                if j.parent.link == out[i] {
                    out.push(j.child.link.clone());
                }
            }
            i += 1;
        }
        out
    }
}

/// A body: mass, centre of mass, inertia (about the com, or about the origin for a composite).
pub type Body = (f64, [f64; 3], [[f64; 3]; 3]);

/// Mass, centre of mass and inertia about the base origin of a set of bodies
/// `(mass, com in base, inertia about com in base axes)`.
pub fn composite(parts: &[Body]) -> Body {
    let mut m = 0.0;
    let mut mc = [0.0; 3];
    let mut i = [[0.0; 3]; 3];
    for (pm, c, ic) in parts {
        m += pm;
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        for a in 0..3 {
            mc[a] += pm * c[a];
            for b in 0..3 {
                i[a][b] += ic[a][b] + pm * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
            }
        }
    }
    let com = if m > 0.0 { mc.map(|x| x / m) } else { [0.0; 3] };
    (m, com, i)
}

/// `R I R^T` with `R` the rotation block of `t`.
pub fn rotate(t: &M4, i: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            for k in 0..3 {
                for l in 0..3 {
                    out[a][b] += t[a][k] * i[k][l] * t[b][l];
                }
            }
        }
    }
    out
}

pub fn apply(t: &M4, p: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for a in 0..3 {
        out[a] = t[a][3] + t[a][0] * p[0] + t[a][1] * p[1] + t[a][2] * p[2];
    }
    out
}

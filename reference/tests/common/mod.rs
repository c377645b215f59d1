//! Shared helpers of the reference tests: spec loading, a seeded RNG, random chains, finite
//! differences and matrix comparisons.
#![allow(dead_code)]

use faer::Mat;
use vjoint_model::{
    Attachment, ChainJoint, ControlPoint, DhConvention, DhRow, Joint, JointKind, JointPlacement,
    Limits, Link, Model, Placement, TaskRow, UrdfPlacement, VirtualJoint,
};

/// A shipped spec from `generated/robots/`.
pub fn spec(name: &str) -> Model {
    let path = format!(
        "{}/../generated/robots/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    vjoint_model::load(&path)
        .unwrap_or_else(|e| panic!("{path}: {e:?}"))
        .model
}

/// SplitMix64: small, seeded, deterministic.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform integer in [lo, hi] (inclusive).
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
    pub fn coin(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub fn vec3(&mut self, s: f64) -> [f64; 3] {
        [self.range(-s, s), self.range(-s, s), self.range(-s, s)]
    }
    pub fn unit3(&mut self) -> [f64; 3] {
        loop {
            let v = self.vec3(1.0);
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.2 && n <= 1.0 {
                return [v[0] / n, v[1] / n, v[2] / n];
            }
        }
    }
}

/// Random rotation matrix (row-major) from a random axis and angle.
fn random_rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    let t = vjoint_reference::Transform::rotation_about(rng.unit3(), rng.range(-3.0, 3.0));
    t.rotation
}

/// A random symmetric positive definite inertia `R diag(d) R^T`.
fn random_inertia(rng: &mut Rng) -> [[f64; 3]; 3] {
    let r = random_rotation(rng);
    let d = [
        rng.range(0.01, 0.2),
        rng.range(0.01, 0.2),
        rng.range(0.01, 0.2),
    ];
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum();
        }
    }
    out
}

/// Options of [`random_model`].
pub struct RandomOptions {
    /// Maximum number of random virtual joints.
    pub max_virtual: usize,
    /// Task rows: `None` for all six.
    pub task_rows: Option<Vec<TaskRow>>,
}

impl Default for RandomOptions {
    fn default() -> Self {
        RandomOptions {
            max_virtual: 4,
            task_rows: None,
        }
    }
}

/// A random URDF-style placement: origin anywhere within 0.5 m, its rpy a mix of right angles
/// (multiples of pi/2, as written by hand) and general angles, the axis along a signed frame
/// axis or in a general direction.
pub fn random_urdf_placement(rng: &mut Rng) -> UrdfPlacement {
    let angle = |rng: &mut Rng| {
        if rng.coin(0.5) {
            rng.int(0, 7) as f64 * std::f64::consts::FRAC_PI_2 - 2.0 * std::f64::consts::PI
        } else {
            rng.range(-3.0, 3.0)
        }
    };
    let axis = if rng.coin(0.6) {
        let mut a = [0.0; 3];
        a[rng.int(0, 2)] = if rng.coin(0.5) { 1.0 } else { -1.0 };
        a
    } else {
        rng.unit3()
    };
    UrdfPlacement {
        xyz: rng.vec3(0.5),
        rpy: [angle(rng), angle(rng), angle(rng)],
        axis,
    }
}

/// A random chain: 2..8 real joints (mixed revolute/prismatic), placed by either DH convention
/// or URDF-style origins and axes (a third each), random virtual joints at random attachments
/// (including the base), random control point (with a random orientation).
pub fn random_model(rng: &mut Rng, opts: &RandomOptions) -> Model {
    let n = rng.int(2, 8);
    let dh = match rng.int(0, 2) {
        0 => Placement::Dh(DhConvention::Modified),
        1 => Placement::Dh(DhConvention::Standard),
        _ => Placement::Urdf,
    };
    let joints: Vec<Joint> = (0..n)
        .map(|i| Joint {
            name: format!("q{}", i + 1),
            kind: if rng.coin(0.7) {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            },
            placement: match dh {
                Placement::Dh(_) => JointPlacement::Dh(DhRow {
                    a: rng.range(-0.5, 0.5),
                    alpha: rng.range(-3.0, 3.0),
                    d: rng.range(-0.5, 0.5),
                    theta: rng.range(-3.0, 3.0),
                }),
                Placement::Urdf => JointPlacement::Urdf(random_urdf_placement(rng)),
            },
            rotor_inertia: if rng.coin(0.5) {
                rng.range(0.0, 0.5)
            } else {
                0.0
            },
            limits: Limits::default(),
            link: Link {
                mass: rng.range(0.2, 3.0),
                com: rng.vec3(0.3),
                inertia: random_inertia(rng),
            },
        })
        .collect();
    let nv = rng.int(0, opts.max_virtual);
    let virtual_joints: Vec<VirtualJoint> = (0..nv)
        .map(|i| VirtualJoint {
            name: format!("v{}", i + 1),
            kind: if rng.coin(0.5) {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            },
            after: if rng.coin(0.25) {
                Attachment::Base
            } else {
                Attachment::Joint(rng.int(0, n - 1))
            },
            axis: rng.unit3(),
            origin: rng.vec3(0.3),
            inertia: rng.range(0.5, 5.0),
            stiffness: 1.0,
            damping: 1.0,
        })
        .collect();
    let control_point = ControlPoint {
        frame: if rng.coin(0.1) {
            Attachment::Base
        } else if rng.coin(0.5) {
            Attachment::Joint(n - 1)
        } else {
            Attachment::Joint(rng.int(0, n - 1))
        },
        offset: rng.vec3(0.3),
        rpy: if rng.coin(0.5) {
            [0.0; 3]
        } else {
            [
                rng.range(-3.0, 3.0),
                rng.range(-1.5, 1.5),
                rng.range(-3.0, 3.0),
            ]
        },
    };
    let task_rows = opts
        .task_rows
        .clone()
        .unwrap_or_else(|| TaskRow::ALL.to_vec());
    build_model(
        "random",
        dh,
        joints,
        virtual_joints,
        control_point,
        task_rows,
    )
}

/// A `Model` with its chain built from the attachments: base virtuals first, then each real
/// joint followed by the virtual joints on its link (in listing order).
pub fn build_model(
    name: &str,
    placement: Placement,
    joints: Vec<Joint>,
    virtual_joints: Vec<VirtualJoint>,
    control_point: ControlPoint,
    task_rows: Vec<TaskRow>,
) -> Model {
    let mut chain = Vec::new();
    let on = |att: Attachment| {
        virtual_joints
            .iter()
            .enumerate()
            .filter(move |(_, v)| v.after == att)
            .map(|(i, _)| ChainJoint::Virtual(i))
    };
    chain.extend(on(Attachment::Base));
    for i in 0..joints.len() {
        chain.push(ChainJoint::Real(i));
        chain.extend(on(Attachment::Joint(i)));
    }
    Model {
        name: name.to_string(),
        placement,
        gravity: [0.0, 0.0, -9.81],
        joints,
        virtual_joints,
        chain,
        control_point,
        task_rows,
    }
}

/// Random augmented configuration: real joints in [-pi, pi] (prismatic in [-0.5, 0.5]),
/// virtual joints in [-virt, virt].
pub fn random_q(rng: &mut Rng, model: &Model, virt: f64) -> Vec<f64> {
    model
        .chain
        .iter()
        .map(|c| match *c {
            ChainJoint::Real(i) => match model.joints[i].kind {
                JointKind::Revolute => rng.range(-std::f64::consts::PI, std::f64::consts::PI),
                JointKind::Prismatic => rng.range(-0.5, 0.5),
            },
            ChainJoint::Virtual(_) => rng.range(-virt, virt),
        })
        .collect()
}

/// Random velocity vector in [-s, s]^len.
pub fn random_vec(rng: &mut Rng, len: usize, s: f64) -> Vec<f64> {
    (0..len).map(|_| rng.range(-s, s)).collect()
}

/// `q + t * dir`.
pub fn along(q: &[f64], dir: &[f64], t: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(a, b)| a + t * b).collect()
}

/// `q + t e_j`.
pub fn bump(q: &[f64], j: usize, t: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    out[j] += t;
    out
}

/// Largest absolute entry difference of two equally sized matrices.
pub fn max_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!(
        (a.nrows(), a.ncols()),
        (b.nrows(), b.ncols()),
        "shape mismatch"
    );
    let mut worst = 0.0_f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    worst
}

/// Largest absolute entry difference of two slices.
pub fn max_diff_vec(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Largest absolute entry of a matrix.
pub fn max_abs(a: &Mat<f64>) -> f64 {
    max_diff(a, &Mat::zeros(a.nrows(), a.ncols()))
}

/// Smallest singular value.
pub fn min_singular_value(a: &Mat<f64>) -> f64 {
    let s = a.singular_values().expect("svd converges");
    s.into_iter().fold(f64::INFINITY, f64::min)
}

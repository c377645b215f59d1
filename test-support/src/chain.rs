//! Random chains built directly as [`Model`]s (no spec text), and configuration helpers.
//!
//! For random *specs* that go through the parser and the validator, see [`crate::spec`].

use vjoint_model::{
    Attachment, ChainJoint, ControlPoint, DhConvention, DhRow, Joint, JointKind, JointPlacement,
    Limits, Link, Model, Placement, TwistRow, UrdfPlacement, VirtualJoint,
};

use crate::Rng;
use crate::pose::random_inertia_matrix;

/// Options of [`random_model`].
#[derive(Clone, Debug)]
pub struct RandomOptions {
    /// Maximum number of random virtual joints.
    pub max_virtual: usize,
    /// Task rows: `None` for all six.
    pub task_rows: Option<Vec<TwistRow>>,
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
                inertia: random_inertia_matrix(rng, 0.01, 0.2),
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
        .unwrap_or_else(|| TwistRow::ALL.to_vec());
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
    task_rows: Vec<TwistRow>,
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

/// Random augmented configuration: real joints in [-pi, pi) (prismatic in [-0.5, 0.5)),
/// virtual joints in [-virt, virt).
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

/// Random vector in [-s, s)^len.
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

//! Random robot specs written as TOML text, so that every model goes through the spec parser
//! and the validator.
//!
//! For random models built directly, see [`crate::chain`].

use std::f64::consts::PI;
use std::fmt::Write as _;

use vjoint_model::Model;

use crate::Rng;
use crate::pose::rotation;

/// One `[[joints]]` table.
#[derive(Clone, Debug)]
pub struct JointDesc {
    /// Revolute (else prismatic).
    pub revolute: bool,
    /// DH `a` (m).
    pub a: f64,
    /// DH `alpha` (rad).
    pub alpha: f64,
    /// DH `d` (m).
    pub d: f64,
    /// DH `theta` offset (rad).
    pub theta: f64,
    /// Reflected rotor inertia.
    pub rotor: f64,
    /// Link mass (kg).
    pub mass: f64,
    /// Link centre of mass in its frame (m).
    pub com: [f64; 3],
    /// `xx yy zz xy xz yz`.
    pub inertia: [f64; 6],
}

/// One `[[virtual_joints]]` table.
#[derive(Clone, Debug)]
pub struct VirtualDesc {
    /// Revolute (else prismatic).
    pub revolute: bool,
    /// `None`: the base; `Some(i)`: real joint `i`.
    pub after: Option<usize>,
    /// Axis in the carrying link's frame (not normalised).
    pub axis: [f64; 3],
    /// A point on the axis.
    pub origin: [f64; 3],
    /// Its own diagonal entry of M.
    pub inertia: f64,
    /// Stiffness of the null-space potential.
    pub stiffness: f64,
}

/// A whole spec, rendered to TOML by [`SpecDesc::to_toml`].
#[derive(Clone, Debug)]
pub struct SpecDesc {
    /// The robot's name.
    pub name: String,
    /// Modified (Craig) DH, else standard.
    pub modified: bool,
    /// `None`: the default gravity (key omitted).
    pub gravity: Option<[f64; 3]>,
    /// The real joints.
    pub joints: Vec<JointDesc>,
    /// The virtual joints.
    pub virtuals: Vec<VirtualDesc>,
    /// `None`: the base.
    pub cp_frame: Option<usize>,
    /// Control-point offset in its frame (m).
    pub cp_offset: [f64; 3],
    /// `None`: all six rows (no `[task]` table).
    pub task: Option<Vec<&'static str>>,
}

/// Shortest round-trip float literal that TOML accepts.
pub fn f(x: f64) -> String {
    format!("{x:?}")
}

/// A 3-vector as a TOML array.
pub fn v3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", f(v[0]), f(v[1]), f(v[2]))
}

impl SpecDesc {
    /// The spec as TOML text.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "name = {:?}", self.name);
        let _ = writeln!(
            s,
            "dh = {:?}",
            if self.modified {
                "modified"
            } else {
                "standard"
            }
        );
        if let Some(g) = self.gravity {
            let _ = writeln!(s, "gravity = {}", v3(g));
        }
        for (i, j) in self.joints.iter().enumerate() {
            let _ = writeln!(s, "\n[[joints]]\nname = \"q{}\"", i + 1);
            let _ = writeln!(
                s,
                "kind = {:?}",
                if j.revolute { "revolute" } else { "prismatic" }
            );
            // Zero entries are left out now and then, so the defaults are exercised.
            for (key, val) in [
                ("a", j.a),
                ("alpha", j.alpha),
                ("d", j.d),
                ("theta", j.theta),
            ] {
                if val != 0.0 || i % 2 == 0 {
                    let _ = writeln!(s, "{key} = {}", f(val));
                }
            }
            if j.rotor != 0.0 || i % 3 == 0 {
                let _ = writeln!(s, "rotor_inertia = {}", f(j.rotor));
            }
            let _ = writeln!(s, "[joints.link]\nmass = {}", f(j.mass));
            let _ = writeln!(s, "com = {}", v3(j.com));
            let keys = ["xx", "yy", "zz", "xy", "xz", "yz"];
            let parts: Vec<String> = keys
                .iter()
                .zip(j.inertia)
                .filter(|(_, v)| *v != 0.0)
                .map(|(k, v)| format!("{k} = {}", f(v)))
                .collect();
            let _ = writeln!(s, "inertia = {{ {} }}", parts.join(", "));
        }
        for (i, v) in self.virtuals.iter().enumerate() {
            let _ = writeln!(s, "\n[[virtual_joints]]\nname = \"v{}\"", i + 1);
            let _ = writeln!(
                s,
                "kind = {:?}",
                if v.revolute { "revolute" } else { "prismatic" }
            );
            match v.after {
                None => {
                    let _ = writeln!(s, "after = \"base\"");
                }
                Some(k) => {
                    let _ = writeln!(s, "after = \"q{}\"", k + 1);
                }
            }
            let _ = writeln!(s, "axis = {}", v3(v.axis));
            if v.origin != [0.0; 3] {
                let _ = writeln!(s, "origin = {}", v3(v.origin));
            }
            let _ = writeln!(s, "inertia = {}", f(v.inertia));
            let _ = writeln!(s, "stiffness = {}", f(v.stiffness));
        }
        let _ = writeln!(s, "\n[control_point]");
        match self.cp_frame {
            None => {
                let _ = writeln!(s, "frame = \"base\"");
            }
            Some(k) => {
                let _ = writeln!(s, "frame = \"q{}\"", k + 1);
            }
        }
        let _ = writeln!(s, "offset = {}", v3(self.cp_offset));
        if let Some(rows) = &self.task {
            let rows: Vec<String> = rows.iter().map(|r| format!("{r:?}")).collect();
            let _ = writeln!(s, "\n[task]\nrows = [{}]", rows.join(", "));
        }
        s
    }

    /// Parse and validate the rendered TOML (panics with the text on failure).
    pub fn model(&self) -> Model {
        let text = self.to_toml();
        match vjoint_model::from_toml_str(&text, "random.toml") {
            Ok(c) => c.model,
            Err(e) => panic!("random spec rejected: {e:?}\n{text}"),
        }
    }
}

/// A random positive definite inertia `R diag(d) R^T` as `xx yy zz xy xz yz`; diagonal
/// (principal axes along the link frame) with probability `p_diag`.
pub fn random_inertia(rng: &mut Rng, p_diag: f64) -> [f64; 6] {
    let d = [
        rng.range(0.005, 0.3),
        rng.range(0.005, 0.3),
        rng.range(0.005, 0.3),
    ];
    if rng.coin(p_diag) {
        return [d[0], d[1], d[2], 0.0, 0.0, 0.0];
    }
    let axis = rng.unit3();
    let r = rotation(axis, rng.range(-PI, PI));
    let e = |i: usize, j: usize| (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum::<f64>();
    [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]
}

/// The six task rows, in twist order.
pub const ROWS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// A random joint: revolute with probability `p_rev`.
pub fn random_joint(rng: &mut Rng, p_rev: f64) -> JointDesc {
    JointDesc {
        revolute: rng.coin(p_rev),
        a: rng.length(0.3, 0.5),
        alpha: rng.angle(0.6),
        d: rng.length(0.3, 0.5),
        theta: rng.angle(0.4),
        rotor: if rng.coin(0.4) {
            0.0
        } else {
            rng.range(0.0, 1.0)
        },
        mass: rng.range(0.1, 5.0),
        com: if rng.coin(0.15) {
            [0.0; 3]
        } else {
            rng.vec3(0.3)
        },
        inertia: random_inertia(rng, 0.3),
    }
}

/// A random virtual joint on the base or on one of `n` real links.
pub fn random_virtual(rng: &mut Rng, n: usize) -> VirtualDesc {
    let axis = if rng.coin(0.5) {
        let mut a = [0.0; 3];
        a[rng.int(0, 2)] = if rng.coin(0.5) { 1.0 } else { -1.0 };
        a
    } else {
        // Not normalised: the loader normalises it.
        rng.direction()
    };
    VirtualDesc {
        revolute: rng.coin(0.5),
        after: if rng.coin(0.3) {
            None
        } else {
            Some(rng.int(0, n - 1))
        },
        axis,
        origin: if rng.coin(0.3) {
            [0.0; 3]
        } else {
            rng.vec3(0.3)
        },
        inertia: rng.range(0.2, 20.0),
        stiffness: rng.range(0.0, 100.0),
    }
}

/// A random non-empty subset of the six task rows in random order.
pub fn random_task(rng: &mut Rng) -> Vec<&'static str> {
    let mut rows = ROWS.to_vec();
    for i in (1..rows.len()).rev() {
        rows.swap(i, rng.int(0, i));
    }
    let k = rng.int(1, 6);
    rows.truncate(k);
    rows
}

/// A random chain with `n` real and `nv` virtual joints.
pub fn random_spec(rng: &mut Rng, name: &str, n: usize, nv: usize) -> SpecDesc {
    let joints = (0..n).map(|_| random_joint(rng, 0.7)).collect();
    let virtuals = (0..nv).map(|_| random_virtual(rng, n)).collect();
    let cp_frame = if rng.coin(0.75) {
        Some(n - 1)
    } else if rng.coin(0.85) {
        Some(rng.int(0, n - 1))
    } else {
        None
    };
    SpecDesc {
        name: name.to_string(),
        modified: rng.coin(0.5),
        gravity: if rng.coin(0.7) {
            None
        } else {
            Some(rng.vec3(10.0))
        },
        joints,
        virtuals,
        cp_frame,
        cp_offset: if rng.coin(0.2) {
            [0.0; 3]
        } else {
            rng.vec3(0.3)
        },
        task: if rng.coin(0.4) {
            None
        } else {
            Some(random_task(rng))
        },
    }
}

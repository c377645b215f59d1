//! Regrouped inertial parameters (Khalil & Kleinfinger 1987; Gautier & Khalil 1990): the part
//! of a link's inertia that a revolute joint cannot feel, moved into the link before it.
//!
//! Link `j`'s ten inertial parameters about its body origin split into a part that is symmetric
//! about the joint axis `z` (mass `m`, first moment `(0, 0, h_z)`, rotational inertia
//! `diag(a, a, 0)`) and the rest. The symmetric part's spatial inertia is unchanged by a
//! rotation about `z` and it has no momentum in the joint's own motion (`I S = 0`), so it moves
//! exactly as if it were fixed to link `j - 1`, and its force has no component along the joint
//! (`S . f = 0`): every torque is the same with it carried, through the constant part of the
//! joint's transform, into link `j - 1`'s parameters. With `a = YY` link `j` keeps
//! `XX - YY, 0, ZZ, XY, XZ, YZ, MX, MY` and no mass; carried in from the tip, the wrist's
//! nearly symmetric links shrink to a few products.
//!
//! The move is exact for every `q`, `qd`, `qdd` and gravity, so the Newton-Euler passes (`g`,
//! `b`, the inverse dynamics) may use these parameters in place of the links' own. It needs
//! nothing between the two bodies: no virtual joint may ride on link `j - 1` (it would move
//! link `j` relative to it); into the base, where no virtual joint rides on it, the part
//! drops out.
//!
//! The regrouped parameters are numbers computed here, not polynomials the graph folds: each
//! one that differs from the link's own is defined in the graph as a derived parameter
//! ([`Graph::define_parameter`]) named in Khalil's notation with `R` for regrouped (`XXR3`,
//! `ZZR2`, `MXR2`, `MR1`; `XGR1`, `XXGR1` for the centre of mass and the inertia about it,
//! where the force is taken there), documented by what it folds and, where short, by its
//! expression over the spec's parameters (followed alongside the numbers).

use super::robot::SymRobot;
use super::spatial::{C3, cmatmul, cmatvec, transpose};
use crate::expr::{Graph, Label};
use vjoint_model::JointKind;

/// A link's inertial parameters as numbers, in its body frame: mass, first moment of mass
/// about the origin `h = m c`, rotational inertia about the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkParams {
    /// Mass.
    pub m: f64,
    /// First moment of mass about the body origin.
    pub h: [f64; 3],
    /// Rotational inertia about the body origin.
    pub io: C3,
}

impl LinkParams {
    /// No mass at all.
    pub const ZERO: LinkParams = LinkParams {
        m: 0.0,
        h: [0.0; 3],
        io: [[0.0; 3]; 3],
    };

    /// From mass, centre of mass and the inertia about it (parallel-axis theorem).
    pub fn from_com(m: f64, com: [f64; 3], ic: &C3) -> LinkParams {
        LinkParams {
            m: 0.0,
            h: [0.0; 3],
            io: *ic,
        }
        .plus(&LinkParams::point(m).translated(com))
    }

    /// A point mass at the origin.
    fn point(m: f64) -> LinkParams {
        LinkParams {
            m,
            ..LinkParams::ZERO
        }
    }

    /// The sum of two bodies' parameters in one frame.
    pub fn plus(&self, o: &LinkParams) -> LinkParams {
        let mut io = self.io;
        for a in 0..3 {
            for b in 0..3 {
                io[a][b] += o.io[a][b];
            }
        }
        LinkParams {
            m: self.m + o.m,
            h: [0, 1, 2].map(|i| self.h[i] + o.h[i]),
            io,
        }
    }

    /// The body translated by `p` (as [`super::spatial::BodyInertia::translate`]):
    /// `h' = h + m p`, `I' = I + m (|p|^2 1 - p p^T) + 2 (p . h) 1 - p h^T - h p^T`.
    pub fn translated(&self, p: [f64; 3]) -> LinkParams {
        let pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        let ph = p[0] * self.h[0] + p[1] * self.h[1] + p[2] * self.h[2];
        let mut io = self.io;
        for a in 0..3 {
            for b in 0..3 {
                let diag = if a == b { self.m * pp + 2.0 * ph } else { 0.0 };
                io[a][b] += diag - self.m * p[a] * p[b] - (p[a] * self.h[b] + self.h[a] * p[b]);
            }
        }
        LinkParams {
            m: self.m,
            h: [0, 1, 2].map(|i| self.h[i] + self.m * p[i]),
            io,
        }
    }

    /// The body rotated by `k`: `h' = K h`, `I' = K I K^T`.
    pub fn rotated(&self, k: &C3) -> LinkParams {
        LinkParams {
            m: self.m,
            h: cmatvec(k, self.h),
            io: cmatmul(&cmatmul(k, &self.io), &transpose(k)),
        }
    }

    /// The centre of mass and the inertia about it, for a body with mass.
    pub fn about_com(&self) -> Option<([f64; 3], C3)> {
        if self.m <= 0.0 {
            return None;
        }
        let c = self.h.map(|x| x / self.m);
        let back = LinkParams::point(self.m).translated(c);
        let mut ic = self.io;
        for a in 0..3 {
            for b in 0..3 {
                ic[a][b] -= back.io[a][b];
            }
        }
        Some((c, ic))
    }

    /// The part symmetric about `z` that a revolute joint about `z` cannot feel:
    /// `(m, (0, 0, h_z), diag(YY, YY, 0))`.
    fn axisymmetric_part(&self) -> LinkParams {
        let a = self.io[1][1];
        LinkParams {
            m: self.m,
            h: [0.0, 0.0, self.h[2]],
            io: [[a, 0.0, 0.0], [0.0, a, 0.0], [0.0, 0.0, 0.0]],
        }
    }

    fn minus(&self, o: &LinkParams) -> LinkParams {
        LinkParams {
            m: self.m - o.m,
            h: [0, 1, 2].map(|i| self.h[i] - o.h[i]),
            io: [0, 1, 2].map(|a| [0, 1, 2].map(|b| self.io[a][b] - o.io[a][b])),
        }
    }
}

/// The link parameters the Newton-Euler passes use: each link's own, with the axisymmetric
/// part of every revolute link carried into the link before it where nothing rides between
/// them (see the module documentation), from the tip inward. Every parameter that differs from
/// the link's own is defined in `g` as a derived parameter (`XXR3`, ...).
pub fn regrouped(g: &mut Graph, robot: &SymRobot) -> Vec<LinkParams> {
    let own: Vec<LinkParams> = robot
        .joints
        .iter()
        .map(|j| LinkParams::from_com(j.mass, j.com, &j.ic))
        .collect();
    let mut p = own.clone();
    let mut history = vec![Regrouping::default(); p.len()];
    // The joints whose symmetric part moves, tip inward.
    let mut moves = Vec::new();
    for r in (0..p.len()).rev() {
        let j = &robot.joints[r];
        if j.kind != JointKind::Revolute {
            continue;
        }
        // the chain position just before joint r: the previous real joint (or the base)
        let adjacent = match r {
            0 => j.chain_index == 0,
            _ => j.chain_index == robot.joints[r - 1].chain_index + 1,
        };
        // a revolute joint's offset along its axis is a constant
        let Some(dz) = g.as_const(j.dz) else {
            continue;
        };
        if !adjacent {
            continue;
        }
        let sym = p[r].axisymmetric_part();
        p[r] = p[r].minus(&sym);
        history[r].moved_out = true;
        moves.push(r);
        if r > 0 {
            // into the parent's frame: along the axis by dz, the constant K, then p_K
            let moved = sym
                .translated([0.0, 0.0, dz])
                .rotated(&j.k)
                .translated(j.p_k);
            p[r - 1] = p[r - 1].plus(&moved);
            history[r - 1].carried_to = Some(history[r].carried_to.unwrap_or(r));
        }
    }
    // The passes call this again on the same graph: the labels are followed only while a
    // regrouped parameter still lacks one.
    if (0..p.len()).any(|r| lacks_label(g, &own[r], &p[r])) {
        let labels = regrouped_labels(g, robot, &moves);
        for r in 0..p.len() {
            define_regrouped(g, r, &own[r], &p[r], &labels[r], history[r]);
        }
    }
    p
}

/// Whether one of the parameters [`define_regrouped`] would define for a link (those of `p`
/// that differ from `own`, and its centre-of-mass form) has no label in `g` yet.
fn lacks_label(g: &Graph, own: &LinkParams, p: &LinkParams) -> bool {
    let lacks = |v: f64, was: f64| v.to_bits() != was.to_bits() && g.label_of_value(v).is_none();
    let any3 = |f: &dyn Fn(usize, usize) -> bool| (0..3).any(|a| (0..3).any(|b| f(a, b)));
    if lacks(p.m, own.m)
        || (0..3).any(|a| lacks(p.h[a], own.h[a]))
        || any3(&|a, b| lacks(p.io[a][b], own.io[a][b]))
    {
        return true;
    }
    let Some((c, ic)) = p.about_com() else {
        return false;
    };
    let (c0, ic0) = own.about_com().unwrap_or(([0.0; 3], [[0.0; 3]; 3]));
    (0..3).any(|a| lacks(c[a], c0[a])) || any3(&|a, b| lacks(ic[a][b], ic0[a][b]))
}

/// The labels of the regrouped parameters: [`regrouped`]'s `moves` (tip inward) replayed on
/// the links' own labels.
fn regrouped_labels(g: &Graph, robot: &SymRobot, moves: &[usize]) -> Vec<ParamLabels> {
    let mut labels: Vec<ParamLabels> = (0..robot.joints.len())
        .map(|r| ParamLabels::of_link(robot, r))
        .collect();
    for &r in moves {
        let j = &robot.joints[r];
        let sym = labels[r].axisymmetric_part();
        labels[r] = labels[r].minus(&sym);
        if r > 0 {
            let along = [
                Some(Label::number(0.0)),
                Some(Label::number(0.0)),
                g.label(j.dz),
            ];
            let offset = j.p_k.map(|x| g.label_of_value(x));
            let moved = sym.translated(&along).rotated(&j.k).translated(&offset);
            labels[r - 1] = labels[r - 1].plus(&moved);
        }
    }
    labels
}

/// What the regrouping did to one link: whether its axisymmetric part moved out, and the last
/// link (0-based) whose parts it carries (from the next link on).
#[derive(Clone, Copy, Debug, Default)]
struct Regrouping {
    moved_out: bool,
    carried_to: Option<usize>,
}

/// Khalil's names of the first moments and the inertia entries, with `R` for regrouped.
const MOMENT_NAMES: [&str; 3] = ["MXR", "MYR", "MZR"];
/// See [`MOMENT_NAMES`].
const INERTIA_NAMES: [[&str; 3]; 3] = [
    ["XXR", "XYR", "XZR"],
    ["XYR", "YYR", "YZR"],
    ["XZR", "YZR", "ZZR"],
];
/// The centre of mass of a regrouped link and the inertia about it (`G` for the centre of
/// mass).
const COM_NAMES: [&str; 3] = ["XGR", "YGR", "ZGR"];
/// See [`COM_NAMES`].
const INERTIA_COM_NAMES: [[&str; 3]; 3] = [
    ["XXGR", "XYGR", "XZGR"],
    ["XYGR", "YYGR", "YZGR"],
    ["XZGR", "YZGR", "ZZGR"],
];
/// Longest expression a regrouped parameter's documentation writes out.
const EXPRESSION_LEN: usize = 72;

/// Define each of link `r`'s regrouped parameters `p` that differs from its own `own` as a
/// derived parameter of `g` (`XXR3` ...), with what it folds (`history`) and its expression
/// (`labels`) where short; and, for a link with mass, its centre of mass and the inertia about
/// it (the force may be taken there).
fn define_regrouped(
    g: &mut Graph,
    r: usize,
    own: &LinkParams,
    p: &LinkParams,
    labels: &ParamLabels,
    history: Regrouping,
) {
    if !history.moved_out && history.carried_to.is_none() {
        return;
    }
    let joint = r + 1;
    let what = regrouping_words(r, history);
    let short = |l: &Option<Label>| l.clone().filter(|l| l.render().len() <= EXPRESSION_LEN);
    let define = |g: &mut Graph, name: &str, quantity: &str, v: f64, was: f64, l: Lab| {
        if v.to_bits() != was.to_bits() {
            let description = format!("link {joint}'s {quantity},\n{what}");
            g.define_parameter(&format!("{name}{joint}"), v, description, l);
        }
    };
    define(g, "MR", "mass (kg)", p.m, own.m, short(&labels.m));
    for a in 0..3 {
        let quantity = format!(
            "first moment of mass `{}` about its origin (kg m)",
            &MOMENT_NAMES[a][..2]
        );
        define(
            g,
            MOMENT_NAMES[a],
            &quantity,
            p.h[a],
            own.h[a],
            short(&labels.h[a]),
        );
    }
    for a in 0..3 {
        for b in a..3 {
            let n = INERTIA_NAMES[a][b];
            let quantity = format!("inertia `{}` about its origin (kg m^2)", &n[..2]);
            define(
                g,
                n,
                &quantity,
                p.io[a][b],
                own.io[a][b],
                short(&labels.io[a][b]),
            );
        }
    }
    let Some((c, ic)) = p.about_com() else {
        return;
    };
    let (c0, ic0) = own.about_com().unwrap_or(([0.0; 3], [[0.0; 3]; 3]));
    for a in 0..3 {
        let quantity = format!("centre of mass `{}` (m)", &COM_NAMES[a][..1]);
        define(g, COM_NAMES[a], &quantity, c[a], c0[a], None);
    }
    for a in 0..3 {
        for b in a..3 {
            let n = INERTIA_COM_NAMES[a][b];
            let quantity = format!("inertia `{}` about its centre of mass (kg m^2)", &n[..2]);
            define(g, n, &quantity, ic[a][b], ic0[a][b], None);
        }
    }
}

/// What the regrouping did to link `r` (0-based), in words: one clause a line.
fn regrouping_words(r: usize, history: Regrouping) -> String {
    let joint = r + 1;
    let mut parts = Vec::new();
    if history.moved_out {
        parts.push(if r == 0 {
            format!("less its part symmetric about joint {joint}'s axis (no joint feels it)")
        } else {
            format!("less its part symmetric about joint {joint}'s axis (carried into link {r})")
        });
    }
    if let Some(last) = history.carried_to {
        let links = match last - r {
            1 => format!("part of link {}", r + 2),
            2 => format!("parts of links {} and {}", r + 2, r + 3),
            _ => format!("parts of links {} to {}", r + 2, last + 1),
        };
        parts.push(format!("with the symmetric {links} carried in"));
    }
    parts.join(",\n")
}

/// A label or none (unknown).
type Lab = Option<Label>;

fn add(a: &Lab, b: &Lab) -> Lab {
    a.as_ref()?.add(b.as_ref()?)
}

fn sub(a: &Lab, b: &Lab) -> Lab {
    a.as_ref()?.sub(b.as_ref()?)
}

/// `a * b`: zero if either is a known zero.
fn mul(a: &Lab, b: &Lab) -> Lab {
    let zero = |x: &Lab| x.as_ref().is_some_and(Label::is_zero);
    if zero(a) || zero(b) {
        return Some(Label::number(0.0));
    }
    a.as_ref()?.mul(b.as_ref()?)
}

fn number(c: f64) -> Lab {
    Some(Label::number(c))
}

/// The labels of a link's parameters ([`LinkParams`]): polynomials over the spec's
/// parameters, `None` where unknown. They follow the numbers through the regrouping, in the
/// same operations, so that each regrouped parameter can say what it folds.
#[derive(Clone, Debug)]
struct ParamLabels {
    m: Lab,
    h: [Lab; 3],
    io: [[Lab; 3]; 3],
}

impl ParamLabels {
    /// The labels of link `r`'s own parameters (as [`LinkParams::from_com`] folds them and
    /// [`Graph::label_link`] labels them): mass `m{j}`, centre of mass `rc{j}x` ..., inertia
    /// `Ixx{j}` ... about it (unknown where a post transform moved them), zero where zero.
    fn of_link(robot: &SymRobot, r: usize) -> ParamLabels {
        const AXES: [&str; 3] = ["x", "y", "z"];
        let j = &robot.joints[r];
        let joint = r + 1;
        let known = |v: f64, name: String| {
            if v == 0.0 {
                number(0.0)
            } else {
                j.spec_inertia.then(|| Label::parameter(&name))
            }
        };
        let m = if j.mass == 0.0 {
            number(0.0)
        } else {
            Some(Label::parameter(&format!("m{joint}")))
        };
        let c: [Lab; 3] = std::array::from_fn(|a| known(j.com[a], format!("rc{joint}{}", AXES[a])));
        let c2 = (0..3).fold(number(0.0), |acc, k| add(&acc, &mul(&c[k], &c[k])));
        let io = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let (lo, hi) = (a.min(b), a.max(b));
                let ic = known(j.ic[a][b], format!("I{}{}{joint}", AXES[lo], AXES[hi]));
                let delta = if a == b { c2.clone() } else { number(0.0) };
                add(&ic, &mul(&m, &sub(&delta, &mul(&c[a], &c[b]))))
            })
        });
        ParamLabels {
            h: std::array::from_fn(|a| mul(&m, &c[a])),
            m,
            io,
        }
    }

    fn plus(&self, o: &ParamLabels) -> ParamLabels {
        ParamLabels {
            m: add(&self.m, &o.m),
            h: std::array::from_fn(|a| add(&self.h[a], &o.h[a])),
            io: std::array::from_fn(|a| std::array::from_fn(|b| add(&self.io[a][b], &o.io[a][b]))),
        }
    }

    fn minus(&self, o: &ParamLabels) -> ParamLabels {
        ParamLabels {
            m: sub(&self.m, &o.m),
            h: std::array::from_fn(|a| sub(&self.h[a], &o.h[a])),
            io: std::array::from_fn(|a| std::array::from_fn(|b| sub(&self.io[a][b], &o.io[a][b]))),
        }
    }

    /// As [`LinkParams::axisymmetric_part`].
    fn axisymmetric_part(&self) -> ParamLabels {
        let a = &self.io[1][1];
        ParamLabels {
            m: self.m.clone(),
            h: [number(0.0), number(0.0), self.h[2].clone()],
            io: std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    if r == c && r < 2 {
                        a.clone()
                    } else {
                        number(0.0)
                    }
                })
            }),
        }
    }

    /// As [`LinkParams::translated`].
    fn translated(&self, p: &[Lab; 3]) -> ParamLabels {
        let dot = |u: &[Lab; 3], v: &[Lab; 3]| {
            (0..3).fold(number(0.0), |acc, k| add(&acc, &mul(&u[k], &v[k])))
        };
        let pp = dot(p, p);
        let ph = dot(p, &self.h);
        let io = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let diag = if a == b {
                    add(&mul(&self.m, &pp), &mul(&number(2.0), &ph))
                } else {
                    number(0.0)
                };
                let cross = add(&mul(&p[a], &self.h[b]), &mul(&self.h[a], &p[b]));
                let d = sub(&sub(&diag, &mul(&mul(&self.m, &p[a]), &p[b])), &cross);
                add(&self.io[a][b], &d)
            })
        });
        ParamLabels {
            m: self.m.clone(),
            h: std::array::from_fn(|i| add(&self.h[i], &mul(&self.m, &p[i]))),
            io,
        }
    }

    /// As [`LinkParams::rotated`]; an entry of `k` other than `0` and `+-1` is unknown.
    fn rotated(&self, k: &C3) -> ParamLabels {
        let entry = |x: f64| (x == 0.0 || x.abs() == 1.0).then(|| Label::number(x));
        let k: [[Lab; 3]; 3] = k.map(|row| row.map(entry));
        let apply = |a: usize, v: &dyn Fn(usize) -> Lab| {
            (0..3).fold(number(0.0), |acc, b| add(&acc, &mul(&k[a][b], &v(b))))
        };
        let h = std::array::from_fn(|a| apply(a, &|b| self.h[b].clone()));
        // K I K^T, a row of K times I, then times a row of K
        let ki: [[Lab; 3]; 3] =
            std::array::from_fn(|a| std::array::from_fn(|c| apply(a, &|b| self.io[b][c].clone())));
        let io = std::array::from_fn(|a| std::array::from_fn(|b| apply(b, &|c| ki[a][c].clone())));
        ParamLabels {
            m: self.m.clone(),
            h,
            io,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::spatial::{BodyInertia, rot_x};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * (1.0 + a.abs().max(b.abs()))
    }

    /// The parallel-axis theorem there and back: about the origin, then about the centre of
    /// mass again.
    #[test]
    fn the_centre_of_mass_form_round_trips() {
        let ic = [
            [0.13, 0.01, -0.02],
            [0.01, 0.524, 0.003],
            [-0.02, 0.003, 0.539],
        ];
        let com = [0.068, 0.006, -0.016];
        let p = LinkParams::from_com(17.4, com, &ic);
        assert!(close(p.h[0], 17.4 * 0.068));
        let (c, back) = p.about_com().unwrap();
        for a in 0..3 {
            assert!(close(c[a], com[a]), "{c:?}");
            for b in 0..3 {
                assert!(close(back[a][b], ic[a][b]), "{back:?}");
            }
        }
        assert!(LinkParams::ZERO.about_com().is_none());
    }

    /// Translating and rotating numerically agree with the symbolic inertia's rules on
    /// constants (the route the composite inertias take).
    #[test]
    fn moving_parameters_matches_the_symbolic_inertia() {
        let ic = [[0.066, 0.0, 0.0], [0.0, 0.0125, 0.0], [0.0, 0.0, 0.066]];
        let com = [0.0, -0.07, 0.014];
        let k = rot_x(-std::f64::consts::FRAC_PI_2);
        let p = [0.4318, 0.0, -0.0934];
        let moved = LinkParams::from_com(4.8, com, &ic)
            .rotated(&k)
            .translated(p);
        let mut g = Graph::new();
        let b = BodyInertia::constant(&mut g, 4.8, com, &ic);
        let b = b.rotate_const(&mut g, &k);
        let pv = p.map(|x| g.constant(x));
        let b = b.translate(&mut g, pv);
        let value = |e| g.as_const(e).unwrap();
        assert!(close(value(b.m), moved.m));
        for i in 0..3 {
            assert!(close(value(b.h[i]), moved.h[i]));
        }
        let full = b.i.full();
        for a in 0..3 {
            for c in 0..3 {
                assert!(close(value(full[a][c]), moved.io[a][c]), "{a} {c}");
            }
        }
    }
}

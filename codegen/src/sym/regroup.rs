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

use super::robot::SymRobot;
use super::spatial::{C3, cmatmul, cmatvec, transpose};
use crate::expr::Graph;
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
/// them (see the module documentation), from the tip inward.
pub fn regrouped(g: &Graph, robot: &SymRobot) -> Vec<LinkParams> {
    let mut p: Vec<LinkParams> = robot
        .joints
        .iter()
        .map(|j| LinkParams::from_com(j.mass, j.com, &j.ic))
        .collect();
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
        if r > 0 {
            // into the parent's frame: along the axis by dz, the constant K, then p_K
            let moved = sym
                .translated([0.0, 0.0, dz])
                .rotated(&j.k)
                .translated(j.p_k);
            p[r - 1] = p[r - 1].plus(&moved);
        }
    }
    p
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

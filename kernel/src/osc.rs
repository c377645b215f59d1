//! The inputs and outputs of the generated operational-space control step
//! ([`Robot::virtual_osc_step`](crate::Robot::virtual_osc_step),
//! [`Robot::plain_osc_step`](crate::Robot::plain_osc_step)): the core algebra of one step of
//! `VirtualOsc` / `PlainOsc` (Khatib 1987; Oetomo, Ang & Lim eqs. 6-7), without the wrappers
//! the runtime keeps (input checks, rate guard, clipping, fault state, virtual-state
//! integration).
//!
//! `N`: real joints, `K`: the law's joint space (`D`, the augmented chain, for the
//! virtual-joint step; `N` for the plain step), `M`: task rows. With
//! `Lambda = (J M^-1 J^T)^-1`, `Jbar = M^-1 J^T Lambda`:
//! - `e = [p_d - p; log(R_d R^T)] - J q_v` (task rows), `xd = J qd`;
//! - motion rows `f*_i = xdd_d,i + kv_i (xd_d,i - xd_i) + kp_i e_i`, force rows
//!   `f*_i = -kv_i xd_i`;
//! - `Gamma = J^T (Lambda (f* - Jdot qd) + F_force - Jbar^T Gamma_0) + Gamma_0 + b + g`
//!   (the full compensation of `vjoint_runtime::osc`);
//! - `qdd = M^-1 (Gamma - b - g)` (the virtual-joint step only).
//!
//! In the virtual-joint step, `M` has each virtual joint's own diagonal entry times its
//! `virtual_weight`, and `J` zero position rows in the columns of the `rotation_only` joints.

/// One step's inputs (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscStepInput<const N: usize, const K: usize, const M: usize> {
    /// Real joint positions (virtual joints sit at 0 in the kinematics).
    pub q: [f64; N],
    /// Joint rates of the law's joint space: the virtual-joint step reads the augmented rates
    /// in chain order (the virtual state's rates in the virtual rows); the plain step the real
    /// joints' rates.
    pub qd: [f64; K],
    /// The virtual displacement `q_v` fed back into the task error as `J q_v`, chain order
    /// (only the virtual rows are read; zeros: no feedback). The plain step ignores it.
    pub q_virtual: [f64; K],
    /// Null-space torque `Gamma_0` (`K`), projected by `N^T`.
    pub gamma0: [f64; K],
    /// Desired control-point position (m).
    pub position: [f64; 3],
    /// Desired control-frame rotation (base frame).
    pub rotation: [[f64; 3]; 3],
    /// Desired task velocity `xd_d` on the task rows.
    pub velocity: [f64; M],
    /// Desired task acceleration `xdd_d` on the task rows.
    pub acceleration: [f64; M],
    /// `F_force` on the force rows (`F_d + kf (F_d - F_measured)`), 0 on motion rows.
    pub force: [f64; M],
    /// Proportional gain per task row (1/s^2).
    pub kp: [f64; M],
    /// Velocity gain per task row (1/s).
    pub kv: [f64; M],
    /// Selection: `true` = motion-controlled row, `false` = force-controlled row.
    pub motion: [bool; M],
    /// The virtual joints' weight `w` (chain order; only the virtual rows are read): each
    /// multiplies its joint's own diagonal entry of `M` (`vjoint_runtime`'s
    /// `VirtualOscConfig::virtual_weight`; ones: the spec's `M`). The plain step ignores it.
    pub virtual_weight: [f64; K],
    /// Joints taken as rotations about an axis through the control point (chain order): the
    /// position rows of their Jacobian columns are zero in the law (`Lambda`, `J^T F`, `J q_v`,
    /// `xd`; `VirtualOscConfig::rotation_only`). A generated step covers the revolute virtual
    /// joints; the flag on another joint makes the robot's `virtual_osc_step` answer `None`.
    /// The plain step ignores it.
    pub rotation_only: [bool; K],
    /// Relative pivot tolerance of both factorisations (normally
    /// [`RELATIVE_PIVOT_TOLERANCE`](crate::RELATIVE_PIVOT_TOLERANCE)).
    pub pivot_tolerance: f64,
}

/// One step's results (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscStepOutput<const K: usize, const M: usize> {
    /// The joint torques `Gamma` (`K`; the virtual-joint step includes the virtual rows).
    pub gamma: [f64; K],
    /// `qdd = M^-1 (Gamma - b - g)` on the virtual rows (chain order, 0 on the real rows); all
    /// zero from the plain step.
    pub qdd: [f64; K],
    /// The task error `e` (task rows).
    pub error: [f64; M],
    /// `Lambda` (`M x M`).
    pub lambda: [[f64; M]; M],
    /// The diagonal of the law's mass matrix (`K`; the rate guard's inertias).
    pub mass_diagonal: [f64; K],
}

/// `sum_k v_k * 0`: zero (of either sign) when every entry of `v` is finite, NaN as soon as one
/// is NaN or infinite (`x * 0` is NaN for those, and NaN absorbs every sum). Adding the residues
/// of several slices checks them all with one test at the end and no branch per entry; the
/// generated steps check their inputs with it.
#[inline]
pub fn finite_residue(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |s, &x| s + x * 0.0)
}

#[cfg(test)]
mod tests {
    use super::finite_residue;

    #[test]
    fn the_residue_is_zero_exactly_when_every_entry_is_finite() {
        let cases: [(&[f64], bool); 9] = [
            (&[], true),
            (&[1.0, -2.0, 3.5], true),
            (&[-0.0], true),
            // (A plain sum of these would overflow; the residue does not.)
            (&[f64::MAX, f64::MAX, 1.0], true),
            (&[f64::NAN], false),
            (&[1.0, f64::INFINITY], false),
            (&[f64::INFINITY, f64::NEG_INFINITY], false),
            (&[f64::MAX, f64::MAX, f64::NAN], false),
            (&[2.0, 3.0, f64::NEG_INFINITY, 4.0], false),
        ];
        for (v, finite) in cases {
            let r = finite_residue(v);
            // Against the entries' own test.
            assert_eq!(v.iter().all(|x| x.is_finite()), finite);
            if finite {
                assert_eq!(r, 0.0, "{v:?}");
            } else {
                assert!(r.is_nan(), "{v:?}: {r}");
            }
        }
    }
}

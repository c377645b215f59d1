//! A robot's kernels against another route's values (the reference's, computed by the
//! caller: this crate does not depend on the reference), with the worst relative error per
//! kernel kept for the report.

use vjoint_kernel::Robot;

use crate::measure::rel_err;

/// The six state kernels at one state, matrices flattened row by row.
#[derive(Clone, Debug, Default)]
pub struct KernelValues {
    /// Control-point pose, 4 x 4.
    pub pose: Vec<f64>,
    /// Task Jacobian, `M x D`.
    pub jacobian: Vec<f64>,
    /// Mass matrix, `D x D`.
    pub mass_matrix: Vec<f64>,
    /// Gravity torques, `D`.
    pub gravity: Vec<f64>,
    /// Coriolis and centrifugal torques, `D`.
    pub bias: Vec<f64>,
    /// `Jdot qd`, `M`.
    pub jdot_qdot: Vec<f64>,
}

impl KernelValues {
    /// `robot`'s own kernels at `q` (real joints) and `qd` (augmented, chain order).
    pub fn of<R, const N: usize, const D: usize, const M: usize>(
        robot: &R,
        q: &[f64; N],
        qd: &[f64; D],
    ) -> KernelValues
    where
        R: Robot<N, D, M>,
    {
        KernelValues {
            pose: flat(&robot.pose(q)),
            jacobian: flat(&robot.jacobian(q)),
            mass_matrix: flat(&robot.mass_matrix(q)),
            gravity: robot.gravity(q).to_vec(),
            bias: robot.bias(q, qd).to_vec(),
            jdot_qdot: robot.jdot_qdot(q, qd).to_vec(),
        }
    }
}

/// A row-major matrix as one slice.
pub fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

/// Worst relative error per kernel: each check's largest entry difference relative to the
/// largest entry of the wanted values, or to `floor` where that is larger (NaN: infinite).
#[derive(Debug)]
pub struct Worst {
    /// `(kernel, worst error)` in the order first checked.
    pub entries: Vec<(&'static str, f64)>,
    /// The smallest scale an error is relative to.
    pub floor: f64,
}

impl Worst {
    /// No checks yet; errors relative to at least `floor`.
    pub fn relative_to(floor: f64) -> Worst {
        Worst {
            entries: Vec::new(),
            floor,
        }
    }

    /// Panics (naming `what` and `ctx`) unless `got` is within `tol` of `want`; keeps the
    /// error otherwise.
    pub fn check(&mut self, what: &'static str, got: &[f64], want: &[f64], tol: f64, ctx: &str) {
        assert_eq!(got.len(), want.len(), "{what} length ({ctx})");
        let err = rel_err(got, want, self.floor);
        assert!(
            err <= tol,
            "{what}: relative error {err:e} at {ctx}\n got  {got:?}\n want {want:?}"
        );
        match self.entries.iter_mut().find(|(w, _)| *w == what) {
            Some((_, e)) => *e = e.max(err),
            None => self.entries.push((what, err)),
        }
    }

    /// [`Worst::check`] of each of the six kernels.
    pub fn check_kernels(&mut self, got: &KernelValues, want: &KernelValues, tol: f64, ctx: &str) {
        self.check("pose", &got.pose, &want.pose, tol, ctx);
        self.check("jacobian", &got.jacobian, &want.jacobian, tol, ctx);
        self.check("mass_matrix", &got.mass_matrix, &want.mass_matrix, tol, ctx);
        self.check("gravity", &got.gravity, &want.gravity, tol, ctx);
        self.check("bias", &got.bias, &want.bias, tol, ctx);
        self.check("jdot_qdot", &got.jdot_qdot, &want.jdot_qdot, tol, ctx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worst_error_per_kernel_is_kept_and_a_large_one_fails() {
        let mut w = Worst::relative_to(1.0);
        w.check("pose", &[1.0, 2.0], &[1.0, 2.0 + 1e-12], 1e-10, "a");
        w.check("pose", &[1.0, 4.0], &[1.0, 4.0 + 4e-11], 1e-10, "b");
        assert_eq!(w.entries.len(), 1);
        assert!((w.entries[0].1 - 1e-11).abs() < 1e-15, "{:?}", w.entries);
        let far = std::panic::catch_unwind(move || {
            w.check("pose", &[f64::NAN], &[1.0], 1e-10, "c");
        });
        assert!(far.is_err());
    }
}

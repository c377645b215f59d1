//! Inertia tensors MuJoCo accepts, without changing the dynamics.
//!
//! MuJoCo refuses an inertia tensor whose principal moments are not all positive or break the
//! triangle inequality `I1 + I2 >= I3` (no rigid body has them). Specs may hold such tensors
//! where only the moment about the joint axis is known: the PUMA's link 1 (`zz` alone), the
//! planar arm's slender rods (`xx = 0`). Where a link's angular velocity is confined to one
//! direction `a` fixed in the link (every revolute joint from the base up to it has a parallel
//! axis), the part `c (E - a a^T)` of its tensor is invisible: it adds `a^T (.) a = 0` to the
//! mass matrix and `w x ((.) w) = 0` to the bias forces for `w = a qd`, and nothing to
//! gravity. The exporter adds that part with `c = trace(I)` (which makes the moments about
//! every axis orthogonal to `a` at least `c`) and writes the completed tensor; a tensor that
//! stays refused, or a link not confined so, is an error.

use vjoint_model::symmetric_eigenvalues;

/// Relative tolerance of the checks (MuJoCo's own checks are exact comparisons; this margin
/// keeps rounding of the eigenvalues from deciding).
const TOLERANCE: f64 = 1e-12;

/// Whether MuJoCo accepts the tensor: positive principal moments satisfying the triangle
/// inequality.
pub(crate) fn acceptable(inertia: &[[f64; 3]; 3]) -> bool {
    let [e0, e1, e2] = symmetric_eigenvalues(inertia);
    let scale = e2.abs().max(f64::MIN_POSITIVE);
    e0 > TOLERANCE * scale && e0 + e1 >= e2 * (1.0 - TOLERANCE)
}

/// `inertia + c (E - a a^T)` with `c = trace(inertia)` (or 1e-6 kg m^2 for a zero tensor), for
/// a unit axis `a` in the link frame.
pub(crate) fn complete_about_axis(inertia: &[[f64; 3]; 3], a: [f64; 3]) -> [[f64; 3]; 3] {
    let trace = inertia[0][0] + inertia[1][1] + inertia[2][2];
    let c = if trace > 0.0 { trace } else { 1e-6 };
    let mut out = *inertia;
    for i in 0..3 {
        for j in 0..3 {
            let identity = if i == j { 1.0 } else { 0.0 };
            out[i][j] += c * (identity - a[i] * a[j]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The completed tensor is accepted, and its moment about `a` (all M sees) is unchanged.
    #[test]
    fn completion_keeps_the_moment_about_the_axis() {
        let rod = [[0.0, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]];
        assert!(!acceptable(&rod));
        let a = [0.0, 0.0, 1.0];
        let done = complete_about_axis(&rod, a);
        assert!(acceptable(&done));
        assert_eq!(done[2][2], rod[2][2]);
        let disc = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.35]];
        let done = complete_about_axis(&disc, a);
        assert!(acceptable(&done));
        assert_eq!(done[2][2], 0.35);
    }
}

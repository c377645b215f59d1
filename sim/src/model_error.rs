//! Model error: a seeded perturbation of a plant's inertial parameters, so that a controller
//! running on the nominal kernels drives an arm that is not quite its model (a real arm never
//! is).
//!
//! [`perturb`] is a pure function of the nominal [`Model`] and a [`ModelError`]: the same
//! inputs give the same perturbed model on every platform. Per real joint, in chain order, with
//! `u ~ U[-1, 1]` drawn from the seed (a fixed number of draws per joint, so a seed's pattern
//! does not depend on the amounts, and the amounts only scale it):
//!
//! - **mass**: `m' = (1 + e_m u_m) m`;
//! - **inertia about the centre of mass**: the body's mass distribution is stretched along the
//!   link frame's axes. With the second moment of the mass distribution about the COM,
//!   `S = tr(I)/2 * 1 - I` (`S = sum m r r^T`; `I` is a physically realisable rigid-body
//!   inertia exactly when `S` is positive semidefinite, which is the triangle inequality
//!   `I_a + I_b >= I_c` on the principal moments), the perturbed tensor is
//!   `I' = tr(S') 1 - S'` with `S' = T S T`, `T = diag(sqrt(1 + e_I u_k))`, `k = x, y, z`:
//!   a congruence, so `S'` stays positive semidefinite (definite if `S` was) and `I'` obeys
//!   the triangle inequality and is positive definite whenever `I` was. Every entry stays
//!   within the relative bound: `I'_xx = S'_yy + S'_zz` with `S'_kk = (1 + e_I u_k) S_kk >= 0`,
//!   and `I'_xy = -sqrt((1 + e_I u_x)(1 + e_I u_y)) S_xy`, a factor in `[1 - e_I, 1 + e_I]`.
//!   A nominal tensor that is not realisable (the PUMA 560's first link, of which only `I_zz`
//!   is published) is scaled as a whole by `1 + e_I u_x` instead: that keeps its definiteness
//!   and every entry within the bound, and cannot make it less valid than it was;
//! - **centre of mass**: shifted by a vector drawn uniformly in the ball of radius `c` (m)
//!   (direction uniform on the sphere, length `c * cbrt(u)`, `u ~ U[0, 1]`), in the link frame;
//! - **rotor inertia**: `J' = (1 + e_r u_r) J`.
//!
//! Kinematics (DH rows, placements, the control point), gravity, limits and the virtual joints
//! are unchanged. The controller keeps the nominal kernels; only the plant is built on the
//! perturbed model.

use std::fmt;

use vjoint_model::Model;
use vjoint_runtime::linalg;

/// How far a plant's inertial parameters may differ from the controller's model (see the
/// module docs for the perturbation law). Relative amounts are fractions (0.1 = 10 %), in
/// `[0, 1)`; [`ModelError::NONE`] leaves the model as it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelError {
    /// Relative error of every link mass: `m' = (1 + u) m`, `|u| <= mass`.
    pub mass: f64,
    /// Relative error of every inertia tensor about its centre of mass: every entry within
    /// `[1 - inertia, 1 + inertia]` times its nominal value, physically valid.
    pub inertia: f64,
    /// Largest shift of every centre of mass (m), uniform in the ball of this radius.
    pub com: f64,
    /// Relative error of every reflected rotor inertia: `J' = (1 + u) J`, `|u| <= rotor_inertia`.
    pub rotor_inertia: f64,
    /// Seed of the draws (splitmix64): different seeds, different plants.
    pub seed: u64,
}

impl ModelError {
    /// No error: [`perturb`] returns the model unchanged.
    pub const NONE: ModelError = ModelError {
        mass: 0.0,
        inertia: 0.0,
        com: 0.0,
        rotor_inertia: 0.0,
        seed: 0,
    };

    /// The same relative error on masses, inertias and rotor inertias, and COM shifts of up to
    /// `com` metres: e.g. `ModelError::new(0.1, 0.005, seed)` is 10 % and 5 mm.
    pub fn new(relative: f64, com: f64, seed: u64) -> ModelError {
        ModelError {
            mass: relative,
            inertia: relative,
            com,
            rotor_inertia: relative,
            seed,
        }
    }

    /// Whether every amount is zero (the seed does not matter then).
    pub fn is_none(&self) -> bool {
        self.mass == 0.0 && self.inertia == 0.0 && self.com == 0.0 && self.rotor_inertia == 0.0
    }

    /// Check the amounts: relative ones finite and in `[0, 1)`, the COM shift finite and
    /// `>= 0`.
    ///
    /// # Errors
    /// [`InvalidModelError`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), InvalidModelError> {
        for (field, value) in [
            ("mass", self.mass),
            ("inertia", self.inertia),
            ("rotor_inertia", self.rotor_inertia),
        ] {
            if !(value.is_finite() && (0.0..1.0).contains(&value)) {
                return Err(InvalidModelError {
                    field,
                    value,
                    expected: "a relative amount in [0, 1)",
                });
            }
        }
        if !(self.com.is_finite() && self.com >= 0.0) {
            return Err(InvalidModelError {
                field: "com",
                value: self.com,
                expected: "a finite length >= 0 (m)",
            });
        }
        Ok(())
    }
}

/// A [`ModelError`] amount out of range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvalidModelError {
    /// The field (`mass`, `inertia`, `com`, `rotor_inertia`).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

impl fmt::Display for InvalidModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "model error: {}: must be {}, got {}",
            self.field, self.expected, self.value
        )
    }
}

impl std::error::Error for InvalidModelError {}

/// splitmix64 (Steele, Lea & Flood 2014): every seed, zero included, gives a full-period
/// stream.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[-1, 1)`.
    fn signed(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }
}

/// The second moment `S = tr(I)/2 * 1 - I` of a mass distribution with inertia `I` about its
/// centre of mass.
fn second_moment(i: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut s = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            s[r][c] = if r == c {
                // S_xx = (I_yy + I_zz - I_xx) / 2, and so on.
                0.5 * (i[(r + 1) % 3][(r + 1) % 3] + i[(r + 2) % 3][(r + 2) % 3] - i[r][r])
            } else {
                -i[r][c]
            };
        }
    }
    s
}

/// Whether `I` is a physically realisable rigid-body inertia about the centre of mass:
/// symmetric and `S = tr(I)/2 - I` positive semidefinite (the triangle inequality on the
/// principal moments; it implies `I` positive semidefinite). `tol` is relative to `tr(I)`.
pub fn is_physical_inertia(i: &[[f64; 3]; 3], tol: f64) -> bool {
    let scale = (i[0][0] + i[1][1] + i[2][2]).abs().max(f64::MIN_POSITIVE);
    let symmetric = (0..3).all(|r| (0..3).all(|c| (i[r][c] - i[c][r]).abs() <= tol * scale));
    let (s, _) = linalg::jacobi_eigen(&second_moment(i));
    symmetric && s.iter().all(|&l| l >= -tol * scale)
}

/// The inertia with its mass distribution stretched along the frame axes (module docs).
fn stretch_inertia(i: &[[f64; 3]; 3], u: [f64; 3], amount: f64) -> [[f64; 3]; 3] {
    if !is_physical_inertia(i, 1e-12) {
        let f = 1.0 + amount * u[0];
        return i.map(|row| row.map(|x| f * x));
    }
    let t = u.map(|uk| libm::sqrt(1.0 + amount * uk));
    let s = second_moment(i);
    let mut s2 = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            // (t_r t_c) first: exactly symmetric for a symmetric S.
            s2[r][c] = (t[r] * t[c]) * s[r][c];
        }
    }
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = if r == c {
                // I'_xx = S'_yy + S'_zz: a sum of non-negative terms, no cancellation.
                s2[(r + 1) % 3][(r + 1) % 3] + s2[(r + 2) % 3][(r + 2) % 3]
            } else {
                -s2[r][c]
            };
        }
    }
    out
}

/// The model with its inertial parameters perturbed by `error` (module docs): the plant of
/// a model-error run. Pure: the same `(model, error)` always gives the same model;
/// [`ModelError::NONE`] (any amounts all zero) gives `model` itself.
///
/// # Errors
/// [`InvalidModelError`] if an amount is out of range ([`ModelError::validate`]).
pub fn perturb(model: &Model, error: &ModelError) -> Result<Model, InvalidModelError> {
    error.validate()?;
    let mut out = model.clone();
    if error.is_none() {
        return Ok(out);
    }
    let mut rng = SplitMix(error.seed);
    for joint in &mut out.joints {
        // Always seven draws per joint, whatever the amounts.
        let u_mass = rng.signed();
        let u_inertia = [rng.signed(), rng.signed(), rng.signed()];
        let (z, phi, r) = (rng.signed(), rng.unit(), rng.unit());
        let u_rotor = rng.signed();

        let link = &mut joint.link;
        link.mass *= 1.0 + error.mass * u_mass;
        link.inertia = stretch_inertia(&link.inertia, u_inertia, error.inertia);
        let rho = libm::sqrt((1.0 - z * z).max(0.0));
        let angle = 2.0 * core::f64::consts::PI * phi;
        let length = error.com * libm::cbrt(r);
        let dir = [rho * libm::cos(angle), rho * libm::sin(angle), z];
        for (c, d) in link.com.iter_mut().zip(dir) {
            *c += length * d;
        }
        joint.rotor_inertia *= 1.0 + error.rotor_inertia * u_rotor;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_first_outputs() {
        // splitmix64 from seed 0 (the reference C code of Vigna's site).
        let mut r = SplitMix(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn stretched_inertia_of_a_box_is_the_box_with_stretched_sides() {
        // A solid box of mass m and sides a, b, c: S = m/12 diag(a^2, b^2, c^2). Stretching
        // its sides by sqrt(1 + e u_k) gives the box with sides a sqrt(1 + e u_x), ...
        let (m, a, b, c) = (2.0, 0.3, 0.2, 0.1);
        let bx = |a: f64, b: f64, c: f64| {
            let k = m / 12.0;
            [
                [k * (b * b + c * c), 0.0, 0.0],
                [0.0, k * (a * a + c * c), 0.0],
                [0.0, 0.0, k * (a * a + b * b)],
            ]
        };
        let (e, u) = (0.1, [0.5, -1.0, 0.25]);
        let got = stretch_inertia(&bx(a, b, c), u, e);
        let s = u.map(|uk| (1.0 + e * uk).sqrt());
        let want = bx(a * s[0], b * s[1], c * s[2]);
        for r in 0..3 {
            for k in 0..3 {
                assert!((got[r][k] - want[r][k]).abs() < 1e-15, "{got:?} {want:?}");
            }
        }
    }

    #[test]
    fn out_of_range_amounts_are_named() {
        let bad = ModelError {
            inertia: 1.0,
            ..ModelError::NONE
        };
        let e = bad.validate().unwrap_err();
        assert_eq!(e.field, "inertia");
        assert!(
            e.to_string()
                .contains("inertia: must be a relative amount in [0, 1)")
        );
        let bad = ModelError {
            com: f64::NAN,
            ..ModelError::NONE
        };
        assert_eq!(bad.validate().unwrap_err().field, "com");
    }
}

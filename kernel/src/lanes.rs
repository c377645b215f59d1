//! Lanes of `f64` for the generated batch kernels: [`Lanes`] holds one value of [`LANES`]
//! independent states (structure of arrays), and every arithmetic operator on it is a loop over
//! the lanes of the same IEEE operation, so LLVM turns it into vector instructions (SSE2 on the
//! x86_64 baseline: two lanes per `addpd`/`mulpd`/`divpd`; on the AVX2 build the generated
//! kernels run where the CPU has it, [`crate::dispatch`], all four lanes in one `vaddpd`).
//!
//! The batch kernels (`mass_matrix_lanes`, `forward_dynamics_lanes`, ...) are the one-state
//! kernels' own expressions, emitted from the same graph in the same order, with `f64` replaced
//! by [`Lanes`]: lane `l` performs exactly the operations of the one-state kernel on state `l`,
//! in the same order and rounding (Rust never contracts `a * b + c` into a fused multiply-add),
//! so its results are bit for bit those of the one-state kernel. The sines and cosines are
//! [`sincos`]: vjoint's own ([`crate::trig`]), the one-state kernels' operations on every lane.
//!
//! The lane count is fixed (not a const parameter) and the generated lane kernels are plain,
//! non-generic functions: they are compiled once, in the crate that generates them, not again
//! in every crate that calls them (a generic lane kernel monomorphised per caller made one test
//! file cost 35 CPU-minutes to compile).
//!
//! `no_std`, no allocation, no `unsafe`, no panics (the lane loops index within `0..LANES`).

use core::ops::{Add, Div, Mul, Neg, Sub};

/// The lane count of [`Lanes`] and so of the generated batch kernels (`mass_matrix_lanes`,
/// `mass_matrix_batch`, ...).
///
/// Four: on the x86_64 baseline (SSE2, 16 registers of two `f64`) a four-lane value is two
/// registers, so every operation is two independent vector instructions (some latency hidden)
/// while the kernels' live temporaries still mostly fit the register file; eight lanes double
/// the spills for no fewer instructions per state (`BENCHMARKS.md`, the batch table). On the
/// AVX2 build (16 registers of four `f64`) a four-lane value is one register.
pub const LANES: usize = 4;

/// One `f64` per lane: the same quantity of [`LANES`] independent states.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    /// Every lane zero.
    pub const ZERO: Self = Lanes([0.0; LANES]);

    /// Every lane `x`.
    #[inline(always)]
    pub const fn splat(x: f64) -> Self {
        Lanes([x; LANES])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        Lanes([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
}

// The operators below write the four lanes out (no loop, no closure): the lane kernels are
// thousands of operations each, and a loop per operation that the optimiser must unroll first
// made them about 25 times costlier to compile (the same machine code: 52 CPU-s against 1.9
// for the plain PUMA's module, standalone rustc).
const _: () = assert!(LANES == 4, "the lane operators write four lanes out");

impl Default for Lanes {
    fn default() -> Self {
        Self::ZERO
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                let (a, b) = (self.0, o.0);
                Lanes([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, b: f64) -> Lanes {
                let a = self.0;
                Lanes([a[0] $op b, a[1] $op b, a[2] $op b, a[3] $op b])
            }
        }
        impl $tr<Lanes> for f64 {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                let b = o.0;
                Lanes([self $op b[0], self $op b[1], self $op b[2], self $op b[3]])
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        let a = self.0;
        Lanes([-a[0], -a[1], -a[2], -a[3]])
    }
}

/// `sin x` per lane: the sine of [`sincos`] (so bit for bit the one-state kernels' sines,
/// which all come from [`crate::sincos_all`]).
#[inline(always)]
pub fn sin(x: Lanes) -> Lanes {
    sincos(x).0
}

/// `cos x` per lane: the cosine of [`sincos`].
#[inline(always)]
pub fn cos(x: Lanes) -> Lanes {
    sincos(x).1
}

/// `libm::sqrt` per lane.
#[inline]
pub fn sqrt(x: Lanes) -> Lanes {
    x.map(libm::sqrt)
}

/// `(sin x, cos x)` per lane: [`crate::sincos_lanes`], vjoint's own sine and cosine (within
/// 1 ulp of `libm`), the operations of the one-state kernels' [`crate::sincos_all`] and
/// [`crate::sincos`] on every lane (vectorised), so bit for bit theirs.
#[inline(always)]
pub fn sincos(x: Lanes) -> (Lanes, Lanes) {
    crate::sincos_lanes(x)
}

/// The states `states[0..LANES]` as lanes (structure of arrays); missing states are zeros.
#[inline(always)]
pub fn gather<const N: usize>(states: &[[f64; N]]) -> [Lanes; N] {
    let mut out = [Lanes::ZERO; N];
    for (l, s) in states.iter().take(LANES).enumerate() {
        for (o, &x) in out.iter_mut().zip(s) {
            if let Some(v) = o.0.get_mut(l) {
                *v = x;
            }
        }
    }
    out
}

/// Lane `l` of a vector of lanes.
#[inline(always)]
pub fn lane<const N: usize>(v: &[Lanes; N], l: usize) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.0.get(l).copied().unwrap_or(0.0);
    }
    out
}

/// Lane `l` of a matrix of lanes.
#[inline(always)]
pub fn lane_matrix<const R: usize, const C: usize>(m: &[[Lanes; C]; R], l: usize) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (o, row) in out.iter_mut().zip(m) {
        *o = lane(row, l);
    }
    out
}

/// The states of a vector of lanes, one after another: `out[l * v.len() + k] = v[k]`'s lane
/// `l`, for `out` of `LANES * v.len()` entries (a slice of `LANES` states, flattened;
/// entries past that are left alone). Written four entries at a time, each a 4 x 4
/// transposition in registers: one load and one store per value, where the per-state copy it
/// replaced spilled every value to the stack and read it back (rustc 1.95's LLVM still stores the
/// blocks' values one by one, not as whole vectors).
#[inline(always)]
pub fn scatter(v: &[Lanes], out: &mut [f64]) {
    let n = v.len();
    let mut k = 0;
    while k + 4 <= n {
        if let (Some(&[a, b, c, d]), true) = (v.get(k..k + 4), out.len() >= (LANES - 1) * n + k + 4)
        {
            let (a, b, c, d) = (a.0, b.0, c.0, d.0);
            for (l, block) in [
                [a[0], b[0], c[0], d[0]],
                [a[1], b[1], c[1], d[1]],
                [a[2], b[2], c[2], d[2]],
                [a[3], b[3], c[3], d[3]],
            ]
            .into_iter()
            .enumerate()
            {
                if let Some(o) = out.get_mut(l * n + k..l * n + k + 4) {
                    o.copy_from_slice(&block);
                }
            }
        }
        k += 4;
    }
    while k < n {
        for l in 0..LANES {
            if let (Some(o), Some(x)) = (out.get_mut(l * n + k), v.get(k)) {
                *o = x.0[l];
            }
        }
        k += 1;
    }
}

/// Whether every entry of lane `l` of `v` is finite.
#[inline(always)]
pub fn lane_is_finite(v: &[Lanes], l: usize) -> bool {
    v.iter().all(|x| x.0.get(l).is_some_and(|x| x.is_finite()))
}

/// Copy the upper triangle of a square matrix into its lower triangle.
#[inline]
#[allow(clippy::needless_range_loop)]
pub fn fill_lower<T: Copy, const K: usize>(a: &mut [[T; K]; K]) {
    for i in 1..K {
        for j in 0..i {
            a[i][j] = a[j][i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `scatter` writes state `l` of entry `k` at `l * n + k`, for every length (whole blocks of
    /// four and the remainder), as `lane` reads it.
    #[test]
    fn scatter_lays_the_states_out_one_after_another() {
        for n in 0..11 {
            let v: [Lanes; 10] =
                core::array::from_fn(|k| Lanes(core::array::from_fn(|l| (10 * k + l) as f64)));
            let mut out = [f64::NAN; 4 * 10 + 1];
            scatter(&v[..n], &mut out[..4 * n]);
            for l in 0..LANES {
                for k in 0..n {
                    assert_eq!(out[l * n + k], v[k].0[l], "n {n} lane {l} entry {k}");
                }
            }
            assert!(
                out[4 * n..].iter().all(|x| x.is_nan()),
                "n {n}: wrote past the states"
            );
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn every_operator_is_the_lane_wise_f64_operation() {
        let a = Lanes([1.5, -2.25, 3.0e-300, f64::NAN]);
        let b = Lanes([0.1, 7.0, 1.0e300, 2.0]);
        for l in 0..4 {
            let (x, y) = (a.0[l], b.0[l]);
            let same = |u: f64, v: f64| u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan());
            assert!(same((a + b).0[l], x + y));
            assert!(same((a - b).0[l], x - y));
            assert!(same((a * b).0[l], x * y));
            assert!(same((a / b).0[l], x / y));
            assert!(same((2.5 * a).0[l], 2.5 * x));
            assert!(same((a - 0.5).0[l], x - 0.5));
            assert!(same((-a).0[l], -x));
            assert!(same(sincos(a).0.0[l], crate::sincos(x).0));
            assert!(same(sincos(a).1.0[l], crate::sincos(x).1));
            assert!(same(sin(a).0[l], crate::sincos(x).0));
            assert!(same(cos(a).0[l], crate::sincos(x).1));
        }
    }

    #[test]
    fn gather_and_lane_round_trip() {
        let states = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];
        let v: [Lanes; 2] = gather(&states);
        assert_eq!(lane(&v, 2), [5.0, 6.0]);
        assert_eq!(lane(&v, 3), [0.0, 0.0]);
        assert!(lane_is_finite(&v, 0));
    }
}

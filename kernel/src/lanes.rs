//! Lanes of `f64` for the generated batch kernels: [`Lanes<L>`] holds one value of `L`
//! independent states (structure of arrays), and every arithmetic operator on it is a loop over
//! the lanes of the same IEEE operation, so LLVM turns it into vector instructions (SSE2 on the
//! x86_64 baseline: two lanes per `addpd`/`mulpd`/`divpd`; AVX with `-C target-cpu`).
//!
//! The batch kernels (`mass_matrix_lanes`, `forward_dynamics_lanes`, ...) are the one-state
//! kernels' own expressions, emitted from the same graph in the same order, with `f64` replaced
//! by `Lanes<L>`: lane `l` performs exactly the operations of the one-state kernel on state `l`,
//! in the same order and rounding (Rust never contracts `a * b + c` into a fused multiply-add),
//! so its results are bit for bit those of the one-state kernel. The sines and cosines are
//! `libm`'s, called per lane.
//!
//! `no_std`, no allocation, no `unsafe`, no panics (the lane loops index within `0..L`).

use core::ops::{Add, Div, Mul, Neg, Sub};

/// The lane count of the generated batch entry points (`mass_matrix_batch`, ...).
///
/// Four: on the x86_64 baseline (SSE2, 16 registers of two `f64`) a four-lane value is two
/// registers, so every operation is two independent vector instructions (some latency hidden)
/// while the kernels' live temporaries still mostly fit the register file; eight lanes double
/// the spills for no fewer instructions per state (`BENCHMARKS.md`, the batch table).
pub const LANES: usize = 4;

/// One `f64` per lane: the same quantity of `L` independent states.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane zero.
    pub const ZERO: Self = Lanes([0.0; L]);

    /// Every lane `x`.
    #[inline(always)]
    pub const fn splat(x: f64) -> Self {
        Lanes([x; L])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = [0.0; L];
        for (r, a) in r.iter_mut().zip(self.0) {
            *r = f(a);
        }
        Lanes(r)
    }

    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; L];
        for ((r, a), b) in r.iter_mut().zip(self.0).zip(o.0) {
            *r = f(a, b);
        }
        Lanes(r)
    }
}

impl<const L: usize> Default for Lanes<L> {
    fn default() -> Self {
        Self::ZERO
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, o: Lanes<L>) -> Lanes<L> {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl<const L: usize> $tr<f64> for Lanes<L> {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, o: f64) -> Lanes<L> {
                self.map(|a| a $op o)
            }
        }
        impl<const L: usize> $tr<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, o: Lanes<L>) -> Lanes<L> {
                o.map(|b| self $op b)
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Lanes<L>;
    #[inline(always)]
    fn neg(self) -> Lanes<L> {
        self.map(|a| -a)
    }
}

/// `libm::sin` per lane.
#[inline]
pub fn sin<const L: usize>(x: Lanes<L>) -> Lanes<L> {
    x.map(libm::sin)
}

/// `libm::cos` per lane.
#[inline]
pub fn cos<const L: usize>(x: Lanes<L>) -> Lanes<L> {
    x.map(libm::cos)
}

/// `libm::sqrt` per lane.
#[inline]
pub fn sqrt<const L: usize>(x: Lanes<L>) -> Lanes<L> {
    x.map(libm::sqrt)
}

/// `libm::sincos` per lane: `(sin x, cos x)`.
#[inline]
pub fn sincos<const L: usize>(x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for ((s, c), a) in s.iter_mut().zip(c.iter_mut()).zip(x.0) {
        (*s, *c) = libm::sincos(a);
    }
    (Lanes(s), Lanes(c))
}

/// The states `states[0..L]` as lanes (structure of arrays); missing states are zeros.
#[inline]
pub fn gather<const L: usize, const N: usize>(states: &[[f64; N]]) -> [Lanes<L>; N] {
    let mut out = [Lanes::ZERO; N];
    for (l, s) in states.iter().take(L).enumerate() {
        for (o, &x) in out.iter_mut().zip(s) {
            if let Some(v) = o.0.get_mut(l) {
                *v = x;
            }
        }
    }
    out
}

/// Lane `l` of a vector of lanes.
#[inline]
pub fn lane<const L: usize, const N: usize>(v: &[Lanes<L>; N], l: usize) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.0.get(l).copied().unwrap_or(0.0);
    }
    out
}

/// Lane `l` of a matrix of lanes.
#[inline]
pub fn lane_matrix<const L: usize, const R: usize, const C: usize>(
    m: &[[Lanes<L>; C]; R],
    l: usize,
) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (o, row) in out.iter_mut().zip(m) {
        *o = lane(row, l);
    }
    out
}

/// Whether every entry of lane `l` of `v` is finite.
#[inline]
pub fn lane_is_finite<const L: usize>(v: &[Lanes<L>], l: usize) -> bool {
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
            assert!(same(sincos(a).0.0[l], libm::sin(x)));
            assert!(same(sincos(a).1.0[l], libm::cos(x)));
        }
    }

    #[test]
    fn gather_and_lane_round_trip() {
        let states = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];
        let v: [Lanes<4>; 2] = gather(&states);
        assert_eq!(lane(&v, 2), [5.0, 6.0]);
        assert_eq!(lane(&v, 3), [0.0, 0.0]);
        assert!(lane_is_finite(&v, 0));
    }
}

//! vjoint's own sine and cosine: [`sincos`] for one `f64`, [`sincos_lanes`] for four and
//! [`sincos_all`] for an array, the same IEEE operations on every lane, bit for bit
//! `libm::sincos`.
//!
//! # Algorithm
//!
//! fdlibm's (Sun Microsystems, 1993), as ported by musl and by the MIT-licensed Rust `libm`
//! crate (`src/math/{sincos,rem_pio2,k_sin,k_cos}.rs`), the crate the project already depends
//! on; only the control flow is rewritten so that the common path has no branch (every case is
//! computed and blended), which lets LLVM vectorise the lane version:
//!
//! 1. Reduction. `n = round(x * 2/pi)` (`x * INV_PIO2 + 1.5 * 2^52 - 1.5 * 2^52`), except for
//!    `|x| < 9pi/4`, where `n` is libm's (`rem_pio2` picks `n = +-1 .. +-4` from thresholds on
//!    the high word of `x`, a few ulps past the odd multiples of `pi/4`) and `n = 0` for
//!    `|x| ~<= pi/4`. With `pi/2 = PIO2_1 + PIO2_1T` (`PIO2_1` the first 33 bits of `pi/2`, so
//!    `n * PIO2_1` is exact for `|n| < 2^20`):
//!    `r = x - n*PIO2_1`, `w = n*PIO2_1T`, `y0 = r - w`, `y1 = (r - y0) - w`
//!    (`y0 + y1 = x - n*pi/2` to about 85 bits: the first iteration of `rem_pio2`'s `medium`).
//! 2. Kernels on `[-pi/4, pi/4]`, with `z = y0^2`:
//!    `sin = y0 - ((z*(y1/2 - z*y0*r_s) - y1) - z*y0*S1)` (`k_sin(y0, y1, 1)`; for `|x| ~<= pi/4`
//!    libm's `k_sin(x, 0, 0) = x + z*x*(S1 + z*r_s)`), `r_s = S2 + z*(S3 + z*S4) + z^3*(S5 + z*S6)`;
//!    `cos = w + (((1 - w) - z/2) + (z*r_c - y0*y1))`, `w = 1 - z/2`,
//!    `r_c = z*(C1 + z*(C2 + z*C3)) + z^4*(C4 + z*(C5 + z*C6))` (`k_cos(y0, y1)`), with fdlibm's
//!    minimax coefficients `S1..S6`, `C1..C6`.
//! 3. Quadrant: `n mod 4 = 0, 1, 2, 3` gives `(s, c), (c, -s), (-s, -c), (-c, s)`.
//!
//! The one-iteration reduction is accurate unless `x` is very close to a multiple of `pi/2`
//! (cancellation: the exponent of `y0` more than 16 below that of `x`, where `rem_pio2` adds a
//! second and third iteration), and `n * PIO2_1` is exact only for `|x| < 2^20 pi/2` (above,
//! libm uses the Payne-Hanek reduction). Those arguments, infinities, NaN and `|x| < 2^-27
//! sqrt 2` (libm's `(x, 1)`, signed zeros kept) are handed to `libm::sincos` itself (rare:
//! a joint angle is small, finite and seldom exactly 0). Every operation elsewhere
//! is libm's in libm's order, so the results are libm's bit for bit (the tests check `10^6`
//! arguments).

use core::ops::{Add, Mul, Neg, Sub};

use crate::lanes::{LANES, Lanes};

/// `(sin x, cos x)` per lane: [`sincos`]'s operations on every lane (the same generic body),
/// each lane bit for bit [`sincos`] and so `libm::sincos` of that lane. Branch-free but for
/// one test: if any lane needs libm's slow path (`|x| >= 2^20 pi/2`, `x` near a multiple of
/// `pi/2`, infinite or NaN), those lanes are recomputed by `libm::sincos`.
///
/// LLVM vectorises it (two lanes per SSE2 instruction), but at about 480 instructions per four
/// arguments (callgrind) it is still above four `libm::sincos` calls (about 400: libm's common
/// path is a few predictable branches and one polynomial pair), so [`crate::lanes::sincos`]
/// still calls libm.
#[inline]
pub fn sincos_lanes(x: Lanes) -> (Lanes, Lanes) {
    let (mut s, mut c, a, y0) = sincos_fast(x);
    let ok = [0, 1, 2, 3].map(|l| fast(a.0[l], y0.0[l]));
    if !(ok[0] & ok[1] & ok[2] & ok[3]) {
        for (((s, c), &x), ok) in s.0.iter_mut().zip(&mut c.0).zip(&x.0).zip(ok) {
            if !ok {
                (*s, *c) = libm::sincos(x);
            }
        }
    }
    (s, c)
}

/// `2/pi` (libm's `INV_PIO2`).
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// `1.5 * 2^52`: `t + TO_INT - TO_INT` rounds `t` to the nearest integer (ties to even).
const TO_INT: f64 = 6755399441055744.0;
/// First 33 bits of `pi/2` (libm's `PIO2_1`).
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// `pi/2 - PIO2_1` (libm's `PIO2_1T`).
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);

const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// The smallest `f64` whose high word is above `hi`: for `a >= 0`, `a < above(hi)` is libm's
/// `(high word of a) <= hi`.
const fn above(hi: u64) -> f64 {
    f64::from_bits((hi + 1) << 32)
}
/// `|x| < TINY`: libm's `ix < 0x3e46a09e` (`|x| < 2^-27 sqrt 2`), result `(x, 1)` (left to libm).
const TINY: f64 = f64::from_bits(0x3E46_A09E_u64 << 32);
/// `|x| < PIO4`: libm's `ix <= 0x3fe921fb` (`|x| ~<= pi/4`), no reduction.
const PIO4: f64 = above(0x3FE9_21FB);
/// libm's `rem_pio2` thresholds `n = 1 | 2 | 3 | 4` (`3pi/4`, `5pi/4`, `7pi/4`, `9pi/4`).
const N_2: f64 = above(0x4002_D97C);
const N_3: f64 = above(0x400F_6A7A);
const N_4: f64 = above(0x4015_FDBC);
const N_ROUND: f64 = above(0x401C_463B);
/// `|x| < BIG`: libm's `ix < 0x413921fb` (`|x| ~< 2^20 pi/2`), the one-term `PIO2_1` range.
const BIG: f64 = f64::from_bits(0x4139_21FB_u64 << 32);
/// `2^-16`.
const TWO_M16: f64 = f64::from_bits(0x3EF0_0000_0000_0000);
const SIGN: u64 = 1 << 63;
const EXPONENT: u64 = 0x7FF0_0000_0000_0000;

/// What the algorithm needs of its number type: `f64` (one argument) or [`Lanes`] (four, each
/// operation written out lane by lane so that LLVM vectorises it). One generic body, so the
/// two do the same IEEE operations.
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
{
    /// One flag per lane.
    type Mask: Copy;
    /// Every lane `c`.
    fn k(c: f64) -> Self;
    /// `|x|`.
    fn abs(self) -> Self;
    /// `self < c` per lane (false for NaN).
    fn lt(self, c: f64) -> Self::Mask;
    /// `self == c` per lane.
    fn eq(self, c: f64) -> Self::Mask;
    /// `a | b` per lane.
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `self` with the sign of `s`.
    fn copysign(self, s: Self) -> Self;
    /// `2^e` for `self = m 2^e` normal (`self` with its mantissa bits cleared).
    fn binade(self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn k(c: f64) -> Self {
        c
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::from_bits(self.to_bits() & !SIGN)
    }
    #[inline(always)]
    fn lt(self, c: f64) -> bool {
        self < c
    }
    #[inline(always)]
    fn eq(self, c: f64) -> bool {
        self == c
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        core::hint::select_unpredictable(m, a, b)
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        f64::from_bits((self.to_bits() & !SIGN) | (s.to_bits() & SIGN))
    }
    #[inline(always)]
    fn binade(self) -> Self {
        f64::from_bits(self.to_bits() & EXPONENT)
    }
}

macro_rules! four {
    ($f:expr) => {{
        let f = $f;
        [f(0), f(1), f(2), f(3)]
    }};
}

impl Real for Lanes {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn k(c: f64) -> Self {
        Lanes::splat(c)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Lanes(four!(|l: usize| f64::abs(self.0[l])))
    }
    #[inline(always)]
    fn lt(self, c: f64) -> [bool; LANES] {
        four!(|l: usize| self.0[l] < c)
    }
    #[inline(always)]
    fn eq(self, c: f64) -> [bool; LANES] {
        four!(|l: usize| self.0[l] == c)
    }
    #[inline(always)]
    fn or(a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        four!(|l: usize| a[l] | b[l])
    }
    #[inline(always)]
    fn select(m: [bool; LANES], a: Self, b: Self) -> Self {
        Lanes(four!(|l: usize| core::hint::select_unpredictable(
            m[l], a.0[l], b.0[l]
        )))
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        Lanes(four!(|l: usize| f64::abs(self.0[l]).copysign(s.0[l])))
    }
    #[inline(always)]
    fn binade(self) -> Self {
        Lanes(four!(|l: usize| f64::binade(self.0[l])))
    }
}

/// The branch-free common path: `(sin x, cos x, a, y0)`; the results are libm's where
/// [`fast`] of `a = |x|` and `y0` holds.
#[inline(always)]
pub(crate) fn sincos_fast<T: Real>(x: T) -> (T, T, T, T) {
    let a = x.abs();
    // Selections are blends by 0/1 indicators (`u * p + v * (1 - p)`: exact, `u` and `v`
    // finite on the common path, no zero results there), which vectorise; `f64` selects
    // would become branches.
    let (one, zero) = (T::k(1.0), T::k(0.0));
    let ind = |m| T::select(m, one, zero);
    let blend = |p: T, u: T, v: T| u * p + v * (one - p);
    // n: libm's choice (thresholds below 9pi/4, round(x * 2/pi) above).
    let rounded = (x * INV_PIO2 + TO_INT) + -TO_INT;
    let below_pio4 = ind(a.lt(PIO4));
    let k = (one - below_pio4)
        + (one - ind(a.lt(N_2)))
        + (one - ind(a.lt(N_3)))
        + (one - ind(a.lt(N_4)));
    let f_n = blend(ind(a.lt(N_ROUND)), k.copysign(x), rounded);
    // y0 + y1 = x - n pi/2 (rem_pio2, first iteration).
    let r = x - f_n * PIO2_1;
    let w = f_n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    // k_sin(y0, y1, 1) and k_sin(x, 0, 0) (then y0 = x).
    let z = y0 * y0;
    let zz = z * z;
    let rs = (z * (z * S4 + S3) + S2) + z * zz * (z * S6 + S5);
    let v = z * y0;
    let s_reduced = y0 - ((z * (y1 * 0.5 - v * rs) - y1) - v * S1);
    let s_direct = y0 + v * (z * rs + S1);
    let s = blend(below_pio4, s_direct, s_reduced);
    // k_cos(y0, y1).
    let rc = z * (z * (z * C3 + C2) + C1) + zz * zz * (z * (z * C6 + C5) + C4);
    let hz = z * 0.5;
    let w = one - hz;
    let c = w + (((one - w) - hz) + (z * rc - y0 * y1));
    // Quadrant n mod 4 from m = n - 4 round(n / 4) in {-2, -1, 0, 1, 2}:
    // 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 = -1 (-c, s).
    let m = f_n - ((f_n * 0.25 + TO_INT) + -TO_INT) * 4.0;
    let (plus1, minus1) = (ind(m.eq(1.0)), ind(m.eq(-1.0)));
    let two = ind(T::or(m.eq(2.0), m.eq(-2.0)));
    let odd = plus1 + minus1;
    let sin = blend(odd, c, s) * (one - (two + minus1) * 2.0);
    let cos = blend(odd, s, c) * (one - (two + plus1) * 2.0);
    (sin, cos, a, y0)
}

/// Whether the common path is libm's: not libm's second iteration (the exponent of `y0` more
/// than 16 below that of `x`), `|x| < 2^20 pi/2`, finite (every comparison false for NaN),
/// and not tiny (`|x| < 2^-27 sqrt 2`, where libm returns `(x, 1)`, signed zeros included).
#[inline(always)]
pub(crate) fn fast(a: f64, y0: f64) -> bool {
    (TINY..BIG).contains(&a) && y0.abs() >= a.binade() * TWO_M16
}

/// `(sin x, cos x)`, bit for bit `libm::sincos(x)` (fdlibm's algorithm: see the
/// [module documentation](self) for the formulas): a branch-free reduction by the nearest
/// multiple of `pi/2` and fdlibm's polynomials, `libm::sincos` itself for `|x| >= 2^20 pi/2`,
/// for `x` within a relative `2^-16` of a multiple of `pi/2`, for `|x| < 2^-27 sqrt 2`, and
/// for infinities and NaN.
///
/// About 180 instructions a call against libm's 107 (callgrind, joint-sized angles): it
/// computes every case and blends; its purpose is the vectorised [`sincos_lanes`].
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    let (s, c, a, y0) = sincos_fast(x);
    if fast(a, y0) { (s, c) } else { libm::sincos(x) }
}

/// `(sin x, cos x)` of every entry of `x`, four at a time through [`sincos_lanes`]: entry for
/// entry bit for bit [`sincos`] (and `libm::sincos`). Meant for the generated one-state
/// kernels (every sine and cosine of a kernel in one call: `EmitOptions::sincos_all` of
/// `vjoint-codegen`), once [`sincos_lanes`] is faster than libm; not used by them yet.
#[inline]
pub fn sincos_all<const N: usize>(x: [f64; N]) -> [(f64, f64); N] {
    let mut out = [(0.0, 1.0); N];
    for (o, x) in out.chunks_mut(LANES).zip(x.chunks(LANES)) {
        let mut a = [0.0; LANES];
        for (a, &x) in a.iter_mut().zip(x) {
            *a = x;
        }
        let (s, c) = sincos_lanes(Lanes(a));
        for (o, sc) in o.iter_mut().zip(s.0.into_iter().zip(c.0)) {
            *o = sc;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The common path is taken (no libm call) for ordinary angles, and is libm's there.
    #[test]
    fn ordinary_angles_take_the_branch_free_path() {
        let mut slow = 0;
        for i in 0..=20_000 {
            let x = -10.0 + 0.001 * f64::from(i) + 1e-7;
            let (s, c, a, y0) = sincos_fast(x);
            if fast(a, y0) {
                assert_eq!((s.to_bits(), c.to_bits()), {
                    let (ls, lc) = libm::sincos(x);
                    (ls.to_bits(), lc.to_bits())
                });
            } else {
                slow += 1;
            }
        }
        assert!(slow <= 8, "{slow} of 20001 took libm's path");
        // Near a multiple of pi/2 the one-iteration reduction is not enough.
        let (_, _, a, y0) = sincos_fast(core::f64::consts::PI);
        assert!(!fast(a, y0));
    }
}

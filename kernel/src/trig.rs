//! vjoint's own sine and cosine: [`sincos`] for one `f64`, [`lanes::sincos`](crate::lanes::sincos)
//! for four, the same IEEE operations on every lane (a batch lane is bit for bit the one-state
//! kernel's value).
//!
//! # Algorithm
//!
//! fdlibm's (Sun Microsystems, 1993), as ported by musl and by the MIT-licensed Rust `libm`
//! crate (`src/math/{sincos,rem_pio2,k_sin,k_cos}.rs`), the crate the project already depends
//! on; only the control flow is rewritten so that the common path has no branch (every case is
//! computed and selected), which lets LLVM vectorise the lane version:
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
//! 3. Quadrant: `n mod 4 = 0, 1, 2, 3` gives `(s, c), (c, -s), (-s, -c), (-c, s)`; for
//!    `|x| < 2^-27 sqrt 2` the result is `(x, 1)` (as libm's).
//!
//! The one-iteration reduction is accurate unless `x` is very close to a multiple of `pi/2`
//! (cancellation: the exponent of `y0` more than 16 below that of `x`, where `rem_pio2` adds a
//! second and third iteration), and `n * PIO2_1` is exact only for `|x| < 2^20 pi/2` (above,
//! libm uses the Payne-Hanek reduction). Those arguments, infinities and NaN (rare: a joint
//! angle is small and finite) are handed to `libm::sincos` itself. Every operation elsewhere
//! is libm's in libm's order, so the results are libm's bit for bit (the tests check `10^6`
//! arguments).

use crate::lanes::{LANES, Lanes};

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
/// `|x| < TINY`: libm's `ix < 0x3e46a09e` (`|x| < 2^-27 sqrt 2`), result `(x, 1)`.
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

/// `if c { a } else { b }`, written as a value so the common path has no branch.
#[inline(always)]
fn pick(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

/// The branch-free common path: `(sin x, cos x, fallback)`, `fallback` true where the
/// one-iteration reduction does not apply (the first two are then meaningless).
#[inline(always)]
pub(crate) fn sincos_fast(x: f64) -> (f64, f64, bool) {
    let a = f64::from_bits(x.to_bits() & !SIGN);
    // n: libm's choice (thresholds below 9pi/4, round(x * 2/pi) above).
    let rounded = (x * INV_PIO2 + TO_INT) - TO_INT;
    let k = pick(a >= PIO4, 1.0, 0.0)
        + pick(a >= N_2, 1.0, 0.0)
        + pick(a >= N_3, 1.0, 0.0)
        + pick(a >= N_4, 1.0, 0.0);
    let fixed = f64::from_bits(k.to_bits() | (x.to_bits() & SIGN));
    let f_n = pick(a < N_ROUND, fixed, rounded);
    // y0 + y1 = x - n pi/2 (rem_pio2, first iteration).
    let r = x - f_n * PIO2_1;
    let w = f_n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    // k_sin(y0, y1, 1) and k_sin(x, 0, 0) (then y0 = x).
    let z = y0 * y0;
    let zz = z * z;
    let rs = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6);
    let v = z * y0;
    let s_reduced = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * S1);
    let s_direct = y0 + v * (S1 + z * rs);
    let s = pick(a < PIO4, s_direct, s_reduced);
    // k_cos(y0, y1).
    let rc = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + (z * rc - y0 * y1));
    // Quadrant n mod 4: the low bits of n + 1.5 * 2^52 are those of n (two's complement).
    let q = (f_n + TO_INT).to_bits();
    let odd = 0u64.wrapping_sub(q & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (cb & odd) | (sb & !odd);
    let cos = (sb & odd) | (cb & !odd);
    let sin = f64::from_bits(sin ^ ((q & 2) << 62));
    let cos = f64::from_bits(cos ^ ((q.wrapping_add(1) & 2) << 62));
    let tiny = a < TINY;
    let sin = pick(tiny, x, sin);
    let cos = pick(tiny, 1.0, cos);
    // libm's second iteration (exponent of y0 more than 16 below x's), |x| >= 2^20 pi/2,
    // infinities and NaN (every comparison false).
    let scale = f64::from_bits(a.to_bits() & EXPONENT) * TWO_M16;
    let fast = a < BIG && f64::from_bits(y0.to_bits() & !SIGN) >= scale;
    (sin, cos, !fast)
}

/// `(sin x, cos x)`, bit for bit `libm::sincos(x)` (fdlibm's algorithm: see the
/// [module documentation](self) for the formulas): a branch-free reduction by the nearest
/// multiple of `pi/2` and fdlibm's polynomials, `libm::sincos` itself for `|x| >= 2^20 pi/2`,
/// for `x` within a relative `2^-16` of a multiple of `pi/2`, and for infinities and NaN.
///
/// The generated one-state kernels call it (or [`lanes::sincos`](crate::lanes::sincos), the
/// same operations on four arguments at once).
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    let (s, c, fallback) = sincos_fast(x);
    if fallback { libm::sincos(x) } else { (s, c) }
}

/// `(sin x, cos x)` of every entry of `x`, four at a time through
/// [`lanes::sincos`](crate::lanes::sincos) (vectorised): entry for entry bit for bit
/// [`sincos`] (and `libm::sincos`). The generated one-state kernels compute all the sines and
/// cosines they need in one call of it.
#[inline]
pub fn sincos_all<const N: usize>(x: [f64; N]) -> [(f64, f64); N] {
    let mut out = [(0.0, 1.0); N];
    for (o, x) in out.chunks_mut(LANES).zip(x.chunks(LANES)) {
        let mut a = [0.0; LANES];
        for (a, &x) in a.iter_mut().zip(x) {
            *a = x;
        }
        let (s, c) = crate::lanes::sincos(Lanes(a));
        for (o, sc) in o.iter_mut().zip(s.0.into_iter().zip(c.0)) {
            *o = sc;
        }
    }
    out
}

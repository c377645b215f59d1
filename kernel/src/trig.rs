//! vjoint's own sine and cosine: [`sincos`] for one `f64`, [`sincos_lanes`] for four and
//! [`sincos_all`] for an array; within 1 ulp of `libm::sincos` (not bit for bit), shorter than
//! libm's for the joint-sized angles of the generated kernels.
//!
//! # Algorithm
//!
//! fdlibm's (Sun Microsystems, 1993; as ported by musl and by the MIT-licensed Rust `libm`
//! crate, `src/math/{rem_pio2,k_sin,k_cos}.rs`), cut down to one path for `|x| < 10^5`:
//!
//! 1. Reduction. `t = x * 2/pi + 1.5 * 2^52` (the low bits of `t` are `n = round(x * 2/pi)`
//!    in two's complement), `n = t - 1.5 * 2^52`. With `pi/2 = PIO2_1 + PIO2_1T` (`PIO2_1` the
//!    first 33 bits of `pi/2`, so `n * PIO2_1` is exact for `|n| < 2^20`), fdlibm's first
//!    iteration: `r = x - n*PIO2_1`, `w = n*PIO2_1T`, `y0 = r - w`, `y1 = (r - y0) - w`, so
//!    `y0 + y1 = x - n pi/2` to within about `|n| 2^-86`.
//! 2. fdlibm's kernels on `[-pi/4, pi/4]` with the tail `y1` (`k_sin(y0, y1, 1)`,
//!    `k_cos(y0, y1)`), no branch on `|x| <= pi/4` (`n = 0` gives `y1 = 0`).
//! 3. Quadrant from the low bits `q` of `t`: swap if `q & 1`, sign of sine `q & 2`, of cosine
//!    `(q + 1) & 2` (integer operations on the sign bit).
//!
//! `libm::sincos` itself takes over when the reduction error could show (`|y0| < |n| 2^-30`,
//! `x` close to a nonzero multiple of `pi/2`), for `|x| >= 10^5` and for infinities and NaN.
//! The results are within 1 ulp of libm's (the tests check `1.1 * 10^6` arguments: 99.6 %
//! equal), not always bit for bit.
//!
//! # Cost (callgrind, SSE2 baseline, six joint-sized angles, `kernel/examples/sincos_profile`)
//!
//! [`sincos_all`] of six: about 470 instructions against 670 for six `libm::sincos` (wall
//! clock about 1.5x faster); [`sincos_lanes`]: about 50 per sine-cosine pair. One [`sincos`]
//! alone is not faster than libm (about 130 against 110): the gain is the vectorisation.

use crate::lanes::{LANES, Lanes};

/// `2/pi` (libm's `INV_PIO2`).
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// `1.5 * 2^52`: `t + TO_INT - TO_INT` rounds `t` to the nearest integer (ties to even).
const TO_INT: f64 = 6755399441055744.0;
/// First 33 bits of `pi/2` (libm's `PIO2_1`).
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// `pi/2 - PIO2_1` (libm's `PIO2_1T`).
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
/// Above this `|x|`, libm.
const BOUND: f64 = 1e5;
/// `2^-30`: `|y0| >= |n| 2^-30` keeps the reduction error (`|n| 2^-86`) below `2^-56 |y0|`.
const TWO_M30: f64 = f64::from_bits(0x3E10_0000_0000_0000);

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

/// Element by element (`L` elements, one IEEE operation per element per step, so that LLVM
/// vectorises the arrays and every element is bit for bit the `L = 1` result).
macro_rules! each {
    (|$i:ident| $e:expr) => {
        core::array::from_fn::<_, L, _>(|$i| $e)
    };
}

/// The short path on `L` arguments: `(sin x, cos x, ok)`, the results valid where `ok` (else
/// call libm).
#[inline(always)]
fn short<const L: usize>(x: [f64; L]) -> ([f64; L], [f64; L], [bool; L]) {
    let t: [f64; L] = each!(|i| x[i] * INV_PIO2 + TO_INT);
    let n: [f64; L] = each!(|i| t[i] - TO_INT);
    let r: [f64; L] = each!(|i| x[i] - n[i] * PIO2_1);
    let w: [f64; L] = each!(|i| n[i] * PIO2_1T);
    let y0: [f64; L] = each!(|i| r[i] - w[i]);
    let y1: [f64; L] = each!(|i| (r[i] - y0[i]) - w[i]);
    // NaN fails both comparisons.
    let ok: [bool; L] = each!(|i| (x[i].abs() < BOUND) & (y0[i].abs() >= n[i].abs() * TWO_M30));
    let z: [f64; L] = each!(|i| y0[i] * y0[i]);
    let zz: [f64; L] = each!(|i| z[i] * z[i]);
    // k_sin(y0, y1, 1).
    let rs: [f64; L] = each!(|i| (z[i] * (z[i] * S4 + S3) + S2) + z[i] * zz[i] * (z[i] * S6 + S5));
    let v: [f64; L] = each!(|i| z[i] * y0[i]);
    let s: [f64; L] =
        each!(|i| y0[i] - ((z[i] * (y1[i] * 0.5 - v[i] * rs[i]) - y1[i]) - v[i] * S1));
    // k_cos(y0, y1).
    let rc: [f64; L] =
        each!(|i| z[i] * (z[i] * (z[i] * C3 + C2) + C1)
            + zz[i] * zz[i] * (z[i] * (z[i] * C6 + C5) + C4));
    let hz: [f64; L] = each!(|i| z[i] * 0.5);
    let w: [f64; L] = each!(|i| 1.0 - hz[i]);
    let c: [f64; L] = each!(|i| w[i] + (((1.0 - w[i]) - hz[i]) + (z[i] * rc[i] - y0[i] * y1[i])));
    // Quadrant from the low bits q of t: 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 (-c, s); bit
    // operations only (a swap mask and two sign bits).
    let q: [u64; L] = each!(|i| t[i].to_bits());
    let swap: [u64; L] = each!(|i| 0u64.wrapping_sub(q[i] & 1));
    let (sb, cb): ([u64; L], [u64; L]) = (each!(|i| s[i].to_bits()), each!(|i| c[i].to_bits()));
    let sin: [f64; L] =
        each!(|i| f64::from_bits(((cb[i] & swap[i]) | (sb[i] & !swap[i])) ^ ((q[i] & 2) << 62)));
    let cos: [f64; L] = each!(|i| f64::from_bits(
        ((sb[i] & swap[i]) | (cb[i] & !swap[i])) ^ ((q[i].wrapping_add(1) & 2) << 62)
    ));
    (sin, cos, ok)
}

/// `(sin x, cos x)` within 1 ulp of `libm::sincos(x)` (see the [module documentation](self)):
/// one branch-free path for `|x| < 10^5` away from the multiples of `pi/2`, `libm::sincos`
/// for the rest (large, infinite or NaN `x`, or `x` within a relative `2^-30 |n|` of `n pi/2`,
/// `n != 0`).
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    let ([s], [c], [ok]) = short([x]);
    if ok { (s, c) } else { libm::sincos(x) }
}

/// `L` arguments at once: [`sincos`] of each (the same operations, vectorised), libm for the
/// elements that need it.
#[inline(always)]
fn sincos_n<const L: usize>(x: [f64; L]) -> ([f64; L], [f64; L]) {
    let (mut s, mut c, ok) = short(x);
    if !ok.iter().all(|&o| o) {
        for i in 0..L {
            if !ok[i] {
                (s[i], c[i]) = libm::sincos(x[i]);
            }
        }
    }
    (s, c)
}

/// `(sin x, cos x)` per lane, each lane bit for bit [`sincos`] of that lane (the same
/// operations on every lane; LLVM vectorises them).
#[inline(always)]
pub fn sincos_lanes(x: Lanes) -> (Lanes, Lanes) {
    let (s, c) = sincos_n::<LANES>(x.0);
    (Lanes(s), Lanes(c))
}

/// `(sin x, cos x)` of every entry of `x`, entry for entry bit for bit [`sincos`] (all of
/// them at once, vectorised). Meant for the generated one-state kernels (every sine and cosine
/// of a kernel in one call: `EmitOptions::sincos_all` of `vjoint-codegen`).
#[inline(always)]
pub fn sincos_all<const N: usize>(x: [f64; N]) -> [(f64, f64); N] {
    let (s, c) = sincos_n::<N>(x);
    core::array::from_fn(|i| (s[i], c[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The short path is taken (no libm call) for ordinary angles, and within 1 ulp there.
    #[test]
    fn ordinary_angles_take_the_short_path() {
        let mut slow = 0;
        for i in 0..=20_000 {
            let x = -10.0 + 0.001 * f64::from(i) + 1e-7;
            let ([s], [c], [ok]) = short([x]);
            if ok {
                let (ls, lc) = libm::sincos(x);
                assert!((s - ls).abs() <= f64::EPSILON * ls.abs().max(0.1), "{x}");
                assert!((c - lc).abs() <= f64::EPSILON * lc.abs().max(0.1), "{x}");
            } else {
                slow += 1;
            }
        }
        assert_eq!(slow, 0);
        // Zero is on the short path (n = 0), signed zero kept.
        let ([s], [c], [ok]) = short([-0.0]);
        assert!(ok && s.to_bits() == (-0.0f64).to_bits() && c == 1.0);
        // Near a multiple of pi/2 libm takes over.
        for x in [core::f64::consts::PI, f64::NAN, f64::INFINITY, 1e6] {
            assert!(!short([x]).2[0], "{x}");
        }
    }
}

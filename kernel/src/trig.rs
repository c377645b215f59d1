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
/// of a kernel in one call: `EmitOptions::sincos_all` of `vjoint-codegen`). LLVM vectorises
/// it in pairs (`xmm` registers, also where AVX2 is enabled: its vectoriser splits six or seven
/// angles into pairs); the dispatched kernels' AVX2 copy calls
/// [`Isa::sincos_all`](crate::dispatch::Isa::sincos_all) instead, four at a time.
#[inline(always)]
pub fn sincos_all<const N: usize>(x: [f64; N]) -> [(f64, f64); N] {
    let (s, c) = sincos_n::<N>(x);
    core::array::from_fn(|i| (s[i], c[i]))
}

/// [`short`] and [`sincos_all`] in AVX2 intrinsics, four lanes per instruction, for
/// [`Isa::sincos_all`](crate::dispatch::Isa::sincos_all) in the kernels' AVX2 copy.
///
/// The functions are `unsafe` and `#[inline(always)]`, not `#[target_feature]`: they are
/// compiled into their caller, the AVX2 copy of `dispatch::run`, where the intrinsics inline
/// too. (As `#[target_feature]` functions LLVM kept them out of line, and the seven angles went
/// through memory: stored one by one, loaded four at a time, a failed store-to-load
/// forwarding each, slower than the pairs.) Callers must run them on a CPU with AVX2 only.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
pub(crate) mod avx2 {
    use core::arch::x86_64::{
        __m256d, __m256i, _CMP_GE_OQ, _CMP_LT_OQ, _mm_cvtsd_f64, _mm_unpackhi_pd, _mm256_add_epi64,
        _mm256_add_pd, _mm256_and_pd, _mm256_and_si256, _mm256_andnot_si256, _mm256_castpd_si256,
        _mm256_castpd256_pd128, _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_extractf128_pd,
        _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_si256, _mm256_set_pd, _mm256_set1_epi64x,
        _mm256_set1_pd, _mm256_setzero_si256, _mm256_slli_epi64, _mm256_sub_epi64, _mm256_sub_pd,
        _mm256_xor_si256,
    };

    use super::{
        BOUND, C1, C2, C3, C4, C5, C6, INV_PIO2, Lanes, PIO2_1, PIO2_1T, S1, S2, S3, S4, S5, S6,
        TO_INT, TWO_M30,
    };

    /// [`super::short`] of four lanes, operation for operation (so bit for bit): `(sin, cos,
    /// ok mask)`, bit `l` of the mask set where lane `l` is valid.
    #[inline(always)]
    unsafe fn short(x: __m256d) -> (__m256d, __m256d, i32) {
        // SAFETY: the caller's (AVX2 present).
        unsafe {
            let k = |c: f64| _mm256_set1_pd(c);
            let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
            let t = add(mul(x, k(INV_PIO2)), k(TO_INT));
            let n = sub(t, k(TO_INT));
            let r = sub(x, mul(n, k(PIO2_1)));
            let w = mul(n, k(PIO2_1T));
            let y0 = sub(r, w);
            let y1 = sub(sub(r, y0), w);
            let abs =
                |v: __m256d| _mm256_and_pd(v, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)));
            // Ordered, quiet comparisons: NaN fails both, as in `super::short`.
            let small = _mm256_cmp_pd::<_CMP_LT_OQ>(abs(x), k(BOUND));
            let away = _mm256_cmp_pd::<_CMP_GE_OQ>(abs(y0), mul(abs(n), k(TWO_M30)));
            let ok = _mm256_movemask_pd(_mm256_and_pd(small, away));
            let z = mul(y0, y0);
            let zz = mul(z, z);
            let rs = add(
                add(mul(z, add(mul(z, k(S4)), k(S3))), k(S2)),
                mul(mul(z, zz), add(mul(z, k(S6)), k(S5))),
            );
            let v = mul(z, y0);
            let s = sub(
                y0,
                sub(
                    sub(mul(z, sub(mul(y1, k(0.5)), mul(v, rs))), y1),
                    mul(v, k(S1)),
                ),
            );
            let rc = add(
                mul(z, add(mul(z, add(mul(z, k(C3)), k(C2))), k(C1))),
                mul(mul(zz, zz), add(mul(z, add(mul(z, k(C6)), k(C5))), k(C4))),
            );
            let hz = mul(z, k(0.5));
            let w = sub(k(1.0), hz);
            let c = add(
                w,
                add(sub(sub(k(1.0), w), hz), sub(mul(z, rc), mul(y0, y1))),
            );
            // The quadrant, as in `super::short`: a swap mask and two sign bits.
            let q = _mm256_castpd_si256(t);
            let one = _mm256_set1_epi64x(1);
            let two = _mm256_set1_epi64x(2);
            let swap = _mm256_sub_epi64(_mm256_setzero_si256(), _mm256_and_si256(q, one));
            let (sb, cb): (__m256i, __m256i) = (_mm256_castpd_si256(s), _mm256_castpd_si256(c));
            let pick = |a: __m256i, b: __m256i| {
                _mm256_or_si256(_mm256_and_si256(a, swap), _mm256_andnot_si256(swap, b))
            };
            let sin_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(q, two));
            let cos_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(q, one), two));
            let sin = _mm256_castsi256_pd(_mm256_xor_si256(pick(cb, sb), sin_sign));
            let cos = _mm256_castsi256_pd(_mm256_xor_si256(pick(sb, cb), cos_sign));
            (sin, cos, ok)
        }
    }

    /// The four lanes of `v`.
    #[inline(always)]
    unsafe fn lanes(v: __m256d) -> [f64; 4] {
        // SAFETY: the caller's (AVX2 present).
        unsafe {
            let lo = _mm256_castpd256_pd128(v);
            let hi = _mm256_extractf128_pd::<1>(v);
            [
                _mm_cvtsd_f64(lo),
                _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
                _mm_cvtsd_f64(hi),
                _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
            ]
        }
    }

    /// [`super::sincos_all`] four entries at a time (the last group padded with zeros); where
    /// [`short`] leaves a lane, every entry again through [`super::sincos`] (libm for that one).
    #[inline(always)]
    pub(crate) unsafe fn sincos_all<const N: usize>(x: [f64; N]) -> [(f64, f64); N] {
        // SAFETY: the caller's (AVX2 present).
        unsafe {
            let mut out = [(0.0, 0.0); N];
            // The first four groups written out (`N` is a constant, the tests fold away): a loop
            // over them is not unrolled. More than 16 angles, in a loop.
            let mut ok = group(&x, &mut out, 0);
            if N > 4 {
                ok &= group(&x, &mut out, 4);
            }
            if N > 8 {
                ok &= group(&x, &mut out, 8);
            }
            if N > 12 {
                ok &= group(&x, &mut out, 12);
            }
            let mut start = 16;
            while start < N {
                ok &= group(&x, &mut out, start);
                start += 4;
            }
            if !ok {
                fixup(&x, &mut out);
            }
            out
        }
    }

    /// [`super::sincos_lanes`]: the four lanes in one register.
    #[inline(always)]
    pub(crate) unsafe fn sincos_lanes(x: Lanes) -> (Lanes, Lanes) {
        // SAFETY: the caller's (AVX2 present).
        unsafe {
            let [a, b, c, d] = x.0;
            let (s, c, ok) = short(_mm256_set_pd(d, c, b, a));
            if ok == 0b1111 {
                (Lanes(lanes(s)), Lanes(lanes(c)))
            } else {
                fixup_lanes(x)
            }
        }
    }

    /// [`super::sincos_lanes`] lane by lane through [`super::sincos`] (libm where needed).
    #[cold]
    #[inline(never)]
    fn fixup_lanes(x: Lanes) -> (Lanes, Lanes) {
        let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
        for l in 0..4 {
            (s[l], c[l]) = super::sincos(x.0[l]);
        }
        (Lanes(s), Lanes(c))
    }

    /// Entries `start..start + 4` of [`sincos_all`] (those that exist); whether all four lanes
    /// are valid.
    #[inline(always)]
    unsafe fn group<const N: usize>(x: &[f64; N], out: &mut [(f64, f64); N], start: usize) -> bool {
        // SAFETY: the caller's (AVX2 present).
        unsafe {
            let at = |i: usize| x.get(i).copied().unwrap_or(0.0);
            let v = _mm256_set_pd(at(start + 3), at(start + 2), at(start + 1), at(start));
            let (s, c, ok) = short(v);
            let (s, c) = (lanes(s), lanes(c));
            for (l, o) in out.iter_mut().skip(start).take(4).enumerate() {
                *o = (s[l], c[l]);
            }
            ok == 0b1111
        }
    }

    /// Every entry through [`super::sincos`]: the same bits as [`short`] where it is valid,
    /// libm where not.
    #[cold]
    #[inline(never)]
    fn fixup<const N: usize>(x: &[f64; N], out: &mut [(f64, f64); N]) {
        for (o, &v) in out.iter_mut().zip(x) {
            *o = super::sincos(v);
        }
    }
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

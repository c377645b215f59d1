//! Run-time dispatch of the generated kernels to a build for the CPU they run on.
//!
//! Every generated kernel and control step is one body compiled twice: once for the target's
//! baseline (SSE2 on x86_64) and once with AVX2 and FMA enabled, and [`run`] picks the second
//! where the CPU has both (x86-64-v3: every x86_64 CPU since about 2015). The AVX2 copy packs
//! four `f64` lanes per instruction instead of two (the batch kernels' [`Lanes`](crate::lanes::Lanes)
//! are one register), writes three-operand instructions (fewer register copies) and
//! vectorises the one-state code's independent operations more widely.
//!
//! **The results are the same bits either way.** Both copies perform the same IEEE operations
//! in the same order: Rust never contracts `a * b + c` into a fused multiply-add, and the
//! generated code calls no `mul_add`, so enabling FMA changes which instructions can be chosen,
//! never a rounding. `tests/generated_dispatch.rs` checks every shipped kernel and step bit for
//! bit on both paths ([`set_baseline_only`] forces the baseline copy).
//!
//! The body learns which copy it is compiled into from the [`Isa`] it is given, a constant in
//! each copy: the AVX2 copy's [`Isa::sincos_all`] takes the sines and cosines four at a time
//! in AVX2 registers (`core::arch` intrinsics, the same IEEE operations: the same bits), the
//! baseline copy's is [`crate::sincos_all`].
//!
//! `unsafe` is used for two things, both behind the CPU's own answer (`cpuid`, through `cpufeatures`):
//! calling the `#[target_feature]` copy (running AVX2 instructions on a CPU without them is
//! undefined), and the intrinsics of [`Isa::sincos_all`], whose AVX2 `Isa` only that copy can
//! hold (its field is private). On other architectures [`run`] is the body, nothing else.
//!
//! The generated code stays free of `unsafe`: each function's body is a local type
//! implementing [`Body`], whose `run` is `#[inline(always)]` so that it is compiled into both
//! copies.

use core::sync::atomic::{AtomicU8, Ordering::Relaxed};

/// The body of one generated kernel or step: its arguments in `self`, its operations in
/// [`run`](Body::run).
///
/// Implementations mark `run` `#[inline(always)]`: the module's [`run`] relies on it being
/// compiled into its AVX2 copy (a body left out of line would run the baseline build on every
/// CPU, still correct).
pub trait Body {
    /// What the kernel returns.
    type Output;
    /// The kernel's operations, for the copy `isa` names.
    fn run(self, isa: Isa) -> Self::Output;
}

/// Which copy of a [`Body`] runs: the baseline or the AVX2 one. Only [`run`] makes one (the
/// AVX2 one only where the CPU has AVX2 and FMA), so its operations may use the instructions
/// it names.
#[derive(Clone, Copy, Debug)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// The baseline copy's: what runs on any CPU of the target (also where [`run`] is not
    /// used).
    pub const BASELINE: Isa = Isa { avx2: false };

    /// Whether this is the AVX2 copy.
    #[inline(always)]
    pub fn is_avx2(self) -> bool {
        self.avx2
    }

    /// [`crate::sincos_all`], bit for bit: in the AVX2 copy four angles per instruction
    /// (`ymm` registers), in the baseline copy two.
    #[inline(always)]
    #[allow(unsafe_code)]
    pub fn sincos_all<const N: usize>(self, x: [f64; N]) -> [(f64, f64); N] {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: an `Isa` with `avx2` set is made only by `run_avx2`, which runs only
            // where `uses_avx2` found AVX2 and FMA.
            return unsafe { crate::trig::avx2::sincos_all(x) };
        }
        crate::sincos_all(x)
    }

    /// [`crate::lanes::sincos`], bit for bit: in the AVX2 copy the four lanes in one `ymm`
    /// register through AVX2 intrinsics (one test of the four lanes' validity), in the
    /// baseline copy the portable code.
    #[inline(always)]
    #[allow(unsafe_code)]
    pub fn sincos_lanes(
        self,
        x: crate::lanes::Lanes,
    ) -> (crate::lanes::Lanes, crate::lanes::Lanes) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: as in `sincos_all`.
            return unsafe { crate::trig::avx2::sincos_lanes(x) };
        }
        crate::lanes::sincos(x)
    }
}

/// Not yet detected.
const UNKNOWN: u8 = 0;
/// AVX2 and FMA are present and allowed.
const AVX2: u8 = 1;
/// The baseline copy: the CPU lacks AVX2 or FMA, or [`set_baseline_only`] asked for it.
const BASELINE: u8 = 2;

static PATH: AtomicU8 = AtomicU8::new(UNKNOWN);

#[cfg(target_arch = "x86_64")]
cpufeatures::new!(avx2_fma, "avx2", "fma");

#[cold]
fn detect() -> bool {
    #[cfg(target_arch = "x86_64")]
    let avx2 = avx2_fma::get();
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    // A racing `set_baseline_only(true)` wins: store only over `UNKNOWN`.
    let found = if avx2 { AVX2 } else { BASELINE };
    match PATH.compare_exchange(UNKNOWN, found, Relaxed, Relaxed) {
        Ok(_) => avx2,
        Err(now) => now == AVX2,
    }
}

/// Whether [`run`] takes the AVX2 copy: the CPU has AVX2 and FMA (detected once, on the first
/// call) and [`set_baseline_only`] has not turned it off. Always `false` off x86_64.
#[inline(always)]
pub fn uses_avx2() -> bool {
    match PATH.load(Relaxed) {
        AVX2 => true,
        BASELINE => false,
        _ => detect(),
    }
}

/// Make [`run`] take the baseline copy on every CPU (`true`), or detect again (`false`): for
/// comparing the two copies, or for reproducing a result computed on a CPU without AVX2 (the
/// bits are the same, so this is a check, not a fix). Process-wide; safe to call at any time.
pub fn set_baseline_only(baseline: bool) {
    PATH.store(if baseline { BASELINE } else { UNKNOWN }, Relaxed);
}

/// Run `body` on the build of it for this CPU: [`Body::run`] compiled with AVX2 and FMA where
/// [`uses_avx2`], else the baseline build. The same bits either way (module documentation).
#[inline(always)]
#[allow(unsafe_code)]
pub fn run<B: Body>(body: B) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    if uses_avx2() {
        // SAFETY: `uses_avx2` is true only when `cpuid` reported AVX2 and FMA (and the OS
        // saves the AVX state): the instructions `run_avx2` may use exist on this CPU.
        return unsafe { run_avx2(body) };
    }
    body.run(Isa::BASELINE)
}

/// [`Body::run`] compiled with AVX2 and FMA enabled (the body is `#[inline(always)]`, so its
/// operations are compiled here, for these features).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<B: Body>(body: B) -> B::Output {
    body.run(Isa { avx2: true })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dot<'a>(&'a [f64; 8], &'a [f64; 8]);
    impl Body for Dot<'_> {
        type Output = f64;
        #[inline(always)]
        fn run(self, _: Isa) -> f64 {
            self.0.iter().zip(self.1).map(|(a, b)| a * b).sum()
        }
    }

    /// Both copies give the same bits, and the switch is obeyed.
    #[test]
    fn both_copies_agree_and_the_switch_is_obeyed() {
        let a = [0.1, -2.3, 4.5e3, 1e-7, 3.3, -0.7, 2.0, 9.9];
        let b = [1.7, 0.3, -2.2e-3, 5e6, -1.1, 0.9, 8.8, 1e-3];
        let scalar: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!(run(Dot(&a, &b)).to_bits() == scalar.to_bits());
        set_baseline_only(true);
        assert!(!uses_avx2());
        assert!(run(Dot(&a, &b)).to_bits() == scalar.to_bits());
        set_baseline_only(false);
        #[cfg(target_arch = "x86_64")]
        assert_eq!(uses_avx2(), avx2_fma::get());
    }

    /// The AVX2 copy's sines and cosines ([`Isa::sincos_all`], [`Isa::sincos_lanes`]) are
    /// [`crate::sincos`]'s, bit for bit, entry for entry:
    /// for every array length up to 20 (one to five groups of four, the last padded; past 16 in
    /// the loop), over ordinary angles and the arguments libm takes (NaN, infinities, large,
    /// near the multiples of pi/2), in every position of a group.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_sines_are_the_portable_ones() {
        if !avx2_fma::get() {
            return;
        }
        let avx2 = Isa { avx2: true };
        let special = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e6,
            -3e5,
            core::f64::consts::PI,
            core::f64::consts::FRAC_PI_2,
            -core::f64::consts::FRAC_PI_2 * 3.0,
            -0.0,
            0.0,
            1e-300,
            99_999.9,
        ];
        let mut pool: [f64; 4096] =
            core::array::from_fn(|i| -7.0 + 14.0 * (i as f64 + 0.37) / 4096.0);
        for (k, &x) in special.iter().enumerate() {
            pool[k * 331 + 5] = x;
        }
        fn check<const N: usize>(avx2: Isa, pool: &[f64]) {
            for start in 0..pool.len() - N {
                let x: [f64; N] = core::array::from_fn(|i| pool[start + i]);
                let got = avx2.sincos_all(x);
                for (i, &(s, c)) in got.iter().enumerate() {
                    let (es, ec) = crate::sincos(x[i]);
                    assert!(
                        s.to_bits() == es.to_bits() && c.to_bits() == ec.to_bits(),
                        "N = {N}, x = {}: ({s}, {c}) against ({es}, {ec})",
                        x[i]
                    );
                }
            }
        }
        // The batch kernels' four lanes, every window of the pool.
        for w in pool.windows(4) {
            let x = crate::lanes::Lanes([w[0], w[1], w[2], w[3]]);
            let (s, c) = avx2.sincos_lanes(x);
            for (l, &v) in w.iter().enumerate() {
                let (es, ec) = crate::sincos(v);
                assert!(
                    s.0[l].to_bits() == es.to_bits() && c.0[l].to_bits() == ec.to_bits(),
                    "lanes, x = {v}"
                );
            }
        }
        macro_rules! lengths { ($($n:literal)*) => { $(check::<$n>(avx2, &pool);)* } }
        lengths!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20);
    }
}

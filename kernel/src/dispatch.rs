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
//! This is the crate's one `unsafe` block: calling a `#[target_feature]` function is `unsafe`
//! because running AVX2 instructions on a CPU without them is undefined, and the call sits
//! behind the CPU's own answer (`cpuid`, through `cpufeatures`). On other architectures [`run`]
//! is the body, nothing else.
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
    /// The kernel's operations.
    fn run(self) -> Self::Output;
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
    body.run()
}

/// [`Body::run`] compiled with AVX2 and FMA enabled (the body is `#[inline(always)]`, so its
/// operations are compiled here, for these features).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<B: Body>(body: B) -> B::Output {
    body.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dot<'a>(&'a [f64; 8], &'a [f64; 8]);
    impl Body for Dot<'_> {
        type Output = f64;
        #[inline(always)]
        fn run(self) -> f64 {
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
}

//! vjoint's `sincos` (scalar, lanes, arrays) against `libm::sincos` (fdlibm's full algorithm:
//! thresholds, three reduction iterations, Payne-Hanek; its error is below 1 ulp): over 10^6
//! seeded arguments in every range a joint angle (or anything else) can take, the two are at
//! most 1 ulp apart (most results equal); the lane and array versions are bit for bit the
//! scalar one on every element.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use vjoint_kernel::lanes::Lanes;

/// SplitMix64: a small seeded generator (reproducible, no dependency).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-1, 1)`.
    fn signed_unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Distance in units in the last place (0 for two NaN, and for +0 against -0 only if equal
/// bits: signed zeros are 1 apart here on purpose).
fn ulps(a: f64, b: f64) -> u64 {
    if a.is_nan() && b.is_nan() {
        return 0;
    }
    if a.is_nan() || b.is_nan() {
        return u64::MAX;
    }
    let key = |x: f64| {
        let b = x.to_bits();
        if b >> 63 == 1 {
            -((b & !(1 << 63)) as i128) - 1
        } else {
            b as i128
        }
    };
    (key(a) - key(b)).unsigned_abs() as u64
}

/// Draws one argument.
type Draw = Box<dyn Fn(&mut Rng) -> f64>;

/// The argument families, each named, with a closure drawing one argument.
fn families() -> Vec<(&'static str, Draw)> {
    // libm's thresholds (high words): pi/4, 3pi/4, 5pi/4, 7pi/4, 9pi/4, 2^20 pi/2, tiny, and
    // the cancellation cases pi/2, pi, 3pi/2, 2pi.
    const HIGH_WORDS: [u64; 11] = [
        0x3FE9_21FB,
        0x4002_D97C,
        0x400F_6A7A,
        0x4015_FDBC,
        0x401C_463B,
        0x4139_21FB,
        0x3E46_A09E,
        0x3FF9_21FB,
        0x4009_21FB,
        0x4012_D97C,
        0x4019_21FB,
    ];
    let near = |step: f64| {
        move |r: &mut Rng| {
            let k = (r.below(10_001) as f64) * if r.next() & 1 == 0 { 1.0 } else { -1.0 };
            let x = k * step;
            match r.below(3) {
                // A few ulps away.
                0 => {
                    let d = r.below(129) as i64 - 64;
                    f64::from_bits((x.to_bits() as i64 + d) as u64)
                }
                // A relative 2^-60 .. 2^-1 away.
                1 => x + x.abs().max(step) * r.signed_unit() * 2f64.powi(-(r.below(60) as i32)),
                _ => x,
            }
        }
    };
    vec![
        (
            "|x| < pi/4",
            Box::new(|r: &mut Rng| FRAC_PI_4 * r.signed_unit()),
        ),
        ("|x| < 10", Box::new(|r: &mut Rng| 10.0 * r.signed_unit())),
        ("|x| < 1e3", Box::new(|r: &mut Rng| 1e3 * r.signed_unit())),
        ("|x| < 1e5", Box::new(|r: &mut Rng| 1e5 * r.signed_unit())),
        ("near k pi/2", Box::new(near(FRAC_PI_2))),
        ("near k pi/4", Box::new(near(FRAC_PI_4))),
        (
            "libm thresholds",
            Box::new(|r: &mut Rng| {
                let h = HIGH_WORDS[r.below(11) as usize] + r.below(3) - 1;
                let sign = (r.next() & 1) << 63;
                f64::from_bits(sign | h << 32 | (r.next() & 0xFFFF_FFFF))
            }),
        ),
        (
            "tiny 2^-70 .. 2^-20",
            Box::new(|r: &mut Rng| r.signed_unit() * 2f64.powi(-20 - r.below(50) as i32)),
        ),
        (
            "subnormal",
            Box::new(|r: &mut Rng| f64::from_bits((r.next() & (1 << 63)) | (r.next() >> 12))),
        ),
        (
            "large 1e5 .. 1e300",
            Box::new(|r: &mut Rng| r.signed_unit() * 10f64.powi(5 + r.below(296) as i32)),
        ),
        ("any bits", Box::new(|r: &mut Rng| f64::from_bits(r.next()))),
    ]
}

const SPECIAL: [f64; 9] = [
    0.0,
    -0.0,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    f64::MIN_POSITIVE,
    f64::MAX,
    FRAC_PI_4,
    FRAC_PI_2,
];

/// Draws `per_family` arguments of every family (plus the special values).
fn arguments(per_family: usize) -> Vec<(&'static str, f64)> {
    let mut r = Rng(0x5EED_0F00_0022);
    let mut out: Vec<(&'static str, f64)> = SPECIAL.iter().map(|&x| ("special", x)).collect();
    for (name, f) in families() {
        out.extend((0..per_family).map(|_| (name, f(&mut r))));
    }
    out
}

#[test]
fn sincos_is_within_one_ulp_of_libm_over_a_million_arguments() {
    let args = arguments(100_000);
    assert!(args.len() >= 1_000_000);
    // (name, count, bit-equal, max ulp of sin, max ulp of cos)
    let mut stats: Vec<(&str, usize, usize, u64, u64)> = Vec::new();
    let mut worst = (0u64, 0.0f64);
    for &(name, x) in &args {
        let (s, c) = vjoint_kernel::sincos(x);
        let (ls, lc) = libm::sincos(x);
        let (us, uc) = (ulps(s, ls), ulps(c, lc));
        if us.max(uc) > worst.0 {
            worst = (us.max(uc), x);
        }
        if stats.last().is_none_or(|l| l.0 != name) {
            stats.push((name, 0, 0, 0, 0));
        }
        let st = stats.last_mut().unwrap();
        st.1 += 1;
        st.2 += usize::from(
            s.to_bits() == ls.to_bits() && c.to_bits() == lc.to_bits()
                || (s.is_nan() && ls.is_nan() && c.is_nan() && lc.is_nan()),
        );
        st.3 = st.3.max(us);
        st.4 = st.4.max(uc);
    }
    let (mut n, mut equal) = (0, 0);
    for (name, count, eq, us, uc) in &stats {
        println!(
            "{name:>22}: {count:>7} arguments, {:>9.5} % bit-equal, max ulp sin {us}, cos {uc}",
            100.0 * *eq as f64 / *count as f64
        );
        n += count;
        equal += eq;
    }
    println!(
        "all: {n} arguments, {equal} bit-equal; worst {} ulp at {:e}",
        worst.0, worst.1
    );
    assert!(
        worst.0 <= 1,
        "{} ulp at x = {:e} ({:#x})",
        worst.0,
        worst.1,
        worst.1.to_bits()
    );
    // Most results are libm's to the bit (the same polynomials; the two differ by the
    // polynomial evaluation for |x| <= pi/4 and by the last reduction bits).
    assert!(equal * 10 >= n * 9, "{equal} of {n} bit-equal");
}

#[test]
fn lanes_are_the_scalar_function_to_the_bit() {
    // Lanes mixing every family (fast and fallback lanes side by side): shuffled arguments.
    let mut args: Vec<f64> = arguments(20_000).into_iter().map(|(_, x)| x).collect();
    let mut r = Rng(7);
    for i in (1..args.len()).rev() {
        args.swap(i, r.below(i as u64 + 1) as usize);
    }
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    let mut checked = 0;
    for chunk in args.chunks_exact(4) {
        let x = Lanes([chunk[0], chunk[1], chunk[2], chunk[3]]);
        let (s, c) = vjoint_kernel::sincos_lanes(x);
        for l in 0..4 {
            let (ss, sc) = vjoint_kernel::sincos(chunk[l]);
            assert!(
                same(s.0[l], ss) && same(c.0[l], sc),
                "lane {l} of {chunk:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 200_000);
}

#[test]
fn known_values() {
    let (s, c) = vjoint_kernel::sincos(std::f64::consts::PI / 6.0);
    assert!(
        (s - 0.5).abs() < 2e-16 && (c - 0.75f64.sqrt()).abs() < 2e-16,
        "{s} {c}"
    );
    let (s, c) = vjoint_kernel::sincos(-0.0);
    assert!(s == 0.0 && s.is_sign_negative() && c == 1.0);
    let (s, c) = vjoint_kernel::sincos(f64::INFINITY);
    assert!(s.is_nan() && c.is_nan());
}

#[test]
fn sincos_all_is_the_scalar_function_entry_by_entry() {
    fn check<const N: usize>(r: &mut Rng) {
        let x: [f64; N] = std::array::from_fn(|_| 1e3 * r.signed_unit());
        let mut x = x;
        if N > 2 {
            x[N - 1] = f64::NAN;
            x[N - 2] = 1e300;
        }
        let all = vjoint_kernel::sincos_all(x);
        for (&(s, c), &x) in all.iter().zip(&x) {
            let (ls, lc) = vjoint_kernel::sincos(x);
            assert!(s.to_bits() == ls.to_bits() || s.is_nan() && ls.is_nan());
            assert!(c.to_bits() == lc.to_bits() || c.is_nan() && lc.is_nan());
        }
    }
    let mut r = Rng(3);
    for _ in 0..100 {
        check::<1>(&mut r);
        check::<3>(&mut r);
        check::<4>(&mut r);
        check::<6>(&mut r);
        check::<9>(&mut r);
    }
}

//! The one seeded generator of the tests.

use std::f64::consts::{FRAC_PI_2, PI};

/// SplitMix64 (Steele, Lea & Flood 2014): small, seeded, deterministic, no dependency. The
/// same seed gives the same sequence on every machine.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in [lo, hi] (inclusive).
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// Uniform integer in [0, n); 0 when `n` is 0.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// True with probability `p`.
    pub fn coin(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A uniformly chosen element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }

    /// Each coordinate uniform in [-s, s).
    pub fn vec3(&mut self, s: f64) -> [f64; 3] {
        [self.range(-s, s), self.range(-s, s), self.range(-s, s)]
    }

    /// A random direction, not normalised: length in (0.2, 1].
    pub fn direction(&mut self) -> [f64; 3] {
        loop {
            let v = self.vec3(1.0);
            let n = norm(v);
            if n > 0.2 && n <= 1.0 {
                return v;
            }
        }
    }

    /// A random unit vector (uniform on the sphere).
    pub fn unit3(&mut self) -> [f64; 3] {
        let v = self.direction();
        let n = norm(v);
        v.map(|x| x / n)
    }

    /// A length in [-s, s) that is exactly zero with probability `p_zero`.
    pub fn length(&mut self, p_zero: f64, s: f64) -> f64 {
        if self.coin(p_zero) {
            0.0
        } else {
            self.range(-s, s)
        }
    }

    /// An angle: with probability `p_special` exactly one of 0, +-pi/2, +-pi, otherwise
    /// uniform in [-pi, pi).
    pub fn angle(&mut self, p_special: f64) -> f64 {
        if self.coin(p_special) {
            *self.pick(&[0.0, FRAC_PI_2, -FRAC_PI_2, PI, -PI])
        } else {
            self.range(-PI, PI)
        }
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The seed of the property tests' own generator (proptest's `RngSeed::Fixed`): fixed in the
/// gate, so a CI run replays the same cases and a red run is the change's, not the dice's;
/// `VJOINT_PROPERTY_SEED=<integer>` picks another, `VJOINT_PROPERTY_SEED=random` a fresh one
/// (printed, so a failure can be replayed). Exploration beyond the gate is the fuzzers' job
/// (`fuzz/`).
pub fn property_seed() -> u64 {
    const GATE_SEED: u64 = 0x5eed_5eed_5eed;
    let seed = match std::env::var("VJOINT_PROPERTY_SEED").as_deref() {
        Err(_) => GATE_SEED,
        Ok("random") => {
            use std::hash::{BuildHasher, RandomState};
            RandomState::new().hash_one(std::process::id())
        }
        Ok(v) => v.parse().unwrap_or_else(|_| {
            panic!("VJOINT_PROPERTY_SEED must be unset, \"random\" or an integer, got {v:?}")
        }),
    };
    eprintln!("VJOINT_PROPERTY_SEED={seed}");
    seed
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn splitmix64_reference_values() {
        // The first outputs of SplitMix64 from seed 0 (Vigna's reference implementation).
        let mut r = Rng::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn ranges_hold() {
        let mut r = Rng::new(3);
        for _ in 0..10_000 {
            let x = r.range(-2.0, 5.0);
            assert!((-2.0..5.0).contains(&x));
            let k = r.int(2, 8);
            assert!((2..=8).contains(&k));
            let u = r.unit3();
            assert!(((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() - 1.0).abs() < 1e-15);
        }
    }
}

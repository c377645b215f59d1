//! The seeded benchmark inputs, shared by the criterion bench (`benches/kernels.rs`) and the
//! Pinocchio export (`examples/pinocchio_export.rs`), so that both sides of the Pinocchio
//! comparison walk through the same configurations: one source, included with `#[path]` by both.

use vjoint_test_support::Rng;

/// Configurations per benchmark (a power of two: the bench wraps its index with a mask).
pub const NCFG: usize = 1024;
/// Seed of the plain PUMA's configurations in the bench (`Inputs::new(.., 1)`).
pub const SEED_PLAIN: u64 = 1;
/// Seed of the joint accelerations of the inverse-dynamics benchmark.
pub const SEED_QDD: u64 = 99;
/// Seed of the torques of the forward-dynamics benchmark.
pub const SEED_TAU: u64 = 7;

/// One drawn configuration: real `q` in [-2.5, 2.5] rad, real `qd` in [-1, 1], the augmented
/// `qd` (virtual rates in [-0.1, 0.1], real rates at `real_index`) and a nearby `q` (within
/// 0.05 rad per joint) whose pose is the controllers' target.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Real joint positions.
    pub q: Vec<f64>,
    /// Real joint rates.
    pub qd_real: Vec<f64>,
    /// Augmented joint rates (chain order).
    pub qd: Vec<f64>,
    /// The configuration whose pose is the target.
    pub q_near: Vec<f64>,
}

/// The next configuration from `rng`, in the bench's order of draws: `q`, real `qd`, the
/// virtual rates (chain order), `q_near`.
pub fn draw(rng: &mut Rng, is_virtual: &[bool], real_index: &[usize]) -> Draw {
    let n = real_index.len();
    let q: Vec<f64> = (0..n).map(|_| rng.range(-2.5, 2.5)).collect();
    let qd_real: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let mut qd: Vec<f64> = is_virtual
        .iter()
        .map(|&v| if v { rng.range(-0.1, 0.1) } else { 0.0 })
        .collect();
    for (k, &c) in real_index.iter().enumerate() {
        qd[c] = qd_real[k];
    }
    let q_near: Vec<f64> = q.iter().map(|&x| x + rng.range(-0.05, 0.05)).collect();
    Draw {
        q,
        qd_real,
        qd,
        q_near,
    }
}

/// `count` vectors of `len` entries in [-lo_hi, lo_hi] from a fresh generator seeded `seed`
/// (the bench's joint accelerations and torques).
pub fn vectors(seed: u64, count: usize, len: usize, lo_hi: f64) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| (0..len).map(|_| rng.range(-lo_hi, lo_hi)).collect())
        .collect()
}

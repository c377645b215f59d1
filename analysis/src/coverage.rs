//! Rank coverage: do the virtual joints restore the rank the real arm loses?
//!
//! The real arm's singular families are found, clustered and named by [`crate::singular`]
//! (a bounded Newton projection onto `sigma_min = 0` from seeded starts within the position
//! limits). At every singular configuration found, the smallest singular value of the augmented task
//! Jacobian is reported: if it is still (numerically) zero, the virtual layout does not cover that
//! singularity, and the lost task direction (the left singular vector of `J_r`) says where a
//! virtual joint is needed. A virtual joint whose removal changes the augmented smallest
//! singular value at no configuration found, or whose column duplicates a real joint's column
//! everywhere (parallel axes through the same points), adds nothing and is reported too.
//!
//! Singular values come from the eigenvalues of `J J^T` (at most 6 x 6) by the runtime's cyclic
//! Jacobi solver, on runtime-sized matrices.

use crate::spectrum::largest_singular;
pub use crate::spectrum::{RANK_TOLERANCE, gram, smallest_singular, symmetric_eigen};
use vjoint_model::Model;

/// One singular configuration of the real arm and what the virtual joints make of it.
#[derive(Clone, Debug, PartialEq)]
pub struct SingularPoint {
    /// Real joint positions.
    pub q: Vec<f64>,
    /// Smallest singular value of the real task Jacobian there.
    pub real_sigma: f64,
    /// Smallest singular value of the augmented task Jacobian there.
    pub augmented_sigma: f64,
    /// The task direction the real arm has lost (unit, task-row order).
    pub lost_direction: Vec<f64>,
}

/// One singular family and whether the virtual layout covers it.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyCoverage {
    /// The family (name, condition, points).
    pub family: crate::singular::Family,
    /// The augmented Jacobian's smallest singular value at each of the family's points.
    pub augmented_sigma: Vec<f64>,
    /// Covered: the augmented smallest singular value is above zero at every point.
    pub covered: bool,
}

impl FamilyCoverage {
    /// The smallest augmented singular value over the family's points (infinite without
    /// points).
    pub fn smallest_augmented_sigma(&self) -> f64 {
        self.augmented_sigma
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// The family's point where the augmented Jacobian is weakest, with its smallest
    /// singular value (the first point, at 0, if none was measured).
    pub fn weakest_point(&self) -> (f64, &crate::singular::FamilyPoint) {
        self.augmented_sigma
            .iter()
            .zip(&self.family.points)
            .min_by(|a, b| a.0.total_cmp(b.0))
            .map(|(s, p)| (*s, p))
            .unwrap_or((0.0, &self.family.points[0]))
    }
}

/// What the search found.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageReport {
    /// The singular families, with the verdict of the virtual layout at each.
    pub families: Vec<FamilyCoverage>,
    /// What the search did (starts, iterations, Jacobian evaluations, starts given up).
    pub stats: crate::singular::SearchStats,
    /// Largest singular value seen (the scale of "numerically zero").
    pub scale: f64,
    /// Distinct singular configurations found, most singular first.
    pub singular: Vec<SingularPoint>,
    /// Singular configurations where the augmented Jacobian is still rank deficient.
    pub uncovered: Vec<SingularPoint>,
    /// Virtual joints (names) that matter at no configuration found.
    pub useless_virtual: Vec<String>,
    /// Virtual joints whose column equals a real joint's everywhere: `(virtual, real)`.
    pub duplicates: Vec<(String, String)>,
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn columns(j: &[Vec<f64>], keep: &[usize]) -> Vec<Vec<f64>> {
    j.iter()
        .map(|row| keep.iter().map(|&c| row[c]).collect())
        .collect()
}

fn task_jacobian(model: &Model, q: &[f64]) -> Vec<Vec<f64>> {
    let qa = model.augment(q, 0.0);
    vjoint_reference::to_rows(&vjoint_reference::task_jacobian(model, &qa))
}

/// Search for the real arm's singularities and check that the virtual joints cover them.
///
/// `starts`: number of seeded random starts of the search ([`crate::singular::SearchOptions`];
/// 24 finds the three families of the PUMA and UR5 arms; more finds more).
pub fn check_rank_coverage(model: &Model, starts: usize) -> CoverageReport {
    let real = model.real_chain_indices();
    let all: Vec<usize> = (0..model.dof()).collect();
    let bounds: Vec<(f64, f64)> = model
        .joints
        .iter()
        .map(|j| {
            j.limits
                .position
                .map_or((-std::f64::consts::PI, std::f64::consts::PI), |p| {
                    (p[0], p[1])
                })
        })
        .collect();
    let mut rng = Rng(0x5eed_cafe_f00d_u64 ^ 0x9e37_79b9);
    let random_q = |rng: &mut Rng| -> Vec<f64> {
        bounds
            .iter()
            .map(|&(lo, hi)| lo + (hi - lo) * rng.next())
            .collect()
    };
    let analysis = crate::singular::analyse(
        model,
        &crate::singular::SearchOptions {
            starts,
            ..crate::singular::SearchOptions::default()
        },
    );
    // Scale: the real arm's, and the augmented Jacobian's over a few random configurations.
    let mut scale: f64 = analysis.scale;
    let mut samples = Vec::new();
    for _ in 0..16 {
        let q = random_q(&mut rng);
        scale = scale.max(largest_singular(&task_jacobian(model, &q)));
        samples.push(q);
    }
    let zero = RANK_TOLERANCE * scale.max(f64::MIN_POSITIVE);

    let mut found: Vec<SingularPoint> = Vec::new();
    let mut families = Vec::new();
    for family in analysis.families {
        let mut sigmas = Vec::new();
        for p in &family.points {
            let j = task_jacobian(model, &p.q);
            let (augmented_sigma, _) = smallest_singular(&j);
            sigmas.push(augmented_sigma);
            found.push(SingularPoint {
                q: p.q.clone(),
                real_sigma: p.sigma,
                augmented_sigma,
                lost_direction: p.lost_direction.clone(),
            });
        }
        let covered = model.n_virtual() > 0 && sigmas.iter().all(|&s| s >= zero);
        families.push(FamilyCoverage {
            family,
            augmented_sigma: sigmas,
            covered,
        });
    }
    found.sort_by(|a, b| a.real_sigma.total_cmp(&b.real_sigma));

    let uncovered: Vec<SingularPoint> = if model.n_virtual() == 0 {
        Vec::new()
    } else {
        found
            .iter()
            .filter(|p| p.augmented_sigma < zero)
            .cloned()
            .collect()
    };

    // Virtual joints that matter nowhere, and exact duplicates of real columns.
    let mut useless_virtual = Vec::new();
    let mut duplicates = Vec::new();
    let points: Vec<&Vec<f64>> = found.iter().map(|p| &p.q).chain(samples.iter()).collect();
    for (vi, &vc) in model.virtual_chain_indices().iter().enumerate() {
        let name = model.virtual_joints[vi].name.clone();
        let without: Vec<usize> = all.iter().copied().filter(|&c| c != vc).collect();
        let matters = found.iter().any(|p| {
            let j = task_jacobian(model, &p.q);
            let with = smallest_singular(&j).0;
            let wo = smallest_singular(&columns(&j, &without)).0;
            with - wo > zero
        });
        if !found.is_empty() && !matters {
            useless_virtual.push(name.clone());
        }
        for (ri, &rc) in real.iter().enumerate() {
            let same = points.iter().all(|q| {
                let j = task_jacobian(model, q);
                j.iter()
                    .all(|row| (row[vc] - row[rc]).abs() <= 1e-12 * scale.max(1.0))
            });
            let nonzero = points.iter().any(|q| {
                task_jacobian(model, q)
                    .iter()
                    .any(|row| row[vc].abs() > zero)
            });
            if same && nonzero {
                duplicates.push((name.clone(), model.joints[ri].name.clone()));
            }
        }
    }
    CoverageReport {
        families,
        stats: analysis.stats,
        scale,
        singular: found,
        uncovered,
        useless_virtual,
        duplicates,
    }
}

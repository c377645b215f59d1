//! Rank coverage: do the virtual joints restore the rank the real arm loses?
//!
//! The real arm's singularities are found numerically, by minimising the smallest singular
//! value of the real task Jacobian `J_r(q)` (task rows x real columns) from seeded random
//! starts with a compass (pattern) search over the joint positions, within the position limits.
//! At every singular configuration found, the smallest singular value of the augmented task
//! Jacobian is reported: if it is still (numerically) zero, the virtual layout does not cover that
//! singularity, and the lost task direction (the left singular vector of `J_r`) says where a
//! virtual joint is needed. A virtual joint whose removal changes the augmented smallest
//! singular value at no configuration found, or whose column duplicates a real joint's column
//! everywhere (parallel axes through the same points), adds nothing and is reported too.
//!
//! Singular values come from the eigenvalues of `J J^T` (at most 6 x 6) by cyclic Jacobi.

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

/// What the search found.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageReport {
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

/// Relative threshold below which a singular value counts as zero.
pub const RANK_TOLERANCE: f64 = 1e-6;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Eigenvalues (ascending) and eigenvectors (columns) of a small symmetric matrix.
pub fn symmetric_eigen(a: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let mut a: Vec<Vec<f64>> = a.to_vec();
    let mut v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let values = order.iter().map(|&i| a[i][i]).collect();
    let vectors = (0..n)
        .map(|r| order.iter().map(|&i| v[r][i]).collect())
        .collect();
    (values, vectors)
}

/// Smallest singular value of `j` (rows x cols) and the matching left singular vector.
pub fn smallest_singular(j: &[Vec<f64>]) -> (f64, Vec<f64>) {
    let m = j.len();
    let jjt: Vec<Vec<f64>> = (0..m)
        .map(|a| {
            (0..m)
                .map(|b| j[a].iter().zip(&j[b]).map(|(x, y)| x * y).sum())
                .collect()
        })
        .collect();
    let (values, vectors) = symmetric_eigen(&jjt);
    let u = (0..m).map(|r| vectors[r][0]).collect();
    (values[0].max(0.0).sqrt(), u)
}

fn largest_singular(j: &[Vec<f64>]) -> f64 {
    let m = j.len();
    let jjt: Vec<Vec<f64>> = (0..m)
        .map(|a| {
            (0..m)
                .map(|b| j[a].iter().zip(&j[b]).map(|(x, y)| x * y).sum())
                .collect()
        })
        .collect();
    let (values, _) = symmetric_eigen(&jjt);
    values.last().copied().unwrap_or(0.0).max(0.0).sqrt()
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
/// `starts`: number of seeded random starts of the minimisation (12 is plenty for a 6-joint
/// arm's known families; more finds more).
pub fn check_rank_coverage(model: &Model, starts: usize) -> CoverageReport {
    let n = model.n_real();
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
    let mut rng = Rng(0x5eed_cafe_f00d_u64);
    let random_q = |rng: &mut Rng| -> Vec<f64> {
        bounds
            .iter()
            .map(|&(lo, hi)| lo + (hi - lo) * rng.next())
            .collect()
    };
    let sigma_real = |q: &[f64]| smallest_singular(&columns(&task_jacobian(model, q), &real)).0;

    // Scale: the largest singular value over a few random configurations.
    let mut scale: f64 = 0.0;
    let mut samples = Vec::new();
    for _ in 0..16 {
        let q = random_q(&mut rng);
        scale = scale.max(largest_singular(&task_jacobian(model, &q)));
        samples.push(q);
    }
    let zero = RANK_TOLERANCE * scale.max(f64::MIN_POSITIVE);

    // Compass search from each start.
    let mut found: Vec<SingularPoint> = Vec::new();
    for _ in 0..starts {
        let mut q = random_q(&mut rng);
        let mut f = sigma_real(&q);
        let mut step = 0.5;
        while step > 1e-9 && f > 1e-3 * zero {
            let mut improved = false;
            for i in 0..n {
                for dir in [1.0, -1.0] {
                    let mut t = q.clone();
                    t[i] = (t[i] + dir * step).clamp(bounds[i].0, bounds[i].1);
                    let ft = sigma_real(&t);
                    if ft < f {
                        q = t;
                        f = ft;
                        improved = true;
                    }
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        if f < zero
            && !found.iter().any(|p| {
                p.q.iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    < 1e-3
            })
        {
            let j = task_jacobian(model, &q);
            let (real_sigma, lost) = smallest_singular(&columns(&j, &real));
            let (augmented_sigma, _) = smallest_singular(&j);
            found.push(SingularPoint {
                q,
                real_sigma,
                augmented_sigma,
                lost_direction: lost,
            });
        }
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
        scale,
        singular: found,
        uncovered,
        useless_virtual,
        duplicates,
    }
}

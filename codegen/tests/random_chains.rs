//! The symbolic kernels, evaluated by the graph interpreter, against the independent faer
//! reference on seeded random chains written as TOML specs.
//!
//! Random chains: 2..12 real joints (revolute and prismatic, both DH conventions, exact right
//! angles and generic angles, zero and non-zero lengths and offsets), random positive definite
//! link inertias, rotor inertias (some zero), 0..6 virtual joints (revolute and prismatic, on the
//! base or any link, axis-aligned or oblique, with or without an origin offset), a random
//! control point and a random subset of task rows, sometimes a non-default gravity. Every kernel
//! is compared at several random configurations (and at q = 0) with random augmented rates,
//! virtual rates included.
//!
//! Singular families: planar arms stretched along x (the x row of the Jacobian vanishes) and
//! 6-joint arms with a spherical wrist at `q5 = 0` (joints 4 and 6 coincide). There, and at every
//! configuration above, the pivot test of the emitted Lambda kernel (mirrored here on the
//! interpreted pivots) must agree with the reference's `Ok`/`Err`.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;

use vjoint_codegen::sym::Kernels;
use vjoint_kernel::RELATIVE_PIVOT_TOLERANCE;
use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_test_support::Rng;
use vjoint_test_support::measure::rel_err;
use vjoint_test_support::spec::{JointDesc, SpecDesc, random_joint, random_spec, random_virtual};

/// Relative error bound of every kernel (scale: largest reference entry).
const TOL: f64 = 1e-10;
/// Scale floor (SI units, entries of order 1): a reference whose entries are all rounding-level
/// (e.g. the gravity torque of a vertical axis, `1e-16` in the reference and exact 0 here) is
/// compared against 1 instead of its own size.
const FLOOR: f64 = 1.0;

const KERNELS: [&str; 7] = [
    "pose",
    "jacobian",
    "mass",
    "gravity",
    "bias",
    "jdot_qdot",
    "lambda",
];

#[derive(Default)]
struct Stats {
    models: usize,
    configs: usize,
    worst: [f64; 7],
    worst_at: [String; 7],
    /// Lambda compared (both Ok).
    lambda_ok: usize,
    /// Both Err.
    lambda_err: usize,
    /// Disagreements within three decades of the pivot threshold (counted, not failed).
    borderline: usize,
    /// Worst Lambda error divided by the condition number of `J M^-1 J^T`.
    lambda_per_kappa: f64,
    failures: Vec<String>,
}

impl Stats {
    fn record(&mut self, k: usize, err: f64, label: &str, bound: f64, ctx: &dyn Fn() -> String) {
        if err > self.worst[k] || err.is_nan() {
            self.worst[k] = err;
            self.worst_at[k] = label.to_string();
        }
        if (err.is_nan() || err > bound) && self.failures.len() < 5 {
            self.failures.push(format!(
                "{} relative error {err:.3e} > {bound:.1e} at {label}\n{}",
                KERNELS[k],
                ctx()
            ));
        }
    }

    fn merge(&mut self, o: Stats) {
        self.models += o.models;
        self.configs += o.configs;
        for k in 0..7 {
            if o.worst[k] > self.worst[k] {
                self.worst[k] = o.worst[k];
                self.worst_at[k] = o.worst_at[k].clone();
            }
        }
        self.lambda_ok += o.lambda_ok;
        self.lambda_err += o.lambda_err;
        self.borderline += o.borderline;
        self.lambda_per_kappa = self.lambda_per_kappa.max(o.lambda_per_kappa);
        self.failures.extend(o.failures);
    }

    fn report(&self, title: &str) {
        let mut s = format!(
            "\n### {title}\n\n{} models, {} configurations; Lambda: {} Ok on both sides, {} Err on both sides, {} borderline\n\n| kernel | worst relative error | at |\n|---|---|---|\n",
            self.models, self.configs, self.lambda_ok, self.lambda_err, self.borderline
        );
        for (k, name) in KERNELS.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {name} | {:.2e} | {} |",
                self.worst[k], self.worst_at[k]
            );
        }
        let _ = writeln!(
            s,
            "\nworst Lambda error / cond(J M^-1 J^T): {:.2e}",
            self.lambda_per_kappa
        );
        eprintln!("{s}");
    }

    fn assert_clean(&self) {
        assert!(
            self.failures.is_empty(),
            "{} failure(s); first ones:\n\n{}",
            self.failures.len(),
            self.failures.join("\n-----\n")
        );
    }
}

fn rows(m: &faer::Mat<f64>) -> Vec<f64> {
    reference::to_rows(m).concat()
}

/// A random real configuration; revolute joints hit 0, +-pi/2 and pi exactly now and then.
fn random_q(rng: &mut Rng, model: &Model) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| match j.kind {
            vjoint_model::JointKind::Revolute => {
                if rng.coin(0.15) {
                    *rng.pick(&[0.0, FRAC_PI_2, -FRAC_PI_2, PI])
                } else {
                    rng.range(-PI, PI)
                }
            }
            vjoint_model::JointKind::Prismatic => rng.range(-0.5, 0.5),
        })
        .collect()
}

fn random_qd(rng: &mut Rng, model: &Model) -> Vec<f64> {
    (0..model.dof()).map(|_| rng.range(-2.0, 2.0)).collect()
}

/// What the emitted Lambda kernel decides from the interpreted pivots: `Ok` iff every pivot of
/// M and of `J M^-1 J^T` is above the relative tolerance. Also returns the smallest task-pivot
/// margin `d / (tol * scale)` (for the borderline test).
fn emitted_pivot_test(k: &Kernels, q: &[f64], qd: &[f64]) -> (bool, f64) {
    let mp = k.eval_vector(&k.mass_pivots, q, qd);
    let tp = k.eval_vector(&k.task_pivots, q, qd);
    let td = k.eval_vector(&k.task_diagonal, q, qd);
    let ms = mp.iter().fold(0.0f64, |a, &b| a.max(b));
    let ts = td.iter().fold(0.0f64, |a, &b| a.max(b));
    let mass_ok = mp.iter().all(|&d| d > RELATIVE_PIVOT_TOLERANCE * ms);
    let task_ok = tp.iter().all(|&d| d > RELATIVE_PIVOT_TOLERANCE * ts);
    let margin = tp
        .iter()
        .map(|&d| d / (RELATIVE_PIVOT_TOLERANCE * ts))
        .fold(
            f64::INFINITY,
            |a, b| if b.is_nan() { 0.0 } else { a.min(b) },
        );
    (mass_ok && task_ok, margin)
}

/// Compare every kernel of one model at the given configurations. Returns how many
/// configurations had Lambda `Ok` (on both sides).
fn check_model(
    spec: &SpecDesc,
    configs: &[(Vec<f64>, Vec<f64>)],
    label: &str,
    stats: &mut Stats,
) -> usize {
    let model = spec.model();
    let k = Kernels::build(&model);
    stats.models += 1;
    let mut oks = 0;
    for (c, (q, qd)) in configs.iter().enumerate() {
        stats.configs += 1;
        let at = format!("{label} config {c}");
        let ctx = || format!("q = {q:?}\nqd = {qd:?}\n--- spec ---\n{}", spec.to_toml());
        let qa = model.augment(q, 0.0);

        let pose = k.eval_matrix(&k.pose, q, qd).concat();
        let want = rows(&reference::pose(&model, &qa));
        stats.record(0, rel_err(&pose, &want[..12], FLOOR), &at, TOL, &ctx);

        let j = k.eval_matrix(&k.jacobian, q, qd).concat();
        let want = rows(&reference::task_jacobian(&model, &qa));
        stats.record(1, rel_err(&j, &want, FLOOR), &at, TOL, &ctx);

        let m = k.eval_matrix(&k.mass, q, qd).concat();
        let want = rows(&reference::mass_matrix(&model, &qa));
        stats.record(2, rel_err(&m, &want, FLOOR), &at, TOL, &ctx);

        let g = k.eval_vector(&k.gravity, q, qd);
        let want = reference::gravity_torques(&model, &qa);
        stats.record(3, rel_err(&g, &want, FLOOR), &at, TOL, &ctx);

        let b = k.eval_vector(&k.bias, q, qd);
        let want = reference::bias_torques(&model, &qa, qd);
        stats.record(4, rel_err(&b, &want, FLOOR), &at, TOL, &ctx);

        let a = k.eval_vector(&k.jdot_qdot, q, qd);
        let want = reference::jdot_qdot(&model, &qa, qd);
        stats.record(5, rel_err(&a, &want, FLOOR), &at, TOL, &ctx);

        let (emitted_ok, margin) = emitted_pivot_test(&k, q, qd);
        match (reference::lambda(&model, &qa), emitted_ok) {
            (Ok(l), true) => {
                oks += 1;
                stats.lambda_ok += 1;
                let lam = k.eval_matrix(&k.lambda, q, qd).concat();
                let want = rows(&l);
                let err = rel_err(&lam, &want, FLOOR);
                // Lambda inherits the conditioning of J M^-1 J^T: near a singularity the
                // two factorisations (faer's Cholesky, the generated LDL^T) legitimately
                // differ by about cond * eps. The bound is TOL unless the matrix is worse
                // conditioned than 1e6.
                let sv = l.singular_values().expect("svd converges");
                let kappa = sv.iter().cloned().fold(0.0, f64::max)
                    / sv.iter().cloned().fold(f64::INFINITY, f64::min);
                stats.lambda_per_kappa = stats.lambda_per_kappa.max(err / kappa);
                let bound = TOL * (kappa / 1e6).max(1.0);
                stats.record(6, err, &format!("{at} (cond {kappa:.1e})"), bound, &ctx);
            }
            (Err(_), false) => stats.lambda_err += 1,
            (r, e) => {
                if margin > 1e-3 && margin < 1e3 {
                    stats.borderline += 1;
                } else if stats.failures.len() < 5 {
                    stats.failures.push(format!(
                        "lambda: reference {} but the emitted pivot test says {} (smallest task pivot / threshold = {margin:.3e}) at {at}\n{}",
                        match r {
                            Ok(_) => "Ok".to_string(),
                            Err(e) => format!("Err({e:?})"),
                        },
                        if e { "Ok" } else { "Err" },
                        ctx()
                    ));
                }
            }
        }
    }
    oks
}

/// Several hundred random chains, 2..12 real joints, 0..6 virtual joints.
fn random_family(seed: u64, count: usize) -> Stats {
    let mut rng = Rng::new(seed);
    let mut stats = Stats::default();
    for i in 0..count {
        let n = 2 + i % 11;
        let nv = rng.int(0, 6);
        let spec = random_spec(&mut rng, "random", n, nv);
        let model = spec.model();
        let mut configs = vec![(vec![0.0; n], random_qd(&mut rng, &model))];
        for _ in 0..4 {
            configs.push((random_q(&mut rng, &model), random_qd(&mut rng, &model)));
        }
        check_model(
            &spec,
            &configs,
            &format!("random #{i} (n={n}, v={nv})"),
            &mut stats,
        );
    }
    stats
}

#[test]
fn random_chains_match_the_reference() {
    let stats = random_family(0x5eed_0001, 440);
    stats.report("random chains");
    assert!(stats.models >= 400);
    // Both outcomes of the pivot test occur in the random set.
    assert!(stats.lambda_ok > 100 && stats.lambda_err > 20);
    stats.assert_clean();
}

/// A planar arm in the base xy plane (alpha in {0, pi}, theta and q in {0, pi}): stretched or
/// folded along x, every joint axis meets the x axis, so the x row of J vanishes.
fn planar_stretched(rng: &mut Rng) -> (SpecDesc, Vec<f64>) {
    let n = rng.int(2, 6);
    let joints: Vec<JointDesc> = (0..n)
        .map(|_| {
            let mut j = random_joint(rng, 0.8);
            j.alpha = *rng.pick(&[0.0, PI, -PI]);
            j.theta = *rng.pick(&[0.0, PI]);
            j.a = rng.range(0.1, 0.5) * *rng.pick(&[1.0, -1.0]);
            j
        })
        .collect();
    let q = joints
        .iter()
        .map(|j| {
            if j.revolute {
                *rng.pick(&[0.0, PI, -PI])
            } else {
                rng.range(-0.5, 0.5)
            }
        })
        .collect();
    let virtuals = if rng.coin(0.5) {
        (0..rng.int(1, 2)).map(|_| random_virtual(rng, n)).collect()
    } else {
        Vec::new()
    };
    let task = *rng.pick(&[
        &["x", "y"][..],
        &["y", "x"],
        &["x", "y", "rz"],
        &["rz", "x", "y"],
        &["x", "y", "z"],
    ]);
    let spec = SpecDesc {
        name: "planar".into(),
        modified: rng.coin(0.5),
        gravity: None,
        joints,
        virtuals,
        cp_frame: Some(n - 1),
        cp_offset: [rng.range(-0.3, 0.3), 0.0, rng.range(-0.3, 0.3)],
        task: Some(task.to_vec()),
    };
    (spec, q)
}

/// Six joints, the last three a spherical wrist, at `q5 + theta5 = 0`: the axes of joints 4 and
/// 6 coincide and the 6-row task Jacobian has rank 5.
fn wrist_singular(rng: &mut Rng) -> (SpecDesc, Vec<f64>) {
    let modified = rng.coin(0.5);
    let mut joints: Vec<JointDesc> = (0..6).map(|_| random_joint(rng, 0.7)).collect();
    for j in &mut joints[3..] {
        j.revolute = true;
    }
    let s = *rng.pick(&[FRAC_PI_2, -FRAC_PI_2]);
    if modified {
        // alpha_4, a_4 on joint 5; alpha_5, a_5 on joint 6.
        joints[4].alpha = s;
        joints[4].a = 0.0;
        joints[4].d = 0.0;
        joints[5].alpha = -s;
        joints[5].a = 0.0;
    } else {
        joints[3].alpha = s;
        joints[3].a = 0.0;
        joints[4].alpha = -s;
        joints[4].a = 0.0;
        joints[4].d = 0.0;
    }
    let mut q: Vec<f64> = (0..6).map(|_| rng.range(-PI, PI)).collect();
    for (qi, j) in q.iter_mut().zip(&joints) {
        if !j.revolute {
            *qi = rng.range(-0.5, 0.5);
        }
    }
    q[4] = -joints[4].theta;
    let virtuals = if rng.coin(0.5) {
        (0..rng.int(1, 3)).map(|_| random_virtual(rng, 6)).collect()
    } else {
        Vec::new()
    };
    let spec = SpecDesc {
        name: "wrist".into(),
        modified,
        gravity: None,
        joints,
        virtuals,
        cp_frame: Some(5),
        cp_offset: rng.vec3(0.2),
        task: None,
    };
    (spec, q)
}

#[test]
fn singular_configurations_agree_on_lambda() {
    let mut rng = Rng::new(0x5eed_0002);
    let mut total = Stats::default();
    for (family, make) in [
        (
            "planar stretched",
            planar_stretched as fn(&mut Rng) -> (SpecDesc, Vec<f64>),
        ),
        ("spherical wrist at q5 = 0", wrist_singular),
    ] {
        let mut stats = Stats::default();
        let mut plain = 0;
        for i in 0..60 {
            let (spec, q) = make(&mut rng);
            let model = spec.model();
            let configs: Vec<_> = (0..2)
                .map(|_| (q.clone(), random_qd(&mut rng, &model)))
                .collect();
            let oks = check_model(&spec, &configs, &format!("{family} #{i}"), &mut stats);
            if spec.virtuals.is_empty() {
                plain += 1;
                // The construction is singular: without virtual joints both sides say Err.
                assert_eq!(
                    oks,
                    0,
                    "{family} #{i}: not singular?\nq = {q:?}\n{}",
                    spec.to_toml()
                );
            }
        }
        stats.report(family);
        assert!(plain >= 10 && stats.lambda_err >= 2 * plain);
        total.merge(stats);
    }
    total.assert_clean();
}

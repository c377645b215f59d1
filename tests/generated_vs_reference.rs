//! The generated kernels (compiled Rust from `vjoint-generated`) against the independent faer
//! reference, every kernel, 1000 seeded random configurations per shipped robot plus exactly
//! singular PUMA configurations. Tolerance: 1e-10 relative to the largest reference entry.

use vjoint_model::Model;
use vjoint_reference as reference;
use vjoint_runtime::Robot;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn load(name: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generated/robots")
        .join(format!("{name}.toml"));
    vjoint_model::load(p).unwrap().model
}

/// Worst relative error per kernel, for the report.
#[derive(Default, Debug)]
struct Worst {
    entries: Vec<(&'static str, f64)>,
    /// Configurations where cond(J M^-1 J^T) widened the Lambda bound beyond 1e-10.
    ill_conditioned: usize,
}

impl Worst {
    fn check(&mut self, what: &'static str, got: &[f64], want: &[f64], ctx: &str) {
        self.check_within(what, got, want, ctx, 1e-10);
    }

    /// `tol` relative to the largest reference entry.
    fn check_within(&mut self, what: &'static str, got: &[f64], want: &[f64], ctx: &str, tol: f64) {
        assert_eq!(got.len(), want.len(), "{what} length ({ctx})");
        let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let err = got
            .iter()
            .zip(want)
            .map(|(g, w)| (g - w).abs() / scale)
            .fold(0.0, f64::max);
        assert!(
            err < tol,
            "{what}: relative error {err:e} at {ctx}\n generated {got:?}\n reference {want:?}"
        );
        match self.entries.iter_mut().find(|(w, _)| *w == what) {
            Some((_, e)) => *e = e.max(err),
            None => self.entries.push((what, err)),
        }
    }
}

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

fn compare<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    model: &Model,
    q: [f64; N],
    qd_real: [f64; N],
    worst: &mut Worst,
) {
    let ctx = format!("{} q = {q:?}", model.name);
    let qa = model.augment(&q, 0.0);
    let mut qd = [0.0; D];
    for (k, &c) in robot.info().real_index.iter().enumerate() {
        qd[c] = qd_real[k];
    }
    let pose = reference::to_rows(&reference::pose(model, &qa)).concat();
    worst.check("pose", &flat(&robot.pose(&q)), &pose, &ctx);
    let j = reference::to_rows(&reference::task_jacobian(model, &qa)).concat();
    worst.check("jacobian", &flat(&robot.jacobian(&q)), &j, &ctx);
    let m = reference::to_rows(&reference::mass_matrix(model, &qa)).concat();
    worst.check("mass_matrix", &flat(&robot.mass_matrix(&q)), &m, &ctx);
    worst.check(
        "gravity",
        &robot.gravity(&q),
        &reference::gravity_torques(model, &qa),
        &ctx,
    );
    worst.check(
        "bias",
        &robot.bias(&q, &qd),
        &reference::bias_torques(model, &qa, &qd),
        &ctx,
    );
    worst.check(
        "jdot_qdot",
        &robot.jdot_qdot(&q, &qd),
        &reference::jdot_qdot(model, &qa, &qd),
        &ctx,
    );
    match (
        robot.operational_space_inertia(&q),
        reference::lambda(model, &qa),
    ) {
        (Ok(l), Ok(r)) => {
            // Lambda inverts A = J M^-1 J^T: near a singularity of the plain arm its entries
            // are only determined to about cond(A) * eps by ANY implementation, so the bound is
            // 1e-10 or 100 cond(A) eps, whichever is larger (cond from the reference's norms).
            let jr = reference::task_jacobian(model, &qa);
            let minv =
                reference::spd_inverse(&reference::mass_matrix(model, &qa)).expect("M is SPD");
            let a = &jr * &minv * jr.transpose();
            let norm = |m: &faer::Mat<f64>| {
                (0..m.nrows())
                    .map(|i| (0..m.ncols()).map(|j| m[(i, j)].abs()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let cond = norm(&a) * norm(&r);
            let tol = 1e-10f64.max(100.0 * cond * f64::EPSILON);
            if tol > 1e-10 {
                worst.ill_conditioned += 1;
            }
            worst.check_within(
                "operational_space_inertia",
                &flat(&l),
                &reference::to_rows(&r).concat(),
                &ctx,
                tol,
            )
        }
        (Err(_), Err(_)) => {}
        (g, r) => panic!("Lambda: generated {g:?} but reference {r:?} at {ctx}"),
    }
}

fn random_sweep<R: Robot<N, D, M>, const N: usize, const D: usize, const M: usize>(
    robot: &R,
    name: &str,
    seed: u64,
) -> Worst {
    let model = load(name);
    let mut rng = Rng(seed);
    assert_eq!(
        model.dof(),
        D,
        "{name}: generated and spec disagree on the chain size"
    );
    let mut worst = Worst::default();
    for _ in 0..1000 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-3.2, 3.2));
        let qd: [f64; N] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        compare(robot, &model, q, qd, &mut worst);
    }
    eprintln!("{name}: worst relative error per kernel over 1000 configurations: {worst:?}");
    worst
}

#[test]
fn puma560_generated_matches_reference() {
    random_sweep(&vjoint_generated::puma560::Puma560, "puma560", 1);
}

#[test]
fn puma560_plain_generated_matches_reference() {
    random_sweep(
        &vjoint_generated::puma560_plain::Puma560Plain,
        "puma560_plain",
        2,
    );
}

#[test]
fn planar2_generated_matches_reference() {
    random_sweep(&vjoint_generated::planar2::Planar2, "planar2", 3);
}

/// q2 that puts the wrist centre on the axis of joint 1 (x = 0 in frame 1 at q1 = 0), by
/// bisection on the reference's forward kinematics.
fn head_q2(model: &Model, q3: f64) -> f64 {
    let reach = |q2: f64| {
        let qa = model.augment(&[0.0, q2, q3, 0.0, 0.3, 0.0], 0.0);
        reference::pose(model, &qa)[(0, 3)]
    };
    let (mut lo, mut hi) = (-3.0, 0.0);
    assert!(reach(lo).signum() != reach(hi).signum(), "bracket");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if reach(mid).signum() == reach(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn exactly_singular_puma_configurations() {
    let plain = load("puma560_plain");
    let aug = load("puma560");
    let row = plain.joints[3].placement.dh().copied().unwrap_or_default();
    let (a3, d4) = (row.a, row.d);
    let elbow = d4.atan2(a3); // d4 c3 - a3 s3 = 0
    let up = head_q2(&plain, elbow);
    let configs: Vec<(&str, [f64; 6])> = vec![
        ("wrist", [0.3, -0.6, 0.4, 0.7, 0.0, -0.2]),
        (
            "wrist at pi",
            [0.3, -0.6, 0.4, 0.7, std::f64::consts::PI, -0.2],
        ),
        ("elbow", [0.2, -0.5, elbow, 0.4, 0.6, 0.1]),
        ("head", [0.1, head_q2(&plain, 0.4), 0.4, 0.3, 0.3, 0.2]),
        ("all three", [0.0, up, elbow, 0.0, 0.0, 0.0]),
    ];
    let mut worst = Worst::default();
    let qd = [0.5, -0.4, 0.3, 0.8, -0.6, 0.2];
    for (what, q) in &configs {
        // The plain arm has lost rank: both sides must say so.
        assert!(
            vjoint_generated::puma560_plain::operational_space_inertia(q).is_err(),
            "{what}: plain Lambda should be singular"
        );
        compare(
            &vjoint_generated::puma560_plain::Puma560Plain,
            &plain,
            *q,
            qd,
            &mut worst,
        );
        // The augmented arm keeps full rank.
        assert!(
            vjoint_generated::puma560::operational_space_inertia(q).is_ok(),
            "{what}: augmented Lambda must exist"
        );
        compare(
            &vjoint_generated::puma560::Puma560,
            &aug,
            *q,
            qd,
            &mut worst,
        );
    }
    eprintln!("singular configurations: worst relative error per kernel: {worst:?}");
}

#[test]
fn non_finite_input_is_reported() {
    let q = [0.1, f64::NAN, 0.2, 0.0, 0.3, 0.0];
    assert_eq!(
        vjoint_generated::puma560::operational_space_inertia(&q),
        Err(vjoint_runtime::KernelError::NonFiniteInput)
    );
}

/// The fused kernel is the six single kernels, bit for bit (the same graph nodes, evaluated in
/// the same order), at random states; the defaults of the trait agree too.
#[test]
fn fused_dynamics_terms_equal_the_single_kernels() {
    let mut rng = Rng(99);
    for _ in 0..200 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        let qd: [f64; 10] = std::array::from_fn(|_| rng.range(-2.0, 2.0));
        let r = vjoint_generated::puma560::Puma560;
        let t = r.dynamics_terms(&q, &qd);
        assert_eq!(t.pose, r.pose(&q));
        assert_eq!(t.jacobian, r.jacobian(&q));
        assert_eq!(t.mass, r.mass_matrix(&q));
        assert_eq!(t.gravity, r.gravity(&q));
        assert_eq!(t.bias, r.bias(&q, &qd));
        assert_eq!(t.jdot_qdot, r.jdot_qdot(&q, &qd));
    }
}

//! The generated plant (`--plant-model generated`): the real PUMA integrated with the generated
//! forward dynamics of `puma560_plain` gives the same accelerations as the faer reference plant
//! and the same closed-loop runs; arms without a generated plant fall back to the reference and
//! say so.

use vjoint::experiments::controllers::run_named;
use vjoint::experiments::run::{PlantModel, PlantOptions};
use vjoint::experiments::scenarios::scenario;
use vjoint_sim::{GeneratedPlant, Plant, ReferencePlant};

fn model(name: &str) -> vjoint_model::Model {
    let p = format!(
        "{}/generated/robots/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    vjoint_model::load(p).unwrap().model
}

#[test]
fn generated_plant_accelerations_equal_the_reference_plant() {
    let reference = ReferencePlant::<6>::new(&model("puma560")).unwrap();
    let generated = GeneratedPlant::<_, 6>(vjoint_generated::puma560_plain::Puma560Plain);
    let mut x: u64 = 0x9e37_79b9;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..500 {
        let q: [f64; 6] = std::array::from_fn(|_| 3.1 * next());
        let qd: [f64; 6] = std::array::from_fn(|_| 2.0 * next());
        let tau: [f64; 6] = std::array::from_fn(|_| 40.0 * next());
        let a = reference.acceleration(&q, &qd, &tau).unwrap();
        let b = generated.acceleration(&q, &qd, &tau).unwrap();
        let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for i in 0..6 {
            assert!(
                (a[i] - b[i]).abs() < 1e-10 * scale,
                "qdd[{i}] at q = {q:?}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn generated_plant_runs_equal_reference_runs() {
    let s = scenario("wrist").unwrap();
    let m = model("puma560");
    let robot = vjoint_generated::puma560::Puma560;
    let r = run_named(&robot, &m, "virtual-osc", &s, PlantOptions::IDEAL).unwrap();
    let g = run_named(
        &robot,
        &m,
        "virtual-osc",
        &s,
        PlantOptions::IDEAL.with_model(PlantModel::Generated),
    )
    .unwrap();
    assert_eq!(r.plant_model, PlantModel::Reference);
    assert_eq!(g.plant_model, PlantModel::Generated);
    assert_eq!(r.records.len(), g.records.len());
    let worst = r
        .records
        .iter()
        .zip(&g.records)
        .flat_map(|(a, b)| a.q.iter().zip(&b.q).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    // Two implementations of the same dynamics through a 3 s closed loop.
    assert!(
        worst < 1e-8,
        "largest joint-position difference {worst:e} rad"
    );
}

#[test]
fn planar_arm_falls_back_to_the_reference_plant() {
    let s = scenario("planar2").unwrap();
    let run = run_named(
        &vjoint_generated::planar2::Planar2,
        &model("planar2"),
        "virtual-osc",
        &s,
        PlantOptions::IDEAL.with_model(PlantModel::Generated),
    )
    .unwrap();
    assert_eq!(run.plant_model, PlantModel::Reference);
}

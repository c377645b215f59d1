//! The plain PUMA 560 against the Robotics Toolbox / Pinocchio values in
//! `tests/data/puma560_akb_rtb.json` (provenance in `tests/data/README.md`).

use serde_json::Value;
use vjoint_reference::{bias_torques, from_rows, gravity_torques, jacobian, mass_matrix, pose};
use vjoint_test_support::{mat::max_diff, measure::max_diff_vec, shipped::load};

const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/puma560_akb_rtb.json"
);

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix(v: &Value) -> faer::Mat<f64> {
    from_rows(
        &v.as_array()
            .expect("rows")
            .iter()
            .map(vector)
            .collect::<Vec<_>>(),
    )
}

#[test]
fn plain_puma_matches_robotics_toolbox() {
    let text = std::fs::read_to_string(PATH)
        .unwrap_or_else(|e| panic!("the reference data {PATH} is missing ({e})"));
    let data: Value = serde_json::from_str(&text).expect("valid JSON");
    let plain = load("puma560_plain");
    let mut rigid = plain.clone();
    for j in &mut rigid.joints {
        j.rotor_inertia = 0.0;
    }
    let samples = data["samples"].as_array().expect("samples");
    assert!(samples.len() >= 3);
    let mut worst = [0.0_f64; 6];
    for s in samples {
        let name = s["name"].as_str().unwrap_or("?");
        let q = vector(&s["q"]);
        let qd = vector(&s["qd"]);
        let errs = [
            max_diff(&pose(&plain, &q), &matrix(&s["T"])),
            max_diff(&jacobian(&plain, &q), &matrix(&s["J0"])),
            max_diff(&mass_matrix(&plain, &q), &matrix(&s["M"])),
            max_diff(&mass_matrix(&rigid, &q), &matrix(&s["M_rigid"])),
            max_diff_vec(&gravity_torques(&plain, &q), &vector(&s["g"])),
            max_diff_vec(&bias_torques(&plain, &q, &qd), &vector(&s["Cqd"])),
        ];
        for (k, (e, what)) in errs
            .iter()
            .zip(["T", "J0", "M", "M_rigid", "g", "Cqd"])
            .enumerate()
        {
            assert!(*e < 1e-9, "{name}: {what} differs by {e:e}");
            worst[k] = worst[k].max(*e);
        }
    }
    println!("worst |ref - RTB| for T J0 M M_rigid g Cqd: {worst:?}");
}

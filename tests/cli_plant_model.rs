//! `vjoint simulate --plant-model`: the generated plant runs, both plants are timed, a bad
//! value is refused with clap's message, and an arm without a generated plant says so.

mod cli_support;
use cli_support::vjoint;

#[test]
fn both_plant_models_run_and_the_speed_up_is_reported() {
    let out = vjoint(&[
        "simulate",
        "wrist",
        "--controller",
        "virtual-osc",
        "--plant",
        "ideal",
        "--plant-model",
        "both",
    ]);
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("plant: reference (1 runs in"), "{text}");
    assert!(text.contains("plant: generated (1 runs in"), "{text}");
    assert!(
        text.contains("wall time of the runs: reference plant"),
        "{text}"
    );
    // The two plants give the same closed loop: both table rows are equal.
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("wrist      virtual-osc"))
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert_eq!(rows[0], rows[1]);
}

#[test]
fn planar_arm_without_a_generated_plant_says_so() {
    let out = vjoint(&[
        "simulate",
        "planar2",
        "--controller",
        "virtual-osc",
        "--plant",
        "ideal",
        "--plant-model",
        "generated",
    ]);
    assert!(out.status.success(), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("planar2 has no generated plant"), "{err}");
}

#[test]
fn an_unknown_plant_model_is_refused() {
    let out = vjoint(&["simulate", "wrist", "--plant-model", "fast"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("possible values: reference, generated, both"),
        "{err}"
    );
}

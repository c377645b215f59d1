//! The paper's claims, in simulation (generated kernels in the controller, the faer reference as
//! the plant). Each claim is measured on the same closed loop the demo runs and can fail.

use vjoint::experiments::controllers::run_named;
use vjoint::experiments::report::{Summary, summarize, table};
use vjoint::experiments::run::{Outcome, PlantOptions, Run};
use vjoint::experiments::scenarios::{Scenario, scenario};
use vjoint_generated::puma560::{Puma560, VELOCITY_LIMIT};

fn model() -> vjoint_model::Model {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/generated/robots/puma560.toml");
    vjoint_model::load(p).unwrap().model
}

fn run(s: &Scenario, controller: &str, plant: PlantOptions) -> (Run, Summary) {
    let r = run_named(&Puma560, &model(), controller, s, plant).unwrap();
    let sum = summarize(&r);
    (r, sum)
}

fn max_error_mm(s: &Summary) -> f64 {
    s.max_error_mm.iter().fold(0.0, |a, &b| f64::max(a, b))
}

/// q5 (index 4) changes sign during the run: the wrist really passes through the singularity.
fn passes_q5_zero(r: &Run) -> bool {
    let first = r.records.first().unwrap().q[4];
    r.records.iter().any(|x| x.q[4].signum() != first.signum())
}

#[test]
fn wrist_virtual_joints_pass_q5_zero_smoothly_and_plain_osc_does_not() {
    let s = scenario("wrist").unwrap();
    for plant in [PlantOptions::IDEAL, PlantOptions::realistic()] {
        let (r, v) = run(&s, "virtual-osc", plant);
        assert!(v.completed, "{}", v.status);
        assert!(passes_q5_zero(&r), "q5 must pass through 0");
        assert!(
            r.records.iter().any(|x| x.det.abs() < 1e-4),
            "det J_real reaches 0"
        );
        assert!(max_error_mm(&v) < 0.5, "max error {} mm", max_error_mm(&v));
        for j in [3, 5] {
            assert!(
                v.peak_rate[j] < VELOCITY_LIMIT[j],
                "q{} peaks at {} rad/s (limit {})",
                j + 1,
                v.peak_rate[j],
                VELOCITY_LIMIT[j]
            );
        }
        // No jump: the largest joint acceleration stays that of a smooth motion.
        assert!(v.peak_acceleration < 20.0, "{}", v.peak_acceleration);

        let (_, p) = run(&s, "plain-osc", plant);
        let over = [3, 5].iter().any(|&j| p.peak_rate[j] > VELOCITY_LIMIT[j]);
        assert!(
            over || !p.completed,
            "plain OSC should exceed the wrist's rate limits or diverge: {:?}",
            p.peak_rate
        );
        assert!(p.peak_acceleration > 5.0 * v.peak_acceleration);
    }
}

#[test]
fn wrist_resolved_rate_passes_q5_zero_within_limits() {
    let s = scenario("wrist").unwrap();
    for plant in [PlantOptions::IDEAL, PlantOptions::realistic()] {
        let (r, v) = run(&s, "virtual-rrc", plant);
        assert!(v.completed && passes_q5_zero(&r));
        assert!(max_error_mm(&v) < 0.5, "max error {} mm", max_error_mm(&v));
        for j in [3, 5] {
            assert!(v.peak_rate[j] < VELOCITY_LIMIT[j], "{:?}", v.peak_rate);
        }
        // 35 rad/s^2 since the virtual joints weigh 20 times their inertia in the weighting
        // (1.2 before; plain OSC: 119).
        assert!(v.peak_acceleration < 40.0, "{}", v.peak_acceleration);
    }
}

#[test]
fn combined_virtual_joints_pass_straight_up_with_bounded_rates() {
    let s = scenario("combined").unwrap();
    for controller in ["virtual-osc", "virtual-rrc"] {
        for plant in [PlantOptions::IDEAL, PlantOptions::realistic()] {
            let (r, v) = run(&s, controller, plant);
            assert!(v.completed, "{controller}: {}", v.status);
            assert!(
                v.min_sigma < 1e-3,
                "{controller}: the run reaches the singularity (sigma_min {})",
                v.min_sigma
            );
            for (j, (&peak, &limit)) in v.peak_rate.iter().zip(&VELOCITY_LIMIT).enumerate() {
                assert!(peak < limit, "{controller}: q{} at {peak} rad/s", j + 1);
            }
            // virtual-rrc 23 rad/s^2 with the virtual weight of 20 (7 before; plain OSC 119).
            assert!(
                v.peak_acceleration < 40.0,
                "{controller}: {}",
                v.peak_acceleration
            );
            // Back out of the singularity, the real arm tracks again.
            let last = r.records.last().unwrap();
            let e: f64 = (0..3)
                .map(|i| (last.desired[i] - last.actual[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(e < 5e-3, "{controller}: final error {e} m");
        }
    }
    // Inside the singular region the torque controller tracks the directions the real arm
    // can still do: their error stays within 0.02 (mm or mrad; with its position virtual
    // joints weighted the lost directions' share is as small, 0.010 against 0.014).
    let (_, v) = run(&s, "virtual-osc", PlantOptions::IDEAL);
    assert!(
        v.other_directions_error < 2e-5 && v.lost_direction_error < 2e-5,
        "lost {} vs others {}",
        v.lost_direction_error,
        v.other_directions_error
    );
    let (_, w) = run(
        &scenario("wrist").unwrap(),
        "virtual-osc",
        PlantOptions::IDEAL,
    );
    assert!(w.lost_direction_error >= w.other_directions_error);
}

#[test]
fn singular_paths_track_within_twenty_times_the_yardstick() {
    let (_, yard) = run(
        &scenario("yardstick").unwrap(),
        "virtual-osc",
        PlantOptions::IDEAL,
    );
    // The yardstick's own error is 0.3 micrometres with virtual-osc's 80 rad/s bandwidth:
    // floored at 1 micrometre, below which a ratio measures the integrator, not the path.
    let floor = max_error_mm(&yard).max(1e-3);
    for name in ["wrist", "combined"] {
        let (_, v) = run(&scenario(name).unwrap(), "virtual-osc", PlantOptions::IDEAL);
        let ratio = max_error_mm(&v) / floor;
        assert!(
            ratio < 20.0,
            "{name}: {} mm vs yardstick {} mm",
            max_error_mm(&v),
            max_error_mm(&yard)
        );
    }
}

#[test]
fn a_diverged_run_is_reported_not_a_crash() {
    let s = scenario("wrist").unwrap();
    let (mut r, _) = run(&s, "plain-osc", PlantOptions::IDEAL);
    r.records.truncate(10);
    r.outcome = Outcome::Diverged {
        t: 0.009,
        reason: "the state became non-finite".into(),
    };
    let sum = summarize(&r);
    assert!(!sum.completed);
    let t = table(&[sum]);
    assert!(t.contains("diverged at t = 0.009 s"), "{t}");
}

#[test]
fn simulate_writes_csv_and_plots() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("simulate");
    let _ = std::fs::remove_dir_all(&dir);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args([
            "simulate",
            "planar2",
            "--controller",
            "virtual-osc",
            "--plant",
            "ideal",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json[0]["controller"], "virtual-osc");
    assert_eq!(json[0]["completed"], true);
    for f in [
        "planar2-virtual-osc.csv",
        "planar2-virtual-osc.svg",
        "planar2-virtual-osc.png",
        "planar2-comparison.svg",
        "planar2-comparison.png",
    ] {
        let p = dir.join(f);
        assert!(p.metadata().map(|m| m.len() > 1000).unwrap_or(false), "{f}");
    }
    let png = std::fs::read(dir.join("planar2-comparison.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let csv = std::fs::read_to_string(dir.join("planar2-virtual-osc.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,desired_x"));
    assert!(header.contains("det_j_real") && header.contains("virtual_q2"));
    assert_eq!(csv.lines().count(), 1 + 4500, "4.5 s at 1 kHz");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(["simulate", "elbow"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown scenario"));
}

//! The modern arms' scenarios (`experiments/scenarios/ur5e_wrist.toml`, `experiments/scenarios/panda_elbow.toml`), as
//! measured: generated kernels in the controller, the faer reference as the plant, every
//! claim on both plants (perfect, and noise + 1 ms delay + friction).

use vjoint::experiments::controllers::{ControllerSpec, run_specs};
use vjoint::experiments::report::{Summary, summarize};
use vjoint::experiments::robots::Kernels;
use vjoint::experiments::run::Run;
use vjoint::experiments::scenarios::{Scenario, shipped};

fn runs(s: &Scenario, controller: &str) -> Vec<(Run, Summary)> {
    let spec = s
        .controllers
        .iter()
        .find(|c| c.name == controller)
        .cloned()
        .unwrap_or_else(|| ControllerSpec::named(controller));
    let plants = [
        vjoint::experiments::run::PlantOptions::IDEAL,
        s.plant.realistic,
    ];
    let (runs, _) = run_specs(s, &[spec], &plants).unwrap();
    runs.into_iter()
        .map(|r| {
            let sum = summarize(&r);
            (r, sum)
        })
        .collect()
}

fn max_error_mm(s: &Summary) -> f64 {
    s.max_error_mm.iter().fold(0.0, |a, &b| f64::max(a, b))
}

fn plant(s: &Summary) -> &'static str {
    if s.realistic { "noisy" } else { "ideal" }
}

/// UR5e wrist pass: the virtual-joint torque controller passes q5 = 0 under 0.5 mm with every
/// joint rate within the spec's limits; plain operational-space control exceeds them (or
/// faults or diverges).
#[test]
fn ur5e_wrist_virtual_joints_pass_within_the_limits_and_plain_osc_does_not() {
    let s = shipped("ur5e_wrist").unwrap();
    assert_eq!(s.kernels, Kernels::Generated("ur5e"));
    let limit = vjoint_generated::ur5e_plain::VELOCITY_LIMIT;
    for (r, v) in runs(&s, "virtual-osc") {
        assert!(v.completed, "{}", v.status);
        let q5: Vec<f64> = r.records.iter().map(|x| x.q[4]).collect();
        assert!(
            q5.iter().any(|x| x.signum() != q5[0].signum()),
            "{}: q5 must pass through 0",
            plant(&v)
        );
        assert!(v.min_sigma < 2e-3, "{}: reaches the singularity", plant(&v));
        assert!(
            max_error_mm(&v) < 0.5,
            "{}: max error {} mm",
            plant(&v),
            max_error_mm(&v)
        );
        for (j, (&peak, &lim)) in v.peak_rate.iter().zip(&limit).enumerate() {
            assert!(peak < lim, "{}: q{} at {peak} rad/s", plant(&v), j + 1);
        }
        assert_eq!(v.faults, 0);
    }
    for (_, p) in runs(&s, "plain-osc") {
        let over = p
            .peak_rate
            .iter()
            .zip(&limit)
            .any(|(&peak, &lim)| peak > lim);
        assert!(
            over || !p.completed || p.faults > 0,
            "{}: plain OSC should exceed the rate limits: {:?}",
            plant(&p),
            p.peak_rate
        );
    }
}

/// Panda out to the stretched elbow and back (the path's turning point is the one pose only
/// the stretched elbow reaches). Measured: resolved-rate control with virtual joints tracks
/// within 1 mm, smoothly, within the rate limits and on its elbow branch; plain OSC on the
/// perfect plant gets there by flipping the elbow through the stretched configuration past
/// q4's upper limit, with a joint acceleration spike; the virtual-joint torque controller
/// stays on its branch (within 10 mm: the layout's two prismatic virtual joints do not carry
/// the torque controller through this boundary as they carry the resolved-rate one).
#[test]
fn panda_stretched_elbow_as_measured() {
    let s = shipped("panda_elbow").unwrap();
    assert_eq!(s.kernels, Kernels::Generated("panda"));
    let limit = vjoint_generated::panda_plain::VELOCITY_LIMIT;
    let q4_upper = vjoint_generated::panda_plain::POSITION_UPPER[3];
    let q4_max = |r: &Run| r.records.iter().map(|x| x.q[3]).fold(f64::MIN, f64::max);
    let mut rrc_acc = 0.0f64;
    for (r, v) in runs(&s, "virtual-rrc") {
        assert!(v.completed, "{}", v.status);
        assert!(v.min_sigma < 0.01, "{}: reaches the boundary", plant(&v));
        assert!(
            max_error_mm(&v) < 1.0,
            "{}: {} mm",
            plant(&v),
            max_error_mm(&v)
        );
        for (j, (&peak, &lim)) in v.peak_rate.iter().zip(&limit).enumerate() {
            assert!(peak < lim, "{}: q{} at {peak} rad/s", plant(&v), j + 1);
        }
        // 26 rad/s^2 with the virtual weight of 20 (15 before; plain OSC 3297).
        assert!(v.peak_acceleration < 40.0, "{}", v.peak_acceleration);
        assert!(
            q4_max(&r) < q4_upper,
            "{}: q4 up to {}",
            plant(&v),
            q4_max(&r)
        );
        rrc_acc = rrc_acc.max(v.peak_acceleration);
    }
    let plain = runs(&s, "plain-osc");
    let (r, p) = &plain[0];
    assert!(!p.realistic);
    assert!(
        q4_max(r) > q4_upper,
        "plain OSC stays on its branch: q4 up to {}",
        q4_max(r)
    );
    assert!(
        p.peak_acceleration > 20.0 * rrc_acc,
        "{} vs {rrc_acc}",
        p.peak_acceleration
    );
    for (r, v) in runs(&s, "virtual-osc") {
        assert!(v.completed, "{}", v.status);
        assert!(
            q4_max(&r) < q4_upper,
            "{}: q4 up to {}",
            plant(&v),
            q4_max(&r)
        );
        assert!(
            max_error_mm(&v) < 10.0,
            "{}: {} mm",
            plant(&v),
            max_error_mm(&v)
        );
    }
}

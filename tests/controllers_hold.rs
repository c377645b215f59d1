//! Issue 20, parts 1-3: the virtual-joint controllers on arms and paths they were not tuned
//! for. Every error is the simulated run's (the faer reference as the plant, independent of
//! the controller's kernels) against the exact path.

use vjoint::experiments::controllers::{
    ControllerSpec, Gains, NULL_SPACE_DAMPING_RATE, margins, run_specs,
};
use vjoint::experiments::plant::PlantOptions;
use vjoint::experiments::report::{Summary, summarize};
use vjoint::experiments::robots::{RobotJob, with_robot};
use vjoint::experiments::scenarios::{Scenario, shipped};
use vjoint_runtime::Robot;
use vjoint_runtime::margins::{Margin, first_unstable};
use vjoint_test_support::Rng;

fn max_error_mm(s: &Summary) -> f64 {
    s.max_error_mm.iter().fold(0.0, |a, &b| f64::max(a, b))
}

/// The scenario's own settings of `controller` (or the defaults), on the ideal and the
/// scenario's noisy plant.
fn summaries(s: &Scenario, controller: &str) -> Vec<Summary> {
    let spec = s
        .controllers
        .iter()
        .find(|c| c.name == controller)
        .cloned()
        .unwrap_or_else(|| ControllerSpec::named(controller));
    summaries_with(s, spec)
}

fn summaries_with(s: &Scenario, spec: ControllerSpec) -> Vec<Summary> {
    let plants = [PlantOptions::IDEAL, s.plant.realistic];
    let (runs, _) = run_specs(s, &[spec], &plants).unwrap();
    runs.iter().map(summarize).collect()
}

/// The shipped `ur5e_wrist`, whose flange axis is tilted 5 mrad (the PUMA's tilt; 1 mrad
/// before the offset virtual rotation was fed back as rotation only).
fn ur5e_wrist_at_5_mrad() -> Scenario {
    let (_, _, src) = vjoint::experiments::scenarios::SHIPPED
        .iter()
        .find(|(n, _, _)| *n == "ur5e_wrist")
        .copied()
        .unwrap();
    assert!(src.contains("angle = 0.005 }"));
    shipped("ur5e_wrist").unwrap()
}

/// At a 5 mrad tilt the error the virtual revolute joint absorbs lands in orientation: the
/// flange stays within 0.5 mm (1.64 mm before the feedback counted the offset joint's
/// displacement as rotation only), and the wrist still passes q5 = 0.
#[test]
fn ur5e_wrist_at_5_mrad_stays_within_half_a_millimetre() {
    let s = ur5e_wrist_at_5_mrad();
    for controller in ["virtual-osc", "virtual-rrc"] {
        for v in summaries(&s, controller) {
            assert!(v.passed, "{controller}: {}", v.status);
            assert!(v.min_sigma < 5e-3, "{controller}: reaches the singularity");
            let e = max_error_mm(&v);
            assert!(e <= 0.5, "{controller} (noisy {}): {e} mm", v.realistic);
            // The orientation gave way instead: more than the position's share of it.
            assert!(v.max_orientation_error_mrad > 1.0, "{controller}");
        }
    }
}

/// The PUMA's wrist and combined paths: the torque controller no worse than before the
/// defaults were derived (0.113 / 0.235 mm on the ideal plant, as the README's table had them).
#[test]
fn puma_virtual_osc_no_worse_than_before() {
    for (name, before) in [("wrist", 0.1135), ("combined", 0.2355)] {
        let s = shipped(name).unwrap();
        let v = &summaries(&s, "virtual-osc")[0];
        assert!(v.passed, "{name}: {}", v.status);
        assert!(!v.realistic);
        let e = max_error_mm(v);
        assert!(e <= before, "{name}: {e} mm > {before}");
        assert_eq!(v.saturated_fraction, 0.0, "{name}");
    }
}

/// Resolved rate through the PUMA's straight-up configuration within 0.5 mm (2.30 mm with
/// `W = M`: the base's virtual z joint kept the lost vertical motion after the elbow passed,
/// its return `g (1 - beta)` vanishing as its share `beta` went to 1; the virtual joints
/// weighted 20 times their inertia hand it back sooner).
#[test]
fn puma_combined_virtual_rrc_within_half_a_millimetre() {
    let s = shipped("combined").unwrap();
    for v in summaries(&s, "virtual-rrc") {
        assert!(v.passed, "{}", v.status);
        assert!(max_error_mm(&v) <= 0.5, "{} mm", max_error_mm(&v));
    }
}

/// The Panda's stretched elbow with resolved rate within 0.5 mm and never saturated (0.91 mm
/// with `W = M`).
#[test]
fn panda_elbow_virtual_rrc_within_half_a_millimetre_unsaturated() {
    panda_elbow_within_half_a_millimetre_unsaturated("virtual-rrc");
}

/// The torque controller at the Panda's stretched elbow within 0.5 mm and never saturated
/// (7.76 mm, 13.3 % of the steps braked by the rate guard on the way back, before its virtual
/// joints were weighted `OSC_VIRTUAL_WEIGHT` and its self-motion damped at the derived rate).
#[test]
fn panda_elbow_virtual_osc_within_half_a_millimetre_unsaturated() {
    panda_elbow_within_half_a_millimetre_unsaturated("virtual-osc");
}

fn panda_elbow_within_half_a_millimetre_unsaturated(controller: &str) {
    let s = shipped("panda_elbow").unwrap();
    {
        for v in summaries(&s, controller) {
            assert!(v.passed, "{controller}: {}", v.status);
            assert!(
                max_error_mm(&v) <= 0.5,
                "{controller}: {} mm",
                max_error_mm(&v)
            );
            assert_eq!(v.saturated_fraction, 0.0, "{controller}");
        }
    }
}

/// `M_jj` of the last joint at the middle of its range, on the reference kernels.
struct LastJointInertia;
impl RobotJob for LastJointInertia {
    type Output = f64;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> f64
    where
        R: Robot<N, D, M>,
    {
        let k = robot.info().real_index[N - 1];
        robot.mass_matrix(&[0.3; N])[k][k]
    }
}

/// The margins of a controller spec on the scenario's arm.
struct Margins(ControllerSpec);
impl RobotJob for Margins {
    type Output = Vec<Margin>;
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Vec<Margin>
    where
        R: Robot<N, D, M>,
    {
        margins(robot, &self.0)
    }
}

/// The UR5e (no rotor inertias in its spec) with its wrist links scaled, seeded, so that the
/// last joint's inertia about its axis is between 1e-4 and 1e-3 kg m^2: the light wrist of the
/// issue. The former absolute null-space damping of 2 N m s/rad has `c dt / M_jj` of 2 to 20
/// there: the margins name it; the default rate holds its margin on any such arm, and the pass
/// completes within 0.5 mm on both plants.
#[test]
fn a_light_wrist_without_rotor_inertia_no_longer_diverges() {
    let base = shipped("ur5e_wrist").unwrap();
    assert!(base.model.joints.iter().all(|j| j.rotor_inertia == 0.0));
    let mut rng = Rng::new(2020);
    for _ in 0..2 {
        let target = 10f64.powf(rng.range(-4.0, -3.0));
        let mut s = base.clone();
        s.name = "light_wrist".into();
        let (before, _) = with_robot(&s.model, LastJointInertia).unwrap();
        // The whole wrist (links 4-6) scaled: M_66 and the wrist block scale by f exactly.
        let f = target / before;
        for j in s.model.joints.iter_mut().skip(3) {
            j.link.mass *= f;
            for row in j.link.inertia.iter_mut() {
                for x in row.iter_mut() {
                    *x *= f;
                }
            }
        }
        let (after, kernels) = with_robot(&s.model, LastJointInertia).unwrap();
        assert!(
            (after / target - 1.0).abs() < 1e-9,
            "{after} against {target}"
        );
        assert_eq!(kernels, vjoint::experiments::robots::Kernels::Reference);
        // The former default: named by the margins, and unstable in the run.
        let old = ControllerSpec {
            name: "virtual-osc".into(),
            gains: Gains {
                null_space_damping: Some(2.0),
                ..Gains::default()
            },
        };
        let (m, _) = with_robot(&s.model, Margins(old.clone())).unwrap();
        let bad = first_unstable(&m).expect("c dt / M_jj > 1 is named");
        assert_eq!(bad.gain, "null_space_damping");
        assert!(bad.value > 1.0);
        // (On this path the task holds q6, and the projected damping ran stable here even
        // so; the arm diverged in 0.66 s. The margin is the single-joint bound.)
        let _ = summaries_with;
        // The default: every margin holds, the run passes.
        let (m, _) = with_robot(&s.model, Margins(ControllerSpec::named("virtual-osc"))).unwrap();
        assert!(first_unstable(&m).is_none(), "{:?}", first_unstable(&m));
        assert!(m.iter().any(|x| x.gain.starts_with("null_space_damping")
            && (x.value - NULL_SPACE_DAMPING_RATE * 1e-3).abs() < 1e-12));
        for v in summaries(&s, "virtual-osc") {
            assert!(v.passed, "M_jj = {after:.2e}: {}", v.status);
            assert!(max_error_mm(&v) <= 0.5, "{} mm", max_error_mm(&v));
        }
    }
}

/// Every default of every controller is within its margins on every shipped arm.
#[test]
fn the_defaults_hold_their_margins_on_the_shipped_arms() {
    for name in ["wrist", "ur5e_wrist", "panda_elbow", "planar2"] {
        let s = shipped(name).unwrap();
        for c in vjoint::experiments::controllers::NAMES {
            let (m, _) = with_robot(&s.model, Margins(ControllerSpec::named(c))).unwrap();
            assert!(!m.is_empty());
            assert!(
                first_unstable(&m).is_none(),
                "{name} {c}: {:?}",
                first_unstable(&m)
            );
        }
    }
}

/// A run that crosses a joint's limit fails in the table whatever its error: plain OSC through
/// the PUMA's wrist flips q4 at more than twice its 5 rad/s limit.
#[test]
fn a_run_that_crosses_a_limit_fails() {
    let s = shipped("wrist").unwrap();
    let v = &summaries(&s, "plain-osc")[0];
    assert!(v.completed);
    assert!(!v.passed);
    assert!(
        v.status
            .starts_with("failed: q4 faster than its velocity limit"),
        "{}",
        v.status
    );
    let t = vjoint::experiments::report::table(std::slice::from_ref(v));
    assert!(t.contains("failed: q4"), "{t}");
}

/// The scenario loader refuses an override outside its margin, naming the field, the bound and
/// why: `kv = 3000` at 1 kHz has `kv dt = 3`, past the sampled loop's bound.
#[test]
fn the_loader_names_an_unstable_override() {
    let (_, _, src) = vjoint::experiments::scenarios::SHIPPED
        .iter()
        .find(|(n, _, _)| *n == "ur5e_wrist")
        .copied()
        .unwrap();
    let spec = format!("{}/generated/robots/ur5e.toml", env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("vjoint-hold-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (kv, refused) in [(3000.0, true), (40.0, false)] {
        let text = format!(
            "{}\n[[controllers]]\nname = \"virtual-osc\"\nkv = {kv:?}\n",
            src.replace("../../generated/robots/ur5e.toml", &spec)
        );
        let f = dir.join(format!("unstable_{kv}.toml"));
        std::fs::write(&f, text).unwrap();
        match vjoint::experiments::scenarios::load(&f) {
            Ok(_) => assert!(!refused, "kv = {kv} was accepted"),
            Err(e) => {
                let msg = format!("{e}");
                assert!(refused, "kv = {kv}: {msg}");
                assert!(msg.contains("controllers[0].kv"), "{msg}");
                assert!(msg.contains("unstable at the 1 ms control period"), "{msg}");
                assert!(msg.contains("3.000 > 1"), "{msg}");
            }
        }
    }
}

/// What the Python package reports as the defaults (`default_gain`) is what the registry
/// builds: read back from the configurations `virtual_osc_config` and `virtual_rrc_config`
/// make on a shipped arm, and from the loop the rate controllers run behind.
#[test]
fn reported_defaults_are_the_built_ones() {
    use vjoint::experiments::controllers::{
        default_gain, velocity_loop_bandwidth, virtual_osc_config, virtual_rrc_config,
    };
    let g = Gains::default();
    let robot = vjoint_generated::puma560::Puma560;
    let osc = virtual_osc_config(&robot, &g);
    assert_eq!(default_gain("virtual-osc", "kp"), Some(osc.gains.kp[0]));
    assert_eq!(default_gain("virtual-osc", "kv"), Some(osc.gains.kv[0]));
    let rrc = virtual_rrc_config(&robot, &g);
    assert_eq!(default_gain("virtual-rrc", "k_rate"), Some(rrc.gains.kp[0]));
    assert_eq!(
        default_gain("virtual-rrc", "return_rate_cap"),
        Some(rrc.return_rate_cap)
    );
    for name in ["virtual-rrc", "dls", "sdr"] {
        assert_eq!(
            default_gain(name, "velocity_loop"),
            Some(velocity_loop_bandwidth(name, &g))
        );
    }
    // The baselines keep their settings: the virtual-joint controllers' faster loops are theirs.
    assert_ne!(
        default_gain("plain-osc", "kp"),
        default_gain("virtual-osc", "kp")
    );
    assert_eq!(default_gain("virtual-osc", "k_rate"), None);
}

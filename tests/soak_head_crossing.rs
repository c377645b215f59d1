//! Focused replay of the soak's finding (`tests/hardening_soak.rs`): on the path SplitMix64
//! draws from seed `0x0fed_cba9_8765_4321`, the resolved-rate virtual-joint controller behind
//! its joint velocity loop (`virtual-rrc + loop`) lost the arm in segments 440-442 (a wrist
//! crossing, then an elbow segment next to the head singularity): q1 ended 3.07 rad (about pi,
//! the other shoulder branch) from the plan, q4 at 9.7 rad, 0.87 m of position error, and the
//! virtual state past 1 at step 464 210 of its run. (The note in the soak had named
//! virtual-osc; the run shows the second half of the soak, virtual-rrc.)
//!
//! Cause: the velocity loop's reference `q_ref` integrated the command without bound. Through
//! the crossing q1 is asked for up to 7 rad/s while q1 and q2 sit at their effort limits; the
//! reference ran ahead of the arm, `kp (q_ref - q)` kept the torques saturated after the
//! command had turned, and the overshoot carried the arm over the head singularity onto the
//! other branch. Fix: `JointVelocityLoop::max_lead` (anti-windup, default 0.02 rad).
//!
//! The replay starts from the arm's state at the start of segment 440 (printed by the soak;
//! the controller's workspace starts fresh: its virtual state was 0.003 there). Both sides are
//! asserted: with the bound the arm stays on the plan's branch, and with the bound removed the
//! same replay loses the arm, so the test would notice if the replay stopped reproducing it.

// Joint loops index several arrays at once.
#![allow(clippy::needless_range_loop)]

use vjoint_generated::puma560::Puma560;
use vjoint_generated::puma560_plain::Puma560Plain;
use vjoint_runtime::{
    ArmState, Controller, JointVelocityLoop, VelocityToTorque, VirtualRrc, VirtualRrcConfig,
};
use vjoint_sim::{RobotPlant, Simulator, position_error};

mod soak_path;
use soak_path::Segment;

/// The arm at the start of segment 440 (t = 461.810 s of that soak run).
const Q_START: [f64; 6] = [
    0.2930071628528054,
    -1.6781474997601888,
    1.7330823941858753,
    7.179051505583739,
    -0.91619162525178,
    -8.111713507280548,
];
const QD_START: [f64; 6] = [
    0.12242902492311951,
    -0.03980470244041991,
    0.12362513703800757,
    -0.1736827570497492,
    -0.05036494695085901,
    0.07490970184984146,
];
/// The plan's joint ends of segments 440, 441 and 442 (the start of 440 first).
const ENDS: [[f64; 6]; 4] = [
    [
        0.7849104707222949,
        -1.4248604867674857,
        1.4010210851129643,
        0.44693362674626325,
        -0.8617438776980617,
        -1.8962785301470508,
    ],
    [
        1.0357991712089207,
        -1.2648307200578968,
        1.7900165842361324,
        0.562450985757325,
        0.09923046539809192,
        -2.0,
    ],
    [
        1.1665873259997388,
        -1.0942816218084268,
        1.5920625533079589,
        0.6863422857465027,
        0.8858289084514439,
        -1.996692810087121,
    ],
    [
        1.0272498060096975,
        -1.817946632999942,
        1.7748496516259402,
        1.0589756658011047,
        0.8467215284440961,
        -1.5220776740792652,
    ],
];

struct Replay {
    /// Max position error over the three segments (m).
    max_error: f64,
    /// Max |q_ref - q| of the velocity loop (rad).
    max_lead: f64,
    /// |q1 - planned q1| at the end.
    q1_off: f64,
    /// Max |q_v|.
    max_virtual: f64,
}

fn replay(max_lead: f64) -> Replay {
    let robot = Puma560;
    let mut inner = JointVelocityLoop::new(&robot, 40.0, 1e-3);
    inner.max_lead = [max_lead; 6];
    let c = VelocityToTorque {
        outer: VirtualRrc {
            config: VirtualRrcConfig::new(&robot, 20.0, 1e-3),
        },
        inner,
    };
    let mut ws = c.workspace();
    let mut sim = Simulator::new(RobotPlant::<_, 6, 6>(Puma560Plain), Q_START);
    sim.qd = QD_START;
    let mut t0 = 0.0;
    let mut r = Replay {
        max_error: 0.0,
        max_lead: 0.0,
        q1_off: 0.0,
        max_virtual: 0.0,
    };
    for w in ENDS.windows(2) {
        let seg = Segment::new(w[0], w[1], t0);
        while sim.t < seg.end() {
            let target = seg.target(sim.t);
            let state: ArmState<6> = sim.measure();
            let out = c.step(&robot, &mut ws, &state, &target);
            assert!(out.fault.is_none(), "t = {}: {:?}", sim.t, out.fault);
            sim.step(&out.command).expect("plant step");
            r.max_error = r.max_error.max(position_error(&sim.pose(), &target));
            r.max_virtual = r.max_virtual.max(ws.outer.virtual_state.max_abs_q());
            for i in 0..6 {
                r.max_lead = r.max_lead.max((ws.q_ref[i] - state.q[i]).abs());
            }
        }
        t0 = seg.end();
    }
    r.q1_off = (sim.q[0] - ENDS[3][0]).abs();
    r
}

#[test]
fn the_soak_head_crossing_keeps_the_arm_with_the_bounded_reference() {
    let fixed = replay(vjoint_runtime::DEFAULT_MAX_LEAD);
    let unbounded = replay(f64::INFINITY);
    for (name, r) in [("bounded", &fixed), ("unbounded", &unbounded)] {
        println!(
            "{name}: max error {:.4} m, max lead {:.4} rad, q1 off at the end {:.3} rad, max |q_v| {:.3}",
            r.max_error, r.max_lead, r.q1_off, r.max_virtual
        );
    }
    // The finding reproduces: without the bound the reference winds up and the arm is lost.
    assert!(
        unbounded.max_lead > 0.2 && unbounded.max_error > 0.3,
        "the replay no longer reproduces the loss: {:.3} m, lead {:.3} rad",
        unbounded.max_error,
        unbounded.max_lead
    );
    // With it the arm stays on the plan's branch within the soak's tolerances.
    assert!(fixed.max_lead <= vjoint_runtime::DEFAULT_MAX_LEAD + 1e-12);
    assert!(fixed.max_error < 0.1, "max error {} m", fixed.max_error);
    assert!(fixed.q1_off < 0.05, "q1 off by {} rad", fixed.q1_off);
    assert!(fixed.max_virtual < 0.5, "max |q_v| {}", fixed.max_virtual);
}

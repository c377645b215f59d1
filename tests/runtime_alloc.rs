//! A counting global allocator proves that `step` allocates nothing, for each controller,
//! with the generated PUMA kernels: at a generic configuration, at the singularities, and on
//! a faulting (NaN) input.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use vjoint_generated::puma560::Puma560;
use vjoint_generated::puma560_plain::Puma560Plain;
use vjoint_runtime::{
    ArmState, Controller, Damping, Dls, DlsConfig, GravityCompensation, JointVelocityLoop,
    PlainOsc, PlainOscConfig, Robot, SdrConfig, SingularDirectionRemoval, TaskTarget,
    VelocityToTorque, VirtualOsc, VirtualOscConfig, VirtualRrc, VirtualRrcConfig, Weighting,
};
use vjoint_test_support::{
    pose::displace,
    puma::{Q_GENERIC, singular_configurations},
};

/// A target at `pose` displaced by `dp` (m) and turned by the rotation vector `dr` (rad), moving
/// with twist `v`.
fn displaced(pose: &[[f64; 4]; 4], dp: [f64; 3], dr: [f64; 3], v: [f64; 6]) -> TaskTarget {
    let (position, rotation) = displace(pose, dp, dr);
    TaskTarget {
        position,
        rotation,
        velocity: v,
        ..TaskTarget::hold(pose)
    }
}

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialised thread-local
// without destructor, so touching it never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// Allocations made by 100 steps over a set of prepared states (prepared before counting).
fn count<const N: usize, const D: usize, const M: usize, R, C>(
    robot: &R,
    c: &C,
    cases: &[(ArmState<N>, vjoint_runtime::TaskTarget)],
) -> (usize, usize)
where
    R: Robot<N, D, M>,
    C: Controller<N, D, M>,
{
    let mut ws = c.workspace();
    let mut faults = 0;
    let before = allocations();
    for k in 0..100 {
        let (state, target) = &cases[k % cases.len()];
        let out = c.step(robot, &mut ws, state, target);
        faults += out.fault.is_some() as usize;
        std::hint::black_box(out);
    }
    (allocations() - before, faults)
}

#[test]
fn step_allocates_nothing() {
    let robot = Puma560;
    let mut cases = Vec::new();
    let mut configs = vec![Q_GENERIC];
    configs.extend(singular_configurations().iter().map(|s| s.q));
    for q in &configs {
        let mut s = ArmState::at_rest(*q);
        s.qd = [0.1; 6];
        let t = displaced(&robot.pose(q), [0.01; 3], [0.02; 3], [0.05; 6]);
        cases.push((s, t));
    }
    let mut bad = cases[0];
    bad.0.q[2] = f64::NAN;
    cases.push(bad);
    let mut bad_target = cases[0];
    bad_target.1.velocity[4] = f64::INFINITY;
    cases.push(bad_target);

    let vosc = VirtualOsc {
        config: VirtualOscConfig::new(&robot, 400.0, 40.0, 1e-3),
    };
    let vrrc = VirtualRrc {
        config: VirtualRrcConfig::new(&robot, 20.0, 1e-3),
    };
    let mut diag = vrrc.config;
    diag.weighting = Weighting::Diagonal([50.0, 50.0, 50.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    let vrrc_diag = VirtualRrc { config: diag };
    let posc = PlainOsc {
        config: PlainOscConfig::new(&robot, 400.0, 40.0),
    };
    let dls = Dls {
        config: DlsConfig::new(&robot, 20.0, Damping::Fixed(0.05)),
    };
    let adls = Dls {
        config: DlsConfig::new(
            &robot,
            20.0,
            Damping::Adaptive {
                lambda_max: 0.1,
                epsilon: 0.05,
            },
        ),
    };
    let sdr = SingularDirectionRemoval {
        config: SdrConfig::new(&robot, 20.0, 0.02),
    };
    let gc = GravityCompensation::new(&robot);
    let inner = JointVelocityLoop::new(&robot, 30.0, 1e-3);
    let vrrc_torque = VelocityToTorque { outer: vrrc, inner };

    let results = [
        ("virtual OSC", count(&robot, &vosc, &cases)),
        ("virtual RRC (M)", count(&robot, &vrrc, &cases)),
        ("virtual RRC (diag W)", count(&robot, &vrrc_diag, &cases)),
        ("plain OSC", count(&robot, &posc, &cases)),
        ("DLS fixed", count(&robot, &dls, &cases)),
        ("DLS adaptive", count(&robot, &adls, &cases)),
        ("SDR", count(&robot, &sdr, &cases)),
        ("gravity compensation", count(&robot, &gc, &cases)),
        (
            "virtual RRC + velocity loop",
            count(&robot, &vrrc_torque, &cases),
        ),
    ];
    // The plain kernels too (D = N).
    let plain = Puma560Plain;
    let posc_plain = PlainOsc {
        config: PlainOscConfig::new(&plain, 400.0, 40.0),
    };
    let plain_result = count(&plain, &posc_plain, &cases);

    // The counter sees this test's own allocations (sanity: it counts at all).
    let before = allocations();
    std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before, "the counting allocator counts");

    for (name, (n, faults)) in results
        .iter()
        .chain([("plain OSC on Puma560Plain", plain_result)].iter())
    {
        println!("{name:30} allocations in 100 steps: {n}, faulted steps: {faults}");
        assert_eq!(*n, 0, "{name} allocated");
        assert!(*faults > 0, "{name}: the NaN cases fault");
    }
}

//! A driver for `valgrind --tool=callgrind`: `CALLS` control steps of one controller on the
//! generated PUMA 560 (`plain`: `PlainOsc` on `puma560_plain`; `virtual`: `VirtualOsc` on
//! `puma560`), over 64 rotating random states whose targets lie near their poses, so that the
//! instructions per step are `(Ir(CALLS) - Ir(0)) / CALLS` from two runs.
//!
//! ```sh
//! cargo build --release --example step_profile
//! valgrind --tool=callgrind target/release/examples/step_profile plain 0
//! valgrind --tool=callgrind target/release/examples/step_profile plain 1000
//! ```
//!
//! With `VJOINT_BASELINE=1` in the environment the generated code runs its baseline build
//! (SSE2) instead of the AVX2 one (`vjoint_kernel::dispatch::set_baseline_only`).

use std::hint::black_box;

use vjoint_generated::{puma560, puma560_plain};
use vjoint_runtime::{
    ArmState, Controller, PlainOsc, PlainOscConfig, Robot, TaskTarget, VirtualOsc, VirtualOscConfig,
};
use vjoint_test_support::Rng;

fn states<R: Robot<6, D, 6>, const D: usize>(robot: &R) -> Vec<(ArmState<6>, TaskTarget)> {
    let mut rng = Rng::new(1);
    (0..64)
        .map(|_| {
            let q: [f64; 6] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
            let qd: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
            let near: [f64; 6] = std::array::from_fn(|k| q[k] + rng.range(-0.05, 0.05));
            let state = ArmState {
                q,
                qd,
                wrench: [0.0; 6],
            };
            (state, TaskTarget::hold(&robot.pose(&near)))
        })
        .collect()
}

fn run<C: Controller<6, D, 6>, R: Robot<6, D, 6>, const D: usize>(
    ctrl: &C,
    robot: &R,
    calls: usize,
) -> f64 {
    let inputs = states(robot);
    let mut ws = ctrl.workspace();
    let mut sum = 0.0;
    for i in 0..calls {
        let (s, t) = &inputs[i % 64];
        let out = ctrl.step(robot, &mut ws, black_box(s), black_box(t));
        sum += out.raw[0];
    }
    sum
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: step_profile plain|virtual CALLS";
    // The baseline build of the generated code, on any CPU (`vjoint_kernel::dispatch`).
    if std::env::var_os("VJOINT_BASELINE").is_some() {
        vjoint_kernel::dispatch::set_baseline_only(true);
    }
    let (Some(which), Some(calls)) = (args.get(1), args.get(2).and_then(|c| c.parse().ok())) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    const DT: f64 = 0.001;
    let sum = match which.as_str() {
        "plain" => {
            let robot = puma560_plain::Puma560Plain;
            let osc = PlainOsc {
                config: PlainOscConfig::new(&robot, 100.0, 20.0),
            };
            run(&osc, &robot, calls)
        }
        "virtual" => {
            let robot = puma560::Puma560;
            let osc = VirtualOsc {
                config: VirtualOscConfig::new(&robot, 100.0, 20.0, DT),
            };
            run(&osc, &robot, calls)
        }
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    println!("{sum}");
}

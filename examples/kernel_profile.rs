//! A driver for `valgrind --tool=callgrind`: `CALLS` calls of one generated kernel of the plain
//! PUMA 560 (`puma560_plain`) over 64 rotating random states, so that the instructions per
//! call are `(Ir(CALLS) - Ir(0)) / CALLS` from two runs. The batch kernels (`*_batch`) run over
//! all 64 states per call: divide by `64 * CALLS` for instructions per state.
//!
//! ```sh
//! cargo build --release --example kernel_profile
//! valgrind --tool=callgrind target/release/examples/kernel_profile jacobian 0
//! valgrind --tool=callgrind target/release/examples/kernel_profile jacobian 1000
//! ```
//!
//! With `VJOINT_BASELINE=1` in the environment the generated code runs its baseline build
//! (SSE2) instead of the AVX2 one (`vjoint_kernel::dispatch::set_baseline_only`).
//!
//! Kernels: `pose`, `jacobian`, `mass_matrix`, `gravity`, `bias`, `jdot_qdot`,
//! `operational_space_inertia`, `inverse_dynamics`, `mass_matrix_inverse`, `forward_dynamics`,
//! `mass_matrix_batch`, `forward_dynamics_batch`, `sincos` (six `vjoint_kernel::sincos`), `libm_sincos` (six
//! `libm::sincos`), `lanes_sincos` (six `lanes::sincos` of four states).

use std::hint::black_box;

use vjoint_generated::puma560_plain as p;
use vjoint_kernel::KernelError;
use vjoint_kernel::lanes::{self, Lanes};
use vjoint_test_support::Rng;

const STATES: usize = 64;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: kernel_profile KERNEL CALLS";
    // The baseline build of the generated code, on any CPU (`vjoint_kernel::dispatch`).
    if std::env::var_os("VJOINT_BASELINE").is_some() {
        vjoint_kernel::dispatch::set_baseline_only(true);
    }
    let (Some(which), Some(calls)) = (
        args.get(1),
        args.get(2).and_then(|c| c.parse::<usize>().ok()),
    ) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let mut rng = Rng::new(1);
    let q: Vec<[f64; 6]> = (0..STATES)
        .map(|_| std::array::from_fn(|_| rng.range(-2.5, 2.5)))
        .collect();
    let qd: Vec<[f64; 6]> = (0..STATES)
        .map(|_| std::array::from_fn(|_| rng.range(-1.0, 1.0)))
        .collect();
    let qdd: Vec<[f64; 6]> = (0..STATES)
        .map(|_| std::array::from_fn(|_| rng.range(-1.0, 1.0)))
        .collect();
    let mut sum = 0.0;
    let mut m_out = vec![[[0.0; 6]; 6]; STATES];
    let mut fd_out: Vec<Result<[f64; 6], KernelError>> = vec![Ok([0.0; 6]); STATES];
    for i in 0..calls {
        let s = i % STATES;
        let (q1, qd1, qdd1) = (black_box(&q[s]), black_box(&qd[s]), black_box(&qdd[s]));
        sum += match which.as_str() {
            "pose" => p::pose(q1)[0][3],
            "jacobian" => p::jacobian(q1)[0][0],
            "bias" => p::bias(q1, qd1)[1],
            "jdot_qdot" => p::jdot_qdot(q1, qd1)[1],
            "operational_space_inertia" => {
                p::operational_space_inertia(q1).map_or(0.0, |l| l[0][0])
            }
            "mass_matrix_inverse" => p::mass_matrix_inverse(q1).map_or(0.0, |m| m[0][0]),
            "forward_dynamics" => p::forward_dynamics(q1, qd1, qdd1).map_or(0.0, |v| v[0]),
            "mass_matrix" => p::mass_matrix(q1)[0][0],
            "gravity" => p::gravity(q1)[1],
            "inverse_dynamics" => p::inverse_dynamics(q1, qd1, qdd1)[0],
            "mass_matrix_batch" => {
                p::mass_matrix_batch(black_box(&q), &mut m_out);
                m_out[s][0][0]
            }
            "forward_dynamics_batch" => {
                p::forward_dynamics_batch(black_box(&q), &qd, &qdd, &mut fd_out);
                fd_out[s].map_or(0.0, |x| x[0])
            }
            "sincos" => q1.iter().map(|&x| vjoint_kernel::sincos(x).0).sum(),
            "libm_sincos" => q1.iter().map(|&x| libm::sincos(x).0).sum(),
            "lanes_sincos" => q1
                .iter()
                .map(|&x| lanes::sincos(Lanes([x, x + 0.1, x + 0.2, x + 0.3])).0.0[3])
                .sum(),
            _ => {
                eprintln!("{usage}");
                std::process::exit(2);
            }
        };
    }
    println!("{sum}");
}

//! A driver for `valgrind --tool=callgrind`: `CALLS` rounds of six sines and cosines of
//! joint-angle-sized arguments, by `libm` (`libm`), [`vjoint_kernel::sincos`] (`scalar`),
//! [`vjoint_kernel::sincos_all`] (`all`) or [`vjoint_kernel::sincos_lanes`] of four states
//! (`lanes`, 24 per round); instructions per round are `(Ir(CALLS) - Ir(0)) / CALLS`.

use std::hint::black_box;

use vjoint_kernel::lanes::Lanes;

/// Uses both results (so that neither is optimised away).
fn both((s, c): (f64, f64)) -> f64 {
    s + c
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("scalar", String::as_str);
    let calls: usize = args.get(2).and_then(|c| c.parse().ok()).unwrap_or(0);
    let mut sum = 0.0;
    for i in 0..calls {
        // Pseudo-random angles in [-2.5, 2.5) (libm's branches on |x| unpredictable).
        let q: [f64; 6] = std::array::from_fn(|k| {
            let h = ((i * 6 + k) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            -2.5 + 5.0 * (h >> 11) as f64 / (1u64 << 53) as f64
        });
        let q = black_box(q);
        sum += match which {
            "libm" => q.iter().map(|&x| both(libm::sincos(x))).sum(),
            "scalar" => q.iter().map(|&x| both(vjoint_kernel::sincos(x))).sum(),
            "all" => vjoint_kernel::sincos_all(q).into_iter().map(both).sum(),
            _ => q
                .iter()
                .map(|&x| {
                    let (s, c) = vjoint_kernel::sincos_lanes(Lanes([x, x + 0.1, x + 0.2, x + 0.3]));
                    both((s.0[3], c.0[0]))
                })
                .sum::<f64>(),
        };
    }
    println!("{sum}");
}

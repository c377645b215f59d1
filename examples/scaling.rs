//! How the generated kernels grow with the chain: seeded random serial chains of n = 2..16 real
//! joints with 0, 3 and 6 virtual joints; per kernel the operation count after sharing, per
//! model the generation time and the generated source size (per kernel too), and for a subset
//! the compile time (release) and the run time of every kernel.
//!
//! ```sh
//! cargo run --release --example scaling                        # everything, default subset
//! cargo run --release --example scaling -- --no-compile         # op counts and generation only
//! cargo run --release --example scaling -- --compile 7:6,16:6   # choose the compiled subset (n:v)
//! cargo run --release --example scaling -- --trig generated/robots/puma560_plain.toml
//! ```
//!
//! `--trig SPEC` is the latency study of one robot's kernels: the same generated source compiled
//! three ways and timed, (a) as generated (`libm::sin`, `libm::cos`), (b) with the platform's
//! `f64::sin`/`f64::cos` (std), (c) with every sin/cos replaced by `black_box(x)`: the
//! arithmetic, loads and stores alone. (c) is what the op count buys; (a) - (c) is the price of
//! the transcendental calls.
//!
//! Writes `target/scaling/scaling.md` (tables and fitted growth orders), `scaling.json` and
//! `scaling.svg` (op count against n, log-log; the SVG is written by hand: a few dozen lines of
//! text, where a plotting crate would add a dependency tree to the build for one figure).
//!
//! The random chains: modified DH; each joint revolute (prismatic with probability 1/8); twist
//! `alpha` a right angle or zero with probability 3/4, otherwise generic; lengths and offsets
//! zero with probability 1/3; random positive-definite link inertias (principal moments obeying
//! the triangle inequality, rotated), masses, centres of mass and rotor inertias. Virtual
//! joints: v = 3 adds prismatic x, y, z at the base; v = 6 also revolute x, y, z on the last
//! link. The control point is on the last link, at a random offset. Seed = 1000 n + v.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use vjoint_codegen::generate::{GenerateOptions, generate_with};
use vjoint_codegen::sym::{Kernel, Kernels};
use vjoint_model::Model;
use vjoint_test_support::Rng;

/// 3x3 rotation from a random unit quaternion.
fn random_rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    let mut q = [0.0; 4];
    loop {
        for x in &mut q {
            *x = rng.range(-1.0, 1.0);
        }
        let n: f64 = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            q.iter_mut().for_each(|x| *x /= n);
            break;
        }
    }
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// A random spec (TOML text) of `n` real and `v` virtual joints.
fn random_spec(n: usize, v: usize, seed: u64) -> String {
    let mut rng = Rng::new(seed);
    let mut s = String::new();
    writeln!(s, "name = \"chain_n{n}_v{v}\"\ndh = \"modified\"\n").unwrap();
    let length = |rng: &mut Rng| {
        if rng.coin(1.0 / 3.0) {
            0.0
        } else {
            rng.range(-0.4, 0.4)
        }
    };
    for i in 0..n {
        let prismatic = i > 0 && rng.coin(1.0 / 8.0);
        let alpha = if rng.coin(0.75) {
            [0.0, FRAC_PI_2, -FRAC_PI_2][(rng.unit() * 3.0) as usize % 3]
        } else {
            rng.range(-3.0, 3.0)
        };
        let (a, d) = (length(&mut rng), length(&mut rng));
        // Principal moments with the triangle inequality, then rotated: I = R diag R^T.
        let (p1, p2) = (rng.range(0.01, 0.2), rng.range(0.01, 0.2));
        let p3 = rng.range((p1 - p2).abs() + 1e-3, p1 + p2);
        let r = random_rotation(&mut rng);
        let p = [p1, p2, p3];
        let inertia = |a: usize, b: usize| (0..3).map(|k| r[a][k] * p[k] * r[b][k]).sum::<f64>();
        writeln!(
            s,
            "[[joints]]\nname = \"q{}\"\nkind = \"{}\"\na = {a:?}\nalpha = {alpha:?}\nd = {d:?}\n\
             rotor_inertia = {:?}\n[joints.link]\nmass = {:?}\ncom = [{:?}, {:?}, {:?}]\n\
             inertia = {{ xx = {:?}, yy = {:?}, zz = {:?}, xy = {:?}, xz = {:?}, yz = {:?} }}\n",
            i + 1,
            if prismatic { "prismatic" } else { "revolute" },
            if rng.coin(0.7) {
                rng.range(0.1, 2.0)
            } else {
                0.0
            },
            rng.range(0.5, 10.0),
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            inertia(0, 0),
            inertia(1, 1),
            inertia(2, 2),
            inertia(0, 1),
            inertia(0, 2),
            inertia(1, 2),
        )
        .unwrap();
    }
    let axes = [
        ("x", [1.0, 0.0, 0.0]),
        ("y", [0.0, 1.0, 0.0]),
        ("z", [0.0, 0.0, 1.0]),
    ];
    for (k, (name, axis)) in axes.iter().enumerate().take(v.min(3)) {
        writeln!(
            s,
            "[[virtual_joints]]\nname = \"vp{name}\"\nkind = \"prismatic\"\nafter = \"base\"\n\
             axis = {axis:?}\ninertia = {:?}\nstiffness = 5000.0\n",
            50.0 + k as f64
        )
        .unwrap();
    }
    for (k, (name, axis)) in axes.iter().enumerate().take(v.saturating_sub(3)) {
        writeln!(
            s,
            "[[virtual_joints]]\nname = \"vr{name}\"\nkind = \"revolute\"\nafter = \"q{n}\"\n\
             axis = {axis:?}\norigin = [0.0, 0.0, 0.0]\ninertia = {:?}\nstiffness = 500.0\n",
            5.0 + k as f64
        )
        .unwrap();
    }
    writeln!(
        s,
        "[control_point]\nframe = \"q{n}\"\noffset = [{:?}, {:?}, {:?}]",
        rng.range(-0.1, 0.1),
        rng.range(-0.1, 0.1),
        rng.range(-0.1, 0.1)
    )
    .unwrap();
    s
}

/// Byte size of each kernel's function in the generated source (from its `pub fn` to the next
/// top-level item).
fn kernel_sizes(source: &str) -> Vec<usize> {
    Kernel::ALL
        .iter()
        .map(|k| {
            let pat = format!("\npub fn {}(", k.name());
            let Some(start) = source.find(&pat) else {
                return 0;
            };
            let rest = &source[start + 1..];
            rest.find("\n}\n").map(|e| e + 3).unwrap_or(rest.len())
        })
        .collect()
}

/// Random chains per (n, v).
const SEEDS: u64 = 5;

struct Sample {
    ops: Vec<usize>,
    sincos: Vec<usize>,
    build_s: f64,
    generate_s: f64,
    source: String,
}

struct Row {
    n: usize,
    v: usize,
    ops: Vec<usize>,
    sincos: Vec<usize>,
    build_s: f64,
    generate_s: f64,
    source_bytes: usize,
    kernel_bytes: Vec<usize>,
    lines: usize,
    compile_s: Option<f64>,
    /// Op counts of the compiled (first) chain.
    compile_ops: Option<Vec<usize>>,
    run_ns: Option<Vec<f64>>,
}

fn main_rs() -> &'static str {
    r#"
#[allow(clippy::all, unused)]
mod robot { include!("robot.rs"); }
use std::hint::black_box;
use std::time::Instant;
fn main() {
    let mut s = 0x1234_5678_u64;
    let mut next = || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 * 5.0 - 2.5 };
    let qs: Vec<[f64; robot::N_REAL]> = (0..1024).map(|_| std::array::from_fn(|_| next())).collect();
    let qds: Vec<[f64; robot::DOF]> = (0..1024).map(|_| std::array::from_fn(|_| next())).collect();
    fn time<F: FnMut(usize)>(mut f: F) -> f64 {
        // Calibrate to about 0.2 s, take the best of 5 rounds.
        let mut reps = 1024usize;
        loop {
            let t = Instant::now();
            for i in 0..reps { f(i & 1023); }
            if t.elapsed().as_secs_f64() > 0.04 { break; }
            reps *= 2;
        }
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t = Instant::now();
            for i in 0..reps { f(i & 1023); }
            best = best.min(t.elapsed().as_secs_f64() * 1e9 / reps as f64);
        }
        best
    }
    let r = [
        time(|i| { black_box(robot::pose(black_box(&qs[i]))); }),
        time(|i| { black_box(robot::jacobian(black_box(&qs[i]))); }),
        time(|i| { black_box(robot::mass_matrix(black_box(&qs[i]))); }),
        time(|i| { black_box(robot::gravity(black_box(&qs[i]))); }),
        time(|i| { black_box(robot::bias(black_box(&qs[i]), black_box(&qds[i]))); }),
        time(|i| { black_box(robot::jdot_qdot(black_box(&qs[i]), black_box(&qds[i]))); }),
        time(|i| { let _ = black_box(robot::operational_space_inertia(black_box(&qs[i]))); }),
    ];
    println!("{}", r.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(","));
}
"#
}

/// Compile the generated source as a user's crate would (release, `vjoint-kernel` and `libm`
/// only); returns the wall time of `cargo build` of that crate (its dependencies already built)
/// and the kernels' run times.
fn compile_and_run(work: &Path, source: &str) -> Result<(f64, Vec<f64>), String> {
    let krate = work.join("crate");
    std::fs::create_dir_all(krate.join("src")).map_err(|e| e.to_string())?;
    let kernel = Path::new(env!("CARGO_MANIFEST_DIR")).join("kernel");
    std::fs::write(
        krate.join("Cargo.toml"),
        format!(
            "[package]\nname = \"scaling-kernels\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
             [dependencies]\nlibm = \"0.2\"\nvjoint-kernel = {{ path = {:?} }}\n\
             [profile.release]\ndebug = false\n[workspace]\n",
            kernel.display().to_string()
        ),
    )
    .map_err(|e| e.to_string())?;
    std::fs::write(krate.join("src/main.rs"), main_rs()).map_err(|e| e.to_string())?;
    std::fs::write(krate.join("src/robot.rs"), source).map_err(|e| e.to_string())?;
    let target = work.join("target");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let build = || {
        Command::new(&cargo)
            .args(["build", "--release", "--quiet", "--offline"])
            .env("CARGO_TARGET_DIR", &target)
            .current_dir(&krate)
            .output()
    };
    // Warm: libm built once (and this crate from the previous model).
    let t = Instant::now();
    let out = build().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let mut secs = t.elapsed().as_secs_f64();
    // If libm was compiled in this call, rebuild the crate alone to time it.
    if !target.join(".scaling-warm").exists() {
        std::fs::write(target.join(".scaling-warm"), "").ok();
        let src = krate.join("src/robot.rs");
        std::fs::write(&src, format!("{source}\n")).map_err(|e| e.to_string())?;
        let t = Instant::now();
        build().map_err(|e| e.to_string())?;
        secs = t.elapsed().as_secs_f64();
    }
    let exe = target.join("release/scaling-kernels");
    let out = Command::new(exe).output().map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    let run = text
        .trim()
        .split(',')
        .map(|x| x.parse::<f64>().map_err(|e| format!("{e}: {text}")))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((secs, run))
}

/// Least-squares slope of log(y) on log(x): the growth order.
fn fit_order(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    num / den
}

fn svg(rows: &[Row], path: &Path) -> std::io::Result<()> {
    let (w, h) = (760.0, 480.0);
    let (l, r, t, b) = (70.0, 150.0, 30.0, 50.0);
    let (x0, x1) = (2f64.ln(), 16f64.ln());
    let ymax = rows
        .iter()
        .flat_map(|r| r.ops.iter())
        .copied()
        .max()
        .unwrap_or(10) as f64;
    let (y0, y1) = (1f64.ln(), (ymax * 1.5).log10().ceil() * 10f64.ln());
    let px = |n: f64| l + (n.ln() - x0) / (x1 - x0) * (w - l - r);
    let py = |y: f64| h - b - (y.max(1.0).ln() - y0) / (y1 - y0) * (h - t - b);
    // One colour per kernel, in `Kernel::ALL` order (the ten kernels).
    let colors: [&str; Kernel::ALL.len()] = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">Generated kernel size: \
         operations after sharing vs real joints n (log-log; solid v = 0, dashed v = 6)</text>\n",
        w / 2.0
    );
    // Axes and grid.
    for n in [2, 3, 4, 6, 8, 12, 16] {
        let x = px(n as f64);
        writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{t}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#ddd\"/>\
             <text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{n}</text>",
            h - b,
            h - b + 16.0
        )
        .ok();
    }
    let mut decade: f64 = 1.0;
    while decade.ln() <= y1 + 1e-9 {
        let y = py(decade);
        writeln!(
            s,
            "<line x1=\"{l}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{decade}</text>",
            w - r,
            l - 6.0,
            y + 4.0
        )
        .ok();
        decade *= 10.0;
    }
    writeln!(
        s,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">real joints n</text>\n\
         <text x=\"18\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {})\">operations</text>",
        w - l - r,
        h - t - b,
        l + (w - l - r) / 2.0,
        h - 12.0,
        t + (h - t - b) / 2.0,
        t + (h - t - b) / 2.0
    )
    .ok();
    for (k, kernel) in Kernel::ALL.iter().enumerate() {
        for (v, dash) in [(0usize, ""), (6, " stroke-dasharray=\"5,4\"")] {
            let pts: Vec<String> = rows
                .iter()
                .filter(|r| r.v == v)
                .map(|r| format!("{:.1},{:.1}", px(r.n as f64), py(r.ops[k] as f64)))
                .collect();
            writeln!(
                s,
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{dash} points=\"{}\"/>",
                colors[k],
                pts.join(" ")
            )
            .ok();
        }
        let y = t + 200.0 + 20.0 * k as f64;
        writeln!(
            s,
            "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{}\" stroke-width=\"2\"/>\
             <text x=\"{}\" y=\"{}\">{}</text>",
            w - r + 10.0,
            w - r + 34.0,
            colors[k],
            w - r + 40.0,
            y + 4.0,
            SHORT[k]
        )
        .ok();
        let _ = kernel;
    }
    // Reference slopes O(n) and O(n^2) through the M curve at n = 4 (v = 0).
    if let Some(m4) = rows
        .iter()
        .find(|r| r.v == 0 && r.n == 4)
        .map(|r| r.ops[2] as f64)
    {
        for (p, label) in [(1.0, "O(n)"), (2.0, "O(n^2)")] {
            let y = |n: f64| m4 * (n / 4.0).powf(p);
            writeln!(
                s,
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"gray\" \
                 stroke-dasharray=\"1,3\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\" \
                 fill=\"gray\">{label}</text>",
                px(4.0),
                py(y(4.0)),
                px(16.0),
                py(y(16.0)),
                px(16.0) + 4.0,
                py(y(16.0)) + 4.0
            )
            .ok();
        }
    }
    s.push_str("</svg>\n");
    std::fs::write(path, s)
}

fn trig_study(spec: &Path, work: &Path) {
    let model = vjoint_model::load(spec).expect("spec").model;
    let opts = GenerateOptions {
        spec_name: spec.display().to_string(),
        ..GenerateOptions::default()
    };
    let source = generate_with(&model, &opts).expect("generation").source;
    let variants = [
        ("libm (as generated)", source.clone()),
        (
            "std f64::sin/cos",
            source
                .replace("libm::sin(", "f64::sin(")
                .replace("libm::cos(", "f64::cos("),
        ),
        (
            "no trig (black_box(x))",
            source
                .replace("libm::sin(", "core::hint::black_box(")
                .replace("libm::cos(", "core::hint::black_box("),
        ),
    ];
    let short = SHORT;
    println!(
        "{}: run time per kernel (ns, best of 5 rounds over 1024 random q)\n\n| variant | {} |\n|---|{}",
        model.name,
        short.join(" | "),
        "---:|".repeat(short.len())
    );
    for (name, src) in variants {
        match compile_and_run(work, &src) {
            Ok((_, r)) => println!(
                "| {name} | {} |",
                r.iter()
                    .map(|t| format!("{t:.1}"))
                    .collect::<Vec<_>>()
                    .join(" | ")
            ),
            Err(e) => eprintln!("{name}: {e}"),
        }
    }
}

/// The command line: the compiled subset, the output directory and the optional trig study.
struct Args {
    /// The (n, v) pairs compiled and timed.
    compile: Vec<(usize, usize)>,
    out_dir: PathBuf,
    /// `--trig SPEC`: run the latency study of that robot instead.
    trig: Option<PathBuf>,
}

/// Parses the command line (panics on an unknown argument).
fn parse_args() -> Args {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut compile: Vec<(usize, usize)> = vec![
        (2, 0),
        (4, 0),
        (6, 0),
        (7, 6),
        (8, 0),
        (10, 3),
        (12, 0),
        (16, 0),
        (16, 6),
    ];
    let mut out_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/scaling");
    let mut trig: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--no-compile" => compile.clear(),
            "--compile" => {
                compile = it
                    .next()
                    .expect("--compile n:v,...")
                    .split(',')
                    .map(|p| {
                        let (n, v) = p.split_once(':').expect("n:v");
                        (n.parse().expect("n"), v.parse().expect("v"))
                    })
                    .collect()
            }
            "--out" => out_dir = PathBuf::from(it.next().expect("--out DIR")),
            "--trig" => trig = Some(PathBuf::from(it.next().expect("--trig SPEC"))),
            other => panic!("unknown argument {other}"),
        }
    }
    Args {
        compile,
        out_dir,
        trig,
    }
}

fn main() {
    let Args {
        compile,
        out_dir,
        trig,
    } = parse_args();
    std::fs::create_dir_all(&out_dir).expect("output directory");
    let work = out_dir.join("work");
    if let Some(spec) = trig {
        trig_study(&spec, &work);
        return;
    }

    let mut rows: Vec<Row> = Vec::new();
    for v in [0usize, 3, 6] {
        for n in 2..=16usize {
            rows.push(measure(n, v, &compile, &out_dir, &work));
        }
    }

    let md = markdown(&rows);
    std::fs::write(out_dir.join("scaling.md"), &md).expect("write scaling.md");
    write_json(&rows, &out_dir.join("scaling.json"));
    svg(&rows, &out_dir.join("scaling.svg")).expect("write scaling.svg");
    println!("{md}");
    println!("written: {}", out_dir.display());
}

/// One random chain (n real joints, v virtual, the given seed): its op counts and sin/cos
/// counts per kernel, the symbolic build and generation times and the generated source.
fn sample(n: usize, v: usize, seed: u64) -> Sample {
    let spec = random_spec(n, v, seed);
    let model: Model = match vjoint_model::from_toml_str(&spec, &format!("chain_n{n}_v{v}")) {
        Ok(c) => c.model,
        Err(e) => panic!("random spec n={n} v={v} invalid: {e}\n{spec}"),
    };
    let t = Instant::now();
    let kernels = Kernels::build(&model);
    let build_s = t.elapsed().as_secs_f64();
    let ops: Vec<usize> = Kernel::ALL
        .iter()
        .map(|&k| kernels.op_count(k).arithmetic())
        .collect();
    let sincos: Vec<usize> = Kernel::ALL
        .iter()
        .map(|&k| kernels.op_count(k).sin_cos)
        .collect();
    drop(kernels);
    let opts = GenerateOptions {
        spec_name: format!("scaling chain n={n} v={v} seed={seed}"),
        ..GenerateOptions::default()
    };
    let t = Instant::now();
    let generated = generate_with(&model, &opts).expect("generation");
    let generate_s = t.elapsed().as_secs_f64();
    Sample {
        ops,
        sincos,
        build_s,
        generate_s,
        source: generated.source,
    }
}

/// The row of one (n, v): the median of each figure over SEEDS chains; when (n, v) is in the
/// compiled subset, also writes the first chain's spec and compiles and times that chain.
fn measure(n: usize, v: usize, compile: &[(usize, usize)], out_dir: &Path, work: &Path) -> Row {
    // SEEDS chains per (n, v); the table reports the median of each figure, and the
    // first chain is the one compiled and timed.
    let samples: Vec<Sample> = (0..SEEDS)
        .map(|k| sample(n, v, 1000 * n as u64 + 100 * k + v as u64))
        .collect();
    let med = |f: &dyn Fn(&Sample) -> f64| {
        let mut xs: Vec<f64> = samples.iter().map(f).collect();
        xs.sort_by(f64::total_cmp);
        xs[xs.len() / 2]
    };
    let ops: Vec<usize> = (0..Kernel::ALL.len())
        .map(|k| med(&|s: &Sample| s.ops[k] as f64) as usize)
        .collect();
    let sincos: Vec<usize> = (0..Kernel::ALL.len())
        .map(|k| med(&|s: &Sample| s.sincos[k] as f64) as usize)
        .collect();
    let build_s = med(&|s: &Sample| s.build_s);
    let generate_s = med(&|s: &Sample| s.generate_s);
    let source_bytes = med(&|s: &Sample| s.source.len() as f64) as usize;
    let lines = med(&|s: &Sample| s.source.lines().count() as f64) as usize;
    let kernel_bytes: Vec<usize> = (0..Kernel::ALL.len())
        .map(|k| med(&|s: &Sample| kernel_sizes(&s.source)[k] as f64) as usize)
        .collect();
    let first = &samples[0];
    if compile.contains(&(n, v)) {
        // The spec itself, for a build.rs round trip (BENCHMARKS.md, "7 + 6 arm").
        let dir = out_dir.join("specs");
        std::fs::create_dir_all(&dir).ok();
        let spec = random_spec(n, v, 1000 * n as u64 + v as u64);
        std::fs::write(dir.join(format!("chain_n{n}_v{v}.toml")), spec).ok();
    }
    let (compile_s, run_ns) = if compile.contains(&(n, v)) {
        match compile_and_run(work, &first.source) {
            Ok((c, r)) => (Some(c), Some(r)),
            Err(e) => {
                eprintln!("n={n} v={v}: compile/run failed: {e}");
                (None, None)
            }
        }
    } else {
        (None, None)
    };
    eprintln!(
        "n={n:2} v={v}: median ops {ops:?}, generate {generate_s:.3} s, {} KiB{}",
        source_bytes / 1024,
        compile_s
            .map(|c| format!(", compile {c:.1} s (first chain: {:?})", first.ops))
            .unwrap_or_default()
    );
    Row {
        n,
        v,
        ops,
        sincos,
        build_s,
        generate_s,
        kernel_bytes,
        source_bytes,
        lines,
        compile_ops: compile_s.map(|_| first.ops.clone()),
        compile_s,
        run_ns,
    }
}

/// Short kernel names for the table headers, in `Kernel::ALL` order.
const SHORT: [&str; Kernel::ALL.len()] = [
    "pose", "J", "M", "g", "b", "Jdot qd", "Lambda", "ID", "M^-1", "FD",
];

/// `scaling.md`: the op-count table, the fitted growth orders, the source size per kernel and
/// the compiled subset.
fn markdown(rows: &[Row]) -> String {
    let mut md = String::new();
    write_ops_table(&mut md, rows);
    write_growth_orders(&mut md, rows);
    write_kernel_sizes(&mut md, rows);
    write_compiled_subset(&mut md, rows);
    md
}

/// The median operations per kernel with the generation figures, one row per (n, v).
fn write_ops_table(md: &mut String, rows: &[Row]) {
    writeln!(
        md,
        "#### Operations per kernel (arithmetic after sharing; sin/cos not counted), median of {SEEDS} random chains\n"
    )
    .ok();
    writeln!(
        md,
        "| n | v | {} | symbolic s | generate s | source KiB | lines |\n|---:|---:|{}---:|---:|---:|---:|",
        SHORT.join(" | "),
        "---:|".repeat(SHORT.len())
    )
    .ok();
    for r in rows {
        writeln!(
            md,
            "| {} | {} | {} | {:.3} | {:.3} | {:.1} | {} |",
            r.n,
            r.v,
            r.ops
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" | "),
            r.build_s,
            r.generate_s,
            r.source_bytes as f64 / 1024.0,
            r.lines
        )
        .ok();
    }
}

/// The fitted growth order (log-log slope over n = 4..16) of each kernel's op count, the
/// generation time and the source size, per v.
fn write_growth_orders(md: &mut String, rows: &[Row]) {
    let names: Vec<&str> = Kernel::ALL.iter().map(|k| k.name()).collect();
    writeln!(
        md,
        "\n#### Fitted growth order (slope of log ops on log n, n = 4..16)\n"
    )
    .ok();
    writeln!(
        md,
        "| kernel | v = 0 | v = 3 | v = 6 |\n|---|---:|---:|---:|"
    )
    .ok();
    for (k, name) in names.iter().enumerate() {
        let fit = |v: usize| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.v == v && r.n >= 4)
                .map(|r| (r.n as f64, r.ops[k] as f64))
                .collect();
            fit_order(&pts)
        };
        writeln!(
            md,
            "| {name} | {:.2} | {:.2} | {:.2} |",
            fit(0),
            fit(3),
            fit(6)
        )
        .ok();
    }
    let fitg = |f: &dyn Fn(&Row) -> f64, v: usize| {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.v == v && r.n >= 4)
            .map(|r| (r.n as f64, f(r)))
            .collect();
        fit_order(&pts)
    };
    writeln!(
        md,
        "| generation time | {:.2} | {:.2} | {:.2} |\n| source size | {:.2} | {:.2} | {:.2} |",
        fitg(&|r| r.generate_s, 0),
        fitg(&|r| r.generate_s, 3),
        fitg(&|r| r.generate_s, 6),
        fitg(&|r| r.source_bytes as f64, 0),
        fitg(&|r| r.source_bytes as f64, 3),
        fitg(&|r| r.source_bytes as f64, 6),
    )
    .ok();
}

/// The generated source per kernel (KiB) for even n and n = 7.
fn write_kernel_sizes(md: &mut String, rows: &[Row]) {
    writeln!(md, "\n#### Generated source per kernel (KiB)\n").ok();
    writeln!(
        md,
        "| n | v | {} |\n|---:|---:|{}",
        SHORT.join(" | "),
        "---:|".repeat(SHORT.len())
    )
    .ok();
    for r in rows.iter().filter(|r| r.n % 2 == 0 || r.n == 7) {
        writeln!(
            md,
            "| {} | {} | {} |",
            r.n,
            r.v,
            r.kernel_bytes
                .iter()
                .map(|b| format!("{:.1}", *b as f64 / 1024.0))
                .collect::<Vec<_>>()
                .join(" | ")
        )
        .ok();
    }
}

/// The compiled subset's compile and run times (with the ops of the timed chain), then the
/// sin/cos calls per kernel at n = 16, v = 0.
fn write_compiled_subset(md: &mut String, rows: &[Row]) {
    writeln!(
        md,
        "\n#### Compiled subset (first chain of each n, v): release compile time of the generated crate (libm prebuilt) and run time per kernel (ns, best of 5 rounds over 1024 random q); ops of that chain in brackets\n"
    )
    .ok();
    writeln!(
        md,
        "| n | v | generate s | compile s | generate + compile s | {} |\n|---:|---:|---:|---:|---:|{}",
        SHORT.join(" | "),
        "---:|".repeat(SHORT.len())
    )
    .ok();
    for r in rows.iter().filter(|r| r.compile_s.is_some()) {
        let c = r.compile_s.unwrap_or(0.0);
        writeln!(
            md,
            "| {} | {} | {:.2} | {:.1} | {:.1} | {} |",
            r.n,
            r.v,
            r.generate_s,
            c,
            c + r.generate_s,
            r.run_ns
                .as_ref()
                .zip(r.compile_ops.as_ref())
                .map(|(x, o)| x
                    .iter()
                    .zip(o)
                    .map(|(t, o)| format!("{t:.0} [{o}]"))
                    .collect::<Vec<_>>()
                    .join(" | "))
                .unwrap_or_default()
        )
        .ok();
    }
    writeln!(
        md,
        "\n(sin/cos calls per kernel at n = 16, v = 0: {:?})",
        rows.iter()
            .find(|r| r.n == 16 && r.v == 0)
            .map(|r| r.sincos.clone())
            .unwrap_or_default()
    )
    .ok();
}

/// `scaling.json`: every row's figures.
fn write_json(rows: &[Row], path: &Path) {
    let json: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "n": r.n, "v": r.v, "ops": r.ops, "sin_cos": r.sincos,
                "symbolic_s": r.build_s, "generate_s": r.generate_s,
                "source_bytes": r.source_bytes, "kernel_bytes": r.kernel_bytes,
                "compile_s": r.compile_s, "compile_ops": r.compile_ops, "run_ns": r.run_ns,
            })
        })
        .collect();
    std::fs::write(path, serde_json::to_string_pretty(&json).expect("json"))
        .expect("write scaling.json");
}

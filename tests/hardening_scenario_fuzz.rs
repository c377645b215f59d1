//! Hostile scenario files (issue 23): the loader on arbitrary bytes, TOML-like text and mutated
//! shipped scenarios never panics, allocates without bound or hangs, and every rejection is one
//! line per problem naming the file. The property is `fuzz/scenario_check.rs`, shared with the
//! cargo-fuzz target (`fuzz/fuzz_targets/scenario.rs`), whose seeds are
//! `fuzz/seeds/scenario/` (copies of the shipped scenarios).
//!
//! Runs (release): proptest 3 x 150 cases and the pathological inputs, a second or two (an
//! accepted scenario costs its start IK and the reachability check, milliseconds).

include!("../fuzz/scenario_check.rs");

use proptest::prelude::*;
use std::time::{Duration, Instant};
use vjoint_test_support::Rng;

/// Each input must be answered this fast (the "a few seconds").
const PER_INPUT: Duration = Duration::from_secs(2);

fn seeds() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/seeds/scenario");
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .expect("fuzz/seeds/scenario")
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| std::fs::read_to_string(p).expect("seed"))
        })
        .collect();
    out.sort();
    assert!(out.len() >= 5, "seeds missing");
    out
}

const VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e12",
    "1e9",
    "61.0",
    "59.0",
    "0",
    "-1",
    "1e-300",
    "1e300",
    "[50.0, 0.0, 0.0]",
    "[0.0, 0.0, 0.0]",
    "[1e300, 0.0, 0.0]",
    "[]",
    "\"\"",
    "true",
    "\"line\"",
    "\"arc\"",
    "\"hold\"",
    "\"parabola\"",
    "\"dls\"",
    "\"virtual-osc\"",
    "{ axis = [0.0, 0.0, 1.0], angle = 100.0 }",
    "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    "\"../../generated/robots/planar2.toml\"",
    "\"../../generated/robots/ur5e.toml\"",
];

const KEYS: &[&str] = &[
    "duration",
    "settle",
    "offset",
    "to",
    "to_at",
    "center",
    "axis",
    "angle",
    "apex",
    "along",
    "half_width",
    "curvature",
    "rpy",
    "turn",
    "q",
    "spec",
    "name",
    "kind",
    "seeds",
    "delay_steps",
    "friction",
    "kp",
    "kv",
];

const TABLES: &[&str] = &[
    "[[path]]",
    "[start]",
    "[[controllers]]",
    "[plant]",
    "[plant.model_error]",
    "[plant.noise]",
];

/// One random edit of a line: a value, a key, a table header, a deletion, a duplication, a
/// truncation.
fn mutate(src: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.below(lines.len());
    match rng.below(8) {
        0 | 1 => {
            if let Some(eq) = lines[i].find('=') {
                lines[i] = format!("{}= {}", &lines[i][..eq], rng.pick(VALUES));
            } else {
                lines.insert(i, format!("{} = {}", rng.pick(KEYS), rng.pick(VALUES)));
            }
        }
        2 => {
            lines.remove(i);
        }
        3 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        4 => lines.insert(i, rng.pick(TABLES).to_string()),
        5 => {
            if let Some(eq) = lines[i].find('=') {
                lines[i] = format!("{} {}", rng.pick(KEYS), &lines[i][eq..]);
            }
        }
        6 => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
        _ => lines.truncate(i),
    }
    lines.join("\n") + "\n"
}

fn timed(src: &str) -> ScenarioOutcome {
    let start = Instant::now();
    let out = check_scenario_str(src);
    assert!(
        start.elapsed() < PER_INPUT,
        "took {:?}\n{src}",
        start.elapsed()
    );
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(vjoint_test_support::property_seed()), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        check_scenario_bytes(&data);
    }

    #[test]
    fn toml_like_text_never_panics(parts in proptest::collection::vec(prop_oneof![
        proptest::sample::select(KEYS.to_vec()),
        proptest::sample::select(VALUES.to_vec()),
        proptest::sample::select(TABLES.to_vec()),
        proptest::sample::select(vec![" = ", "\n", "spec = \"../../generated/robots/puma560.toml\"\n"]),
    ], 0..60)) {
        timed(&parts.concat());
    }

    #[test]
    fn mutated_shipped_scenarios_never_panic(seed in any::<u64>(), n in 1usize..5) {
        let seeds = seeds();
        let mut rng = Rng::new(seed);
        let mut src = rng.pick(&seeds).clone();
        for _ in 0..n {
            src = mutate(&src, &mut rng);
        }
        timed(&src);
    }
}

#[test]
fn the_seeds_load() {
    for s in seeds() {
        assert_eq!(timed(&s), ScenarioOutcome::Accepted, "{s}");
    }
}

#[test]
fn pathological_inputs_are_refused_quickly() {
    let wrist = seeds()
        .into_iter()
        .find(|s| s.contains("name = \"wrist\""))
        .expect("wrist");
    for (from, to) in [
        ("duration = 3.0", "duration = 1e12"),
        ("settle = 0.5", "settle = 1e9"),
        ("offset = [0.0, 0.0, 0.12]", "offset = [50.0, 0.0, 0.0]"),
    ] {
        let src = wrist.replacen(from, to, 1);
        assert_ne!(src, wrist);
        assert_eq!(timed(&src), ScenarioOutcome::Rejected(1), "{to}");
    }
    let segment = "[[path]]\nkind = \"hold\"\nduration = 0.001\n";
    let many = wrist.clone() + &segment.repeat(20_000);
    assert_eq!(timed(&many), ScenarioOutcome::Rejected(1));
    let controllers = wrist.clone() + &"[[controllers]]\nname = \"dls\"\n".repeat(20_000);
    assert_eq!(timed(&controllers), ScenarioOutcome::Rejected(1));
    let seeds = format!(
        "{wrist}[plant.model_error]\nmass = 0.1\nseeds = [{}]\n",
        (0..100_000)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    assert_eq!(timed(&seeds), ScenarioOutcome::Rejected(1));
}

//! Hostile URDFs (issue 23): the importer on arbitrary bytes, XML-like text and mutated real
//! URDFs never panics, overflows its stack or hangs, and every rejection is one line naming the
//! file. The property is `fuzz/urdf_check.rs`, shared with the cargo-fuzz target
//! (`fuzz/fuzz_targets/urdf.rs`), whose seeds are `fuzz/seeds/urdf/`.
//!
//! Runs (release): proptest 3 x 400 cases and the pathological inputs, about a second.

include!("../fuzz/urdf_check.rs");

use proptest::prelude::*;
use std::time::{Duration, Instant};
use vjoint_test_support::Rng;

/// Each input must be answered this fast (a few seconds is the bound; the slowest
/// seed, the UR5, takes milliseconds).
const PER_INPUT: Duration = Duration::from_secs(2);

fn seeds() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/seeds/urdf");
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .expect("fuzz/seeds/urdf")
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "urdf").then(|| std::fs::read_to_string(p).expect("seed"))
        })
        .collect();
    out.sort();
    assert!(out.len() >= 3, "seeds missing");
    out
}

const FRAGMENTS: &[&str] = &[
    "<link name=\"x\"/>",
    "<joint name=\"j\" type=\"revolute\">",
    "</joint>",
    "<robot>",
    "</robot>",
    "<!--",
    "-->",
    "<![CDATA[",
    "<!DOCTYPE r [<!ENTITY a \"aaaa\">]>",
    "&a;",
    "\"",
    "'",
    "<",
    ">",
    "/>",
    "nan",
    "1e308",
    "-1",
    "0 0 0",
    "<x><x><x><x><x><x><x><x><x><x><x><x>",
];

/// One random edit: delete, duplicate or swap a line; insert a fragment; truncate.
fn mutate(src: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.below(lines.len());
    match rng.below(6) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        2 => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
        3 | 4 => {
            let l = &lines[i];
            let at = l
                .char_indices()
                .map(|(k, _)| k)
                .nth(rng.below(l.len() + 1))
                .unwrap_or(l.len());
            lines[i] = format!("{}{}{}", &l[..at], rng.pick(FRAGMENTS), &l[at..]);
        }
        _ => lines.truncate(i),
    }
    lines.join("\n")
}

fn timed(text: &str) -> ImportOutcome {
    let start = Instant::now();
    let out = check_urdf_str(text);
    assert!(
        start.elapsed() < PER_INPUT,
        "took {:?}\n{text}",
        start.elapsed()
    );
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(vjoint_test_support::property_seed()), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        check_urdf_bytes(&data);
    }

    #[test]
    fn xml_like_text_never_panics(parts in proptest::collection::vec(proptest::sample::select(FRAGMENTS.to_vec()), 0..60)) {
        timed(&parts.concat());
    }

    #[test]
    fn mutated_urdfs_never_panic(seed in any::<u64>(), n in 1usize..6) {
        let seeds = seeds();
        let mut rng = Rng::new(seed);
        let mut text = rng.pick(&seeds).clone();
        for _ in 0..n {
            text = mutate(&text, &mut rng);
        }
        timed(&text);
    }
}

#[test]
fn the_seeds_import() {
    for s in seeds() {
        // The seeds with a branching tree need --tip: refused, in one line; the others import.
        timed(&s);
    }
    let ur5 = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fuzz/seeds/urdf/puma560.urdf"
    ))
    .unwrap();
    assert!(matches!(timed(&ur5), ImportOutcome::Accepted(6)));
}

#[test]
fn pathological_inputs_are_refused_quickly() {
    for n in [100, 50_000, 200_000] {
        let deep = format!(
            "<robot name=\"d\"><link name=\"a\"/>{}{}</robot>",
            "<x>".repeat(n),
            "</x>".repeat(n)
        );
        assert_eq!(timed(&deep), ImportOutcome::Rejected);
    }
    let unclosed = format!("<robot name=\"d\">{}", "<x>".repeat(200_000));
    assert_eq!(timed(&unclosed), ImportOutcome::Rejected);
    let flat = format!(
        "<robot name=\"f\"><link name=\"a\"/>{}</robot>",
        "<x/>".repeat(200_000)
    );
    assert_eq!(timed(&flat), ImportOutcome::Rejected);
    let comment = format!("<robot name=\"c\"><!--{}", "<x>".repeat(100_000));
    timed(&comment);
}

//! Hostile specs (issue 7): the parser and validator on arbitrary bytes, random TOML-like text
//! and mutated shipped specs never panic or hang, and every rejection is one clear line per
//! problem. The property is `fuzz/spec_check.rs`, shared with the cargo-fuzz target
//! (`fuzz/fuzz_targets/spec.rs`), so both always compile against the same API.
//!
//! The generator never panics on a spec that passed (issue 11): the seeded mutations that are
//! accepted all generate source that parses (`syn::parse_file`), and a few of them compile in a
//! crate against `vjoint-kernel` and libm.
//!
//! Runs (release): proptest 3 x 1500 cases + 4 hand-made hostile inputs, a second or two; the
//! generator property a few seconds; the compiled sample one `cargo build` of a throw-away
//! crate (the kernel crate and libm are built once per target directory). The long seeded mutation
//! fuzzer is `#[ignore]`d:
//!     VJOINT_FUZZ_ITERS=300000 cargo test --release --test hardening_spec_fuzz -- --ignored --nocapture

include!("../fuzz/spec_check.rs");

mod compile_support;

use proptest::prelude::*;
use vjoint_test_support::Rng;

fn shipped() -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    [
        "generated/robots/puma560.toml",
        "generated/robots/puma560_plain.toml",
        "generated/robots/planar2.toml",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(format!("{root}/{p}")).expect("shipped spec"))
    .collect()
}

/// Values that break naive code: non-finite, huge, tiny, negative, wrong types.
const HOSTILE_VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+nan",
    "1e300",
    "-1e300",
    "1e-300",
    "5e-324",
    "0",
    "-0.0",
    "-1",
    "1e308",
    "1.7976931348623157e308",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "\"\"",
    "\"x\"",
    "true",
    "[]",
    "{}",
    "[1.0]",
    "[0.0, 0.0, 0.0]",
    "[1e300, 1e300, 1e300]",
    "[nan, 0.0, 0.0]",
    "[0.0, 0.0, 0.0, 0.0]",
    "\"base\"",
    "\"q1\"",
    "\"revolute\"",
    "\"prismatic\"",
    "\"standard\"",
    "\"modified\"",
    "{ position = [1.0, -1.0] }",
    "{ xx = -1.0, yy = 1.0, zz = 1.0 }",
    "{ xx = 1.0, yy = 1.0, zz = 5.0 }",
    "\"\u{0}\"",
    "\"\\n\"",
    "\"é\"",
    "1979-05-27T07:32:00Z",
    "0x7fffffff",
    "1_000",
];

/// Spec keys, so that mutations land on meaningful fields.
const KEYS: &[&str] = &[
    "name",
    "dh",
    "gravity",
    "kind",
    "a",
    "alpha",
    "d",
    "theta",
    "rotor_inertia",
    "limits",
    "position",
    "velocity",
    "effort",
    "mass",
    "com",
    "inertia",
    "xx",
    "yy",
    "zz",
    "xy",
    "xz",
    "yz",
    "after",
    "axis",
    "origin",
    "stiffness",
    "damping",
    "frame",
    "offset",
    "rows",
];

const TABLES: &[&str] = &[
    "[[joints]]",
    "[joints.link]",
    "[[virtual_joints]]",
    "[control_point]",
    "[task]",
    "[[joints.link]]",
    "[joints]",
    "[[task]]",
    "[a.b.c]",
];

/// One random edit of `src`: replace a value, a key, a line; delete, duplicate or swap lines;
/// insert a table header, bytes or a value; truncate.
fn mutate(src: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.below(lines.len());
    match rng.below(10) {
        0 | 1 => {
            // Replace the value of a `key = value` line.
            if let Some(eq) = lines[i].find('=') {
                let v = rng.pick(HOSTILE_VALUES);
                lines[i] = format!("{}= {v}", &lines[i][..eq]);
            } else {
                let (k, v) = (rng.pick(KEYS), rng.pick(HOSTILE_VALUES));
                lines.insert(i, format!("{k} = {v}"));
            }
        }
        2 => {
            // Replace a number anywhere in the line.
            let l = &lines[i];
            let starts: Vec<usize> = l
                .char_indices()
                .filter(|(_, c)| c.is_ascii_digit())
                .map(|(k, _)| k)
                .collect();
            if !starts.is_empty() {
                let s = *rng.pick(&starts);
                let e = l[s..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(l.len(), |k| s + k);
                lines[i] = format!("{}{}{}", &l[..s], rng.pick(HOSTILE_VALUES), &l[e..]);
            }
        }
        3 => {
            lines.remove(i);
        }
        4 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        5 => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
        6 => lines.insert(i, rng.pick(TABLES).to_string()),
        7 => {
            // Rename a key.
            if let Some(eq) = lines[i].find('=') {
                lines[i] = format!("{} {}", rng.pick(KEYS), &lines[i][eq..]);
            }
        }
        8 => {
            // Random bytes (as chars) inside a line.
            let l = &lines[i];
            let cut = l.char_indices().map(|(k, _)| k).nth(rng.below(l.len() + 1));
            let at = cut.unwrap_or(l.len());
            let junk: String = (0..1 + rng.below(8))
                .map(|_| {
                    *rng.pick(&[
                        '"', '\'', '[', ']', '{', '}', '=', ',', '#', '\\', '.', ' ', '\t', 'x',
                        '1', '\u{feff}', '\u{0}',
                    ])
                })
                .collect();
            lines[i] = format!("{}{junk}{}", &l[..at], &l[at..]);
        }
        _ => lines.truncate(i),
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// `n` random edits of one shipped spec.
fn mutated(seed: u64, n: usize, specs: &[String]) -> String {
    let mut rng = Rng::new(seed);
    let mut s = rng.pick(specs).clone();
    for _ in 0..n {
        s = mutate(&s, &mut rng);
    }
    s
}

/// Random text over the characters TOML cares about, so that the parser gets past the first
/// byte more often than with uniform bytes.
fn toml_like() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        proptest::sample::select(KEYS.to_vec()).prop_map(str::to_string),
        proptest::sample::select(TABLES.to_vec()).prop_map(str::to_string),
        proptest::sample::select(HOSTILE_VALUES.to_vec()).prop_map(str::to_string),
        proptest::sample::select(vec![" = ", "\n", ", ", "[", "]", "{", "}", "\"", "#", "."])
            .prop_map(str::to_string),
        "[a-z_0-9.\\-]{1,6}",
    ];
    proptest::collection::vec(token, 0..80).prop_map(|v| v.concat())
}

const CASES: u32 = 1500;

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(vjoint_test_support::property_seed()), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        check_spec_bytes(&data);
    }

    #[test]
    fn toml_like_text_never_panics(src in toml_like()) {
        check_spec_str(&src);
    }

    #[test]
    fn mutated_shipped_specs_never_panic(seed in any::<u64>(), n in 1usize..6) {
        let specs = shipped();
        check_spec_str(&mutated(seed, n, &specs));
    }
}

/// Inputs a fuzzer finds slowly: deep nesting (stack), a huge chain, a huge line. Each outcome
/// is asserted; how long they take is left to benchmarks (no wall-clock assertion here).
#[test]
fn pathological_inputs_are_rejected_quickly() {
    // Deep array nesting: the TOML parser must reject or bound it, not overflow the stack.
    let deep = format!("name = {}1{}\n", "[".repeat(20_000), "]".repeat(20_000));
    assert!(matches!(check_spec_str(&deep), SpecOutcome::Rejected(_)));
    let deep_tables = format!("x = {}\n", "{ a = ".repeat(5_000) + &"}".repeat(5_000));
    assert!(matches!(
        check_spec_str(&deep_tables),
        SpecOutcome::Rejected(_)
    ));
    // A 1 MB string value.
    let long = format!("name = \"{}\"\n", "a".repeat(1 << 20));
    assert!(matches!(check_spec_str(&long), SpecOutcome::Rejected(_)));
    // 2000 real joints (copies of the PUMA's first joint, j0 ... j1999): the reference check
    // is skipped above 16 joints, validation runs in full.
    let specs = shipped();
    let plain = &specs[1];
    let start = plain.find("[[joints]]").unwrap();
    let end = plain.find("[control_point]").unwrap();
    let joint = &plain[start..plain[start + 1..].find("[[joints]]").unwrap() + start + 1];
    let chain = |n: usize, tip: &str| {
        let mut s = plain[..start].to_string();
        for k in 0..n {
            s.push_str(&joint.replace("name = \"q1\"", &format!("name = \"j{k}\"")));
        }
        s + &plain[end..].replacen("frame = \"q6\"", &format!("frame = \"{tip}\""), 1)
    };
    // 2000 joints: one error, the joint count (issue 23), before any per-joint check.
    let many = chain(2000, "j1999");
    assert_eq!(check_spec_str(&many), SpecOutcome::Rejected(1));
    let err = vjoint_model::from_toml_str(&many, "many.toml").unwrap_err();
    assert_eq!(err.errors[0].field, "joints", "{err}");
    assert!(
        err.errors[0]
            .message
            .starts_with("2000 joints: a spec has at most 32"),
        "{err}"
    );
    // At the bound: every joint checked, the frame resolved against all of them.
    let max = vjoint_model::MAX_JOINTS;
    let err = vjoint_model::from_toml_str(&chain(max, "q6"), "max.toml").unwrap_err();
    assert_eq!(err.errors[0].field, "control_point.frame", "{err}");
    let tip = chain(max, &format!("j{}", max - 1));
    assert_eq!(check_spec_str(&tip), SpecOutcome::Accepted(max));
    let model = vjoint_model::from_toml_str(&tip, "max.toml").unwrap().model;
    assert_eq!(model.n_real(), max);
    assert_eq!(model.chain.len(), max);
    assert_eq!(model.joints[max - 1].name, format!("j{}", max - 1));
}

/// The long run: `VJOINT_FUZZ_ITERS` (default 200 000) seeded mutated specs, 1-8 edits each.
#[test]
#[ignore = "long: the seeded mutation fuzzer, run by hand"]
fn mutation_fuzzer_long_run() {
    let iters: u64 = std::env::var("VJOINT_FUZZ_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let specs = shipped();
    let (mut accepted, mut rejected) = (0u64, 0u64);
    let t = std::time::Instant::now();
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    for _ in 0..iters {
        let seed = rng.next_u64();
        let n = 1 + rng.below(8);
        match check_spec_str(&mutated(seed, n, &specs)) {
            SpecOutcome::Accepted(_) => accepted += 1,
            _ => rejected += 1,
        }
    }
    println!(
        "mutation fuzzer: {iters} inputs ({accepted} accepted, {rejected} rejected) in {:.1} s",
        t.elapsed().as_secs_f64()
    );
}

/// What the mutation fuzzer found, kept as regressions: an absurd gravity was accepted (the
/// reference then gave non-finite torques), and a joint named "\n" made a diagnostic span two
/// lines (it is now rejected, and every message has its control characters escaped).
#[test]
fn fuzz_findings_stay_fixed() {
    let specs = shipped();
    let planar = &specs[2];
    let huge_g = planar.replacen(
        "gravity = [0.0, -9.81, 0.0]",
        "gravity = [1.7976931348623157e308, -9.81, 0.0]",
        1,
    );
    assert!(matches!(check_spec_str(&huge_g), SpecOutcome::Rejected(1)));
    let newline_name = planar.replacen("name = \"q1\"", "name = \"\\n\"", 1);
    assert!(matches!(
        check_spec_str(&newline_name),
        SpecOutcome::Rejected(_)
    ));
    let err = vjoint_model::from_toml_str(&newline_name, "x.toml").unwrap_err();
    assert!(
        err.errors
            .iter()
            .any(|d| d.message.contains("control character")),
        "{err}"
    );
}

/// Accepted specs from the seeded mutation fuzzer, distinct, at most `count`, from `tries`
/// mutated specs of 1-3 edits each.
fn accepted_mutations(seed: u64, tries: usize, count: usize) -> Vec<(String, vjoint_model::Model)> {
    let specs = shipped();
    let mut rng = Rng::new(seed);
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for _ in 0..tries {
        let (seed, n) = (rng.next_u64(), 1 + rng.below(3));
        let src = mutated(seed, n, &specs);
        if let SpecOutcome::Accepted(_) = check_spec_str(&src)
            && !specs.contains(&src)
            && seen.insert(src.clone())
        {
            let model = vjoint_model::from_toml_str(&src, FUZZ_FILE).unwrap().model;
            out.push((src, model));
            if out.len() == count {
                break;
            }
        }
    }
    out
}

/// The generated source of `model`, or the generator's error or panic message with the spec
/// that caused it.
fn generate_or_report(src: &str, model: &vjoint_model::Model) -> String {
    match std::panic::catch_unwind(|| vjoint_codegen::generate(model)) {
        Ok(Ok(generated)) => generated.source,
        Ok(Err(e)) => panic!("the generator failed on an accepted spec: {e}\n--- spec ---\n{src}"),
        Err(e) => {
            let why = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("the generator panicked on an accepted spec: {why}\n--- spec ---\n{src}")
        }
    }
}

/// Every accepted mutation generates source that parses as a Rust file.
#[test]
fn accepted_specs_generate_source_that_parses() {
    let accepted = accepted_mutations(0x005e_ed0f_9e4e_7a7e, 6000, 120);
    // Enough of them that the property says something (about 4 % of the mutations pass).
    assert!(accepted.len() >= 100, "only {} accepted", accepted.len());
    for (src, model) in &accepted {
        let source = generate_or_report(src, model);
        if let Err(e) = syn::parse_file(&source) {
            panic!("generated source does not parse: {e}\n--- spec ---\n{src}");
        }
        assert!(source.contains(&format!("pub const NAME: &str = {:?};", model.name)));
    }
}

/// A seeded sample of accepted mutations compiles as a user's crate would build them.
#[test]
fn a_seeded_sample_of_accepted_specs_compiles() {
    let sample = accepted_mutations(0xc0de_5a3b_1e00_0001, 2000, 4);
    assert_eq!(sample.len(), 4);
    let modules: Vec<(String, String)> = sample
        .iter()
        .enumerate()
        .map(|(k, (src, model))| (format!("sample_{k}"), generate_or_report(src, model)))
        .collect();
    if let Err(e) = compile_support::compile_generated("vjoint_fuzz_sample", &modules) {
        let specs: Vec<&str> = sample.iter().map(|(s, _)| s.as_str()).collect();
        panic!("{e}\n--- specs ---\n{}", specs.join("\n---\n"));
    }
}

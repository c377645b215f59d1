//! A census of the numbers the generated kernels write, independent of the generator's
//! provenance labels: the source of every shipped spec is parsed with `syn`, and every float
//! literal outside a `const` item (the named, documented constants) must be explained by one of
//! - a round number (an integer or a multiple of 1/64 up to 64: the algorithms' own factors);
//! - a number the spec file itself writes (read here from the TOML text: its own digits).
//!
//! Any other literal is a constant the generator computed and left bare. Their count per robot
//! may only fall: the test fails if it rises above the budget, and prints the literals.

use quote::ToTokens;
use vjoint_codegen::{GenerateOptions, generate_with};

/// Most unexplained literals each shipped spec's kernels may write (occurrences). Before the
/// regrouped parameters had names: panda 487, panda_plain 434, planar2 45, puma560 486,
/// puma560_plain 328, ur5e 736, ur5e_plain 435; before the body-frame parameters (`MX4`,
/// `XX4`), the long folds and the pivots' reciprocals (`INV_...`) had names: panda 248,
/// panda_plain 86, planar2 14, puma560 158, puma560_plain 71, ur5e 337, ur5e_plain 147; the
/// step algebra of round five (the linear pass over the step's sums) folds one more product on
/// the plain PUMA and both UR5e (+1 each), and one fewer pair on the Panda (-2); before the
/// labels kept up to 64 terms (16), the linear passes' recipes 128 steps (24) and their
/// quotients (a reused sum's factor, `(a7 m7 rc7y) / (-a7)`), a rounding residue the label zero,
/// and the virtual joints' parameters had labels (`v2ax`, `Iv1`, their body-frame values):
/// panda 104, panda_plain 8, planar2 0, puma560 14, puma560_plain 14, ur5e 83, ur5e_plain 20.
/// Now none: every computed constant is a named `const` (`VJOINT_TRACE_CONSTANTS=1` prints
/// where one that stays bare was made, should one come back).
const BUDGET: &[(&str, usize)] = &[
    ("panda", 0),
    ("panda_plain", 0),
    ("planar2", 0),
    ("puma560", 0),
    ("puma560_plain", 0),
    ("ur5e", 0),
    ("ur5e_plain", 0),
];

/// Every number (float or integer) the TOML text writes, as an absolute value.
fn spec_numbers(text: &str) -> Vec<f64> {
    fn walk(v: &toml::Value, out: &mut Vec<f64>) {
        match v {
            toml::Value::Float(x) => out.push(x.abs()),
            toml::Value::Integer(i) => out.push((*i as f64).abs()),
            toml::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            toml::Value::Table(t) => t.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let table: toml::Table = toml::from_str(text).expect("a TOML spec");
    let mut out = Vec::new();
    table.values().for_each(|v| walk(v, &mut out));
    out
}

/// The float literals of `tokens`, as absolute values.
fn float_literals(tokens: proc_macro2::TokenStream, out: &mut Vec<f64>) {
    for t in tokens {
        match t {
            proc_macro2::TokenTree::Group(g) => float_literals(g.stream(), out),
            proc_macro2::TokenTree::Literal(l) => {
                if let syn::Lit::Float(f) = syn::Lit::new(l) {
                    out.push(f.base10_parse::<f64>().expect("a float").abs());
                }
            }
            _ => {}
        }
    }
}

/// Whether `x` is an integer or a multiple of 1/64 up to 64.
fn is_round(x: f64) -> bool {
    x.fract() == 0.0 || (x <= 64.0 && (x * 64.0).fract() == 0.0)
}

/// The unexplained float literals of the generated source of the shipped spec `robot`.
fn unexplained(robot: &str) -> Vec<f64> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated");
    let rel = format!("robots/{robot}.toml");
    let text = std::fs::read_to_string(dir.join(&rel)).expect("shipped spec");
    let model = vjoint_model::from_toml_str(&text, &rel)
        .expect("valid")
        .model;
    let opts = GenerateOptions {
        spec_name: rel,
        ..GenerateOptions::default()
    };
    let source = generate_with(&model, &opts).expect("generates").source;
    let file = syn::parse_file(&source).expect("the source parses");
    let own = spec_numbers(&text);
    let mut literals = Vec::new();
    for item in &file.items {
        if !matches!(item, syn::Item::Const(_)) {
            float_literals(item.to_token_stream(), &mut literals);
        }
    }
    literals.retain(|&x| !is_round(x) && !own.contains(&x));
    literals
}

#[test]
fn the_kernels_write_no_unexplained_literal_beyond_the_budget() {
    let mut over = Vec::new();
    for &(robot, budget) in BUDGET {
        let bare = unexplained(robot);
        let mut distinct = bare.clone();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        eprintln!(
            "{robot}: {} unexplained literals ({} distinct): {distinct:?}",
            bare.len(),
            distinct.len()
        );
        if bare.len() > budget {
            over.push(format!("{robot}: {} > {budget}", bare.len()));
        }
    }
    assert!(over.is_empty(), "unexplained literals rose: {over:?}");
}

/// Not a test of the census: how long the symbolic stage of the Panda takes (printed).
#[test]
#[ignore]
fn symbolic_stage_time() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated");
    let model = vjoint_model::load(dir.join("robots/panda.toml"))
        .unwrap()
        .model;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let _ = vjoint_codegen::sym::Kernels::build(&model);
        eprintln!(
            "Kernels::build(panda): {:.1} ms",
            t.elapsed().as_secs_f64() * 1e3
        );
    }
}

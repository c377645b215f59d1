//! insta snapshots of the generated source of every shipped robot: any change to the output of
//! the generator shows up as a reviewed diff (`cargo insta review`). CI runs with
//! `INSTA_UPDATE=no`, so an unreviewed change fails.
//!
//! The source is generated exactly as `generated/build.rs` does (same spec path in the header,
//! same kernel path), so the snapshot is the file the build compiles.

use vjoint_codegen::{GenerateOptions, generate_with};

fn snapshot(robot: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("generated");
    let rel = format!("robots/{robot}.toml");
    let model = vjoint_model::load(dir.join(&rel)).unwrap().model;
    let opts = GenerateOptions {
        spec_name: rel,
        ..GenerateOptions::default()
    };
    generate_with(&model, &opts).unwrap().source
}

#[test]
fn puma560_source() {
    insta::assert_snapshot!("puma560", snapshot("puma560"));
}

#[test]
fn puma560_plain_source() {
    insta::assert_snapshot!("puma560_plain", snapshot("puma560_plain"));
}

#[test]
fn planar2_source() {
    insta::assert_snapshot!("planar2", snapshot("planar2"));
}

#[test]
fn generation_is_deterministic() {
    assert_eq!(snapshot("puma560"), snapshot("puma560"));
}

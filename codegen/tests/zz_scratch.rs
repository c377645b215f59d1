#[test]
fn dump() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/robots/puma560_plain.toml");
    let m = vjoint_model::load(p).unwrap().model;
    let g = vjoint_codegen::generate(&m).unwrap();
    std::fs::write("/tmp/alg-plain.rs", g.source).unwrap();
}

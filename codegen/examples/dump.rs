fn main() {
    let a: Vec<String> = std::env::args().collect();
    let m = vjoint_model::load(&a[1]).unwrap().model;
    let g = vjoint_codegen::generate(&m).unwrap();
    print!("{}", g.source);
}

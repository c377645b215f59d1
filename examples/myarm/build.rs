//! Generate the kernels of `robots/myarm.toml` into OUT_DIR. Edit the spec (move a virtual
//! joint, say) and the next `cargo build` regenerates them.

fn main() -> Result<(), vjoint_codegen::BuildError> {
    vjoint_codegen::configure()
        .index_file("robots.rs")
        .compile(&["robots/myarm.toml"])?;
    Ok(())
}

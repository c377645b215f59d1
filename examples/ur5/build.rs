//! Generate the kernels of the imported specs into OUT_DIR. The specs come from
//! `vjoint import` (see `robots/README.md`); edit one (add a virtual joint, say) and the next
//! `cargo build` regenerates its kernels.

fn main() -> Result<(), vjoint_codegen::BuildError> {
    vjoint_codegen::configure()
        .index_file("robots.rs")
        .compile(&[
            "robots/ur5.toml",
            "robots/ur5_dh.toml",
            "robots/puma560_urdf.toml",
            "robots/scara.toml",
            "robots/arm_gripper.toml",
            "robots/skew6.toml",
        ])?;
    Ok(())
}

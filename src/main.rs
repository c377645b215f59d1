//! The `vjoint` command-line program; see `vjoint --help`.
#![forbid(unsafe_code)]

fn main() -> std::process::ExitCode {
    vjoint::cli::main()
}

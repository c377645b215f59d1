//! Running the release `vjoint` binary from the root crate's integration tests: each test file
//! that needs it declares `mod cli_support;` and takes what it uses.
#![allow(dead_code)] // each test file uses some of these

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `vjoint ARGS...` run from the repository root, to completion.
pub fn vjoint(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vjoint"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run vjoint")
}

/// Bytes of a program's output as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// What the run wrote to stderr.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}

/// What the run wrote to stdout.
pub fn stdout(o: &Output) -> String {
    text(&o.stdout)
}

/// `content` written to `name` in a scratch folder of this test binary's own (under cargo's
/// `CARGO_TARGET_TMPDIR`), returning the file's path.
pub fn scratch(name: &str, content: &str) -> PathBuf {
    // `module_path!()` is `<test binary>::cli_support`: one folder per test file.
    let binary = module_path!().split("::").next().unwrap_or("tests");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(binary);
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

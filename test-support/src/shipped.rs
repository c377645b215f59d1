//! The shipped robot specs of `generated/robots/`.

use std::path::PathBuf;

use vjoint_model::Model;

/// The folder of the shipped specs, inside the repository.
pub fn robots_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/robots"))
}

/// Every shipped spec (without `.toml`), in the order the tests report them.
pub const NAMES: [&str; 7] = [
    "puma560",
    "puma560_plain",
    "planar2",
    "ur5e",
    "ur5e_plain",
    "panda",
    "panda_plain",
];

/// The path of the shipped spec `name` (without `.toml`).
pub fn path(name: &str) -> PathBuf {
    robots_dir().join(format!("{name}.toml"))
}

/// The validated model of the shipped spec `name` (one of [`NAMES`]);
/// panics with the path and the problem if it does not load.
pub fn load(name: &str) -> Model {
    let p = path(name);
    match vjoint_model::load(&p) {
        Ok(checked) => checked.model,
        Err(e) => panic!("{}: {e:?}", p.display()),
    }
}

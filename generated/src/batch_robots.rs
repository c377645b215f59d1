/// The shipped robots whose modules also have the batch kernels (`<kernel>_lanes`,
/// `<kernel>_batch`): the PUMA 560 with and without its virtual joints. Each robot's batch
/// kernels cost compile time once, in this crate (`BENCHMARKS.md`, the batch table); the other
/// arms are left without them. `build.rs` reads this list too.
pub const BATCH_ROBOTS: [&str; 2] = ["puma560", "puma560_plain"];

//! Running the binary from the gait, fit and report tests.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `burstcoast ARGS` and returns what it printed and its status.
pub fn burstcoast(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_burstcoast"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A scratch path (not created, emptied if present) unique to test `tag` of this test process.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("burstcoast-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

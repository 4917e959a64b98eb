//! Helpers shared by the `burstcoast run` integration tests: scratch folders, tiny cases and
//! running the binary.

use std::path::{Path, PathBuf};
use std::process::Output;

/// A fresh, empty scratch folder for test `name` under Cargo's target temporary directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small 2D channel with one cylinder: 32 × 16 cells of 1 cm, inflow 0.1 m/s, 2 s simulated
/// (about 60 steps), snapshots every 0.5 s and checkpoints every 10 steps.
#[allow(dead_code)] // The swimming tests bring their own case.
pub const CHANNEL: &str = r#"
dimension = 2
end_time = 2.0
[fluid]
density = 1000.0
viscosity = 1e-4
[grid]
cells = [32, 16]
cell_size = 0.01
[boundaries]
x_low = { type = "inflow", velocity = [0.1, 0.0] }
x_high = { type = "outflow" }
y_low = { type = "slip" }
y_high = { type = "slip" }
[[bodies]]
shape = "circle"
centre = [0.1, 0.081]
radius = 0.03
[initial]
type = "uniform"
velocity = [0.1, 0.0]
[output]
field_interval = 0.5
checkpoint_interval = 10
[reference]
velocity = 0.1
length = 0.06
"#;

/// Writes `text` as `case.toml` in `dir` and returns its path.
pub fn write_case(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `burstcoast run CASE --out OUT` with extra arguments.
pub fn run(case: &Path, out: &Path, extra: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_burstcoast"))
        .arg("run")
        .arg(case)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// Like [`run_ok`], on `threads` threads (`RAYON_NUM_THREADS`).
#[allow(dead_code)] // Only the thread-count tests pick the threads.
pub fn run_ok_on(threads: &str, case: &Path, out: &Path, extra: &[&str]) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_burstcoast"))
        .arg("run")
        .arg(case)
        .arg("--out")
        .arg(out)
        .args(extra)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Like [`run`], and asserts that it succeeded.
pub fn run_ok(case: &Path, out: &Path, extra: &[&str]) {
    let o = run(case, out, extra);
    assert!(
        o.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Standard error of a run that must fail: asserts a non-zero exit and a one-line message.
#[allow(dead_code)] // Not every test file that includes this module checks failures.
pub fn run_err(case: &Path, out: &Path, extra: &[&str]) -> String {
    let o = run(case, out, extra);
    assert!(!o.status.success(), "run succeeded unexpectedly");
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    err
}

/// For each `(from, to, field)`: the case `base` with `from` replaced by `to`, run into `dir/out`,
/// must fail with one line naming `field` and write nothing.
#[allow(dead_code)] // Not every test file that includes this module checks failures.
pub fn assert_refused(dir: &Path, base: &str, edits: &[(&str, &str, &str)]) {
    for (from, to, field) in edits {
        let case = write_case(dir, &base.replace(from, to));
        let out = dir.join("out");
        let msg = run_err(&case, &out, &[]);
        assert!(msg.contains(field), "{to}: {msg}");
        assert!(!out.exists(), "{to}: nothing may be written");
    }
}

/// Asserts that each of `files` is byte-identical in the run folders `a` and `b`.
#[allow(dead_code)] // Only the resuming tests compare runs.
pub fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

//! Every case and sweep file in `examples/` loads and passes its checks, so a shipped example never
//! fails on a key the schema no longer has or a value it refuses. Swimming cases are also turned
//! into their set-up (the window, the fish, the refinement), which checks what loading leaves.

use std::path::Path;

#[test]
fn every_example_loads_and_checks() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let result = if text.contains("[database]") {
            cases::Sweep::load(&path).map(drop)
        } else if text.contains("[fish]") {
            cases::SwimCase::load(&path).and_then(|c| c.setup().map(drop))
        } else {
            cases::Case::load(&path).map(drop)
        };
        assert!(result.is_ok(), "{}: {:?}", path.display(), result.err());
        seen.push(path.file_name().unwrap().to_string_lossy().to_string());
    }
    for kind in [
        "bout.toml",
        "bout-3d.toml",
        "cylinder-re100.toml",
        "sweep-paper.toml",
    ] {
        assert!(seen.iter().any(|f| f == kind), "{kind} not among {seen:?}");
    }
}

//! The layout of a database folder: the copy of its sweep, one folder per entry under `cases/`, and
//! what each entry folder's files say about it (finished and intact, running, failed, interrupted,
//! corrupt or missing).
//!
//! An entry is finished only when its `done.json` exists and the SHA-256 of its `summary.json` and
//! `series.csv` (and of `samples.csv`, where that is present) still match the ones recorded there;
//! anything else (a half-written entry, a killed run, an edited file) is resumed or rebuilt, never
//! read. A finished entry needs only `case.toml`, `done.json`, `summary.json` and `series.csv`: the
//! run's other files (`samples.csv` among them, MB in 3D) may be left out of a copy kept in git.
//! `running.json` (process id and host) marks an entry being run, so that two builds on one folder never
//! run the same entry; a mark left by a killed build on this host is recognised by its dead process and
//! taken over.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

use crate::error::{DatabaseError, IoContext as _, Result};
use crate::series::SERIES_FILE;
use cases::sweep::{Entry, Sweep};
use cases::swim_case::SwimCase;

/// File name of the sweep copy inside a database folder.
pub const SWEEP_FILE: &str = "sweep.toml";
/// Folder of the entries inside a database folder.
pub const CASES: &str = "cases";

/// What `done.json` records about a finished entry.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Done {
    /// Hash of the physics of the entry's case ([`SwimCase::hash`]).
    pub case_hash: String,
    /// SHA-256 of `summary.json`.
    pub summary_sha256: String,
    /// SHA-256 of the run's `samples.csv` (checked only where the file is present).
    pub samples_sha256: String,
    /// SHA-256 of `series.csv` (bursts and the coast, [`crate::series`]); absent in records written
    /// before entries kept one, whose series a build derives from `samples.csv`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_sha256: Option<String>,
    /// Wall time of the last (resumed) part of the run, s.
    pub wall_s: f64,
    /// Program version that finished the entry.
    pub version: String,
}

/// Where an entry stands.
#[derive(Debug, Clone, PartialEq)]
pub enum State {
    /// Finished and intact; wall time in s.
    Done(f64),
    /// Being run by a live process (its id and host).
    Running(String),
    /// The last attempt failed with this message.
    Failed(String),
    /// Started and stopped (killed); resumes from its last checkpoint.
    Interrupted,
    /// Marked done but its files do not match the record; rebuilt by the next build.
    Corrupt(String),
    /// Not started.
    Missing,
}

impl State {
    /// The state as one word: done, running, failed, interrupted, corrupt or missing.
    pub fn word(&self) -> &'static str {
        match self {
            Self::Done(_) => "done",
            Self::Running(_) => "running",
            Self::Failed(_) => "failed",
            Self::Interrupted => "interrupted",
            Self::Corrupt(_) => "corrupt",
            Self::Missing => "missing",
        }
    }
}

/// SHA-256 (hex) of a file's bytes.
pub fn sha256_file(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).context(|| format!("{}: cannot read", path.display()))?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// This machine's host name (for `running.json`).
pub(crate) fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// The mark of a running entry.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct RunningMark {
    pub(crate) pid: u32,
    pub(crate) host: String,
}

/// Whether a running mark belongs to a live process (marks from other hosts are taken as live).
pub(crate) fn mark_is_live(path: &Path) -> Option<RunningMark> {
    let mark: RunningMark = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let alive = mark.host != host() || Path::new(&format!("/proc/{}", mark.pid)).exists();
    alive.then_some(mark)
}

/// The folder of `entry` inside database folder `dir`.
pub fn entry_dir(dir: &Path, entry: Entry) -> PathBuf {
    dir.join(CASES).join(entry.name())
}

/// Checks a finished entry's record against its files: `Ok` with the record, or why it is corrupt.
pub fn check_done(dir: &Path) -> std::result::Result<Done, String> {
    let text = std::fs::read_to_string(dir.join("done.json")).map_err(|e| e.to_string())?;
    let done: Done =
        serde_json::from_str(&text).map_err(|e| format!("done.json is malformed: {e}"))?;
    let case = SwimCase::load(&dir.join("case.toml")).map_err(|e| e.to_string())?;
    if case.hash() != done.case_hash {
        return Err("case.toml is not the case recorded in done.json".into());
    }
    let samples = "samples.csv";
    let mut files = vec![("summary.json", &done.summary_sha256)];
    files.extend(done.series_sha256.as_ref().map(|h| (SERIES_FILE, h)));
    if dir.join(samples).exists() {
        files.push((samples, &done.samples_sha256));
    }
    for (file, want) in files {
        match sha256_file(&dir.join(file)) {
            Ok(h) if &h == want => {}
            Ok(_) => return Err(format!("{file} does not match its recorded SHA-256")),
            Err(e) => return Err(format!("{e}")),
        }
    }
    Ok(done)
}

/// Writes `done` as the entry's `done.json` in `dir` (atomically): the last file of a finished entry.
pub fn write_done(dir: &Path, done: &Done) -> Result<()> {
    let record = serde_json::to_string_pretty(done)
        .map_err(|e| DatabaseError::Data(format!("done.json: {e}")))?;
    Ok(render::write_atomic(
        &dir.join("done.json"),
        (record + "\n").as_bytes(),
    )?)
}

/// The state of the entry in folder `dir` whose case should hash to `expected` (when known).
pub fn state(dir: &Path, expected: Option<&str>) -> State {
    if dir.join("done.json").exists() {
        return match check_done(dir) {
            Ok(done) if expected.is_none_or(|h| h == done.case_hash) => State::Done(done.wall_s),
            Ok(_) => State::Corrupt("its case differs from the sweep's".into()),
            Err(why) => State::Corrupt(why),
        };
    }
    if let Some(mark) = mark_is_live(&dir.join("running.json")) {
        return State::Running(format!("pid {} on {}", mark.pid, mark.host));
    }
    if let Ok(msg) = std::fs::read_to_string(dir.join("failed.txt")) {
        return State::Failed(msg.trim().to_string());
    }
    if dir.join("checkpoints").exists() {
        State::Interrupted
    } else {
        State::Missing
    }
}

/// The sweep of database folder `dir` (its copy of the sweep file).
pub fn folder_sweep(dir: &Path) -> Result<Sweep> {
    let path = dir.join(SWEEP_FILE);
    if !path.exists() {
        return Err(DatabaseError::Refused(format!(
            "{}: not a database folder (no {SWEEP_FILE}; `database build` creates it)",
            dir.display()
        )));
    }
    Ok(Sweep::load(&path)?)
}

/// The file name of the copy of a sweep's mesh in its database folder: `mesh.stl` or `mesh.obj`
/// (the original's extension), `None` for a sweep without one.
pub fn folder_mesh(sweep: &Sweep) -> Option<PathBuf> {
    let mesh = sweep.fish.mesh.as_ref()?;
    let extension = mesh.extension().map_or_else(String::new, |e| {
        format!(".{}", e.to_string_lossy().to_ascii_lowercase())
    });
    Some(PathBuf::from(format!("mesh{extension}")))
}

/// Writes `dir`'s copy of `sweep`, read from `text`. A sweep without a mesh is kept as written; one with
/// a mesh carries it: the mesh file is copied into `dir` ([`folder_mesh`]) and the sweep is written as
/// read with `fish.mesh` naming that copy, so the folder can be moved, merged or cloned with its fish.
pub fn write_sweep_copy(dir: &Path, sweep: &Sweep, text: &str) -> Result<()> {
    let copy = dir.join(SWEEP_FILE);
    let (Some(name), Some(mesh)) = (folder_mesh(sweep), &sweep.fish.mesh) else {
        return Ok(render::write_atomic(&copy, text.as_bytes())?);
    };
    let bytes =
        std::fs::read(mesh).context(|| format!("fish.mesh {}: cannot read", mesh.display()))?;
    render::write_atomic(&dir.join(&name), &bytes)?;
    let mut stored = sweep.clone();
    stored.fish.mesh = Some(name.clone());
    let body =
        toml::to_string(&stored).map_err(|e| DatabaseError::Data(format!("{SWEEP_FILE}: {e}")))?;
    Ok(render::write_atomic(
        &copy,
        format!(
            "# The sweep of this database as it was read; its fish's surface is {} beside it.\n{body}",
            name.display()
        )
        .as_bytes(),
    )?)
}

/// `case`, an entry of `sweep`, as its folder's `case.toml` stores it: a mesh is named by its copy in
/// the database folder ([`write_sweep_copy`]), two folders up, so the entry moves with the folder.
pub fn stored_case(sweep: &Sweep, case: &SwimCase) -> SwimCase {
    let mut stored = case.clone();
    if let Some(name) = folder_mesh(sweep) {
        stored.fish.mesh = Some(Path::new("..").join("..").join(name));
    }
    stored
}

/// The JSON summary at `path` (an entry's `summary.json`).
pub fn read_summary(path: &Path) -> Result<serde_json::Value> {
    let text =
        std::fs::read_to_string(path).context(|| format!("{}: cannot read", path.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| DatabaseError::Data(format!("{}: not a summary: {e}", path.display())))
}

/// The terminal speed of a finished burst, m/s (its last whole cycle's mean).
pub fn terminal_speed(dir: &Path) -> Result<f64> {
    let path = dir.join("summary.json");
    let v = read_summary(&path)?;
    v["last_cycle_mean_speed_m_s"].as_f64().ok_or_else(|| {
        DatabaseError::Data(format!("{}: no last_cycle_mean_speed_m_s", path.display()))
    })
}

/// The coast's case: its start speed is `coast.speed_factor` × the fastest burst's terminal speed.
pub fn coast_case(sweep: &Sweep, dir: &Path) -> Result<SwimCase> {
    let mut fastest: f64 = 0.0;
    for e in sweep.entries() {
        if let Entry::Burst { .. } = e {
            let d = entry_dir(dir, e);
            if !matches!(state(&d, None), State::Done(_)) {
                return Err(DatabaseError::Refused(format!(
                    "entry coast: needs every burst finished first; {} is not",
                    e.name()
                )));
            }
            fastest = fastest.max(terminal_speed(&d)?);
        }
    }
    Ok(sweep.coast_case(sweep.coast.speed_factor * fastest))
}

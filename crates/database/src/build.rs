//! A database build: every entry of a sweep (bursts, tows, then the coast) run into
//! `DIR/cases/<entry>/`, in parallel over entries, each resumable from its checkpoints, and the
//! database assembled once all are done (the folder's layout and the entries' states: [`crate::layout`]).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::error::{DatabaseError, IoContext as _, Result};
use crate::layout::{
    CASES, Done, RunningMark, SWEEP_FILE, State, coast_case, entry_dir, host, mark_is_live,
    sha256_file, state, stored_case, write_done, write_sweep_copy,
};
use crate::series::{complete, write_series};
use cases::sweep::{Entry, Sweep};
use cases::swim_case::SwimCase;
use render::write_atomic;
use runs::Outcome;
use runs::swim_run::{SwimRun, run_case};

/// What a build tells its caller: the runs' progress and notes (a [`runs::Monitor`]; notes about
/// entries start with `database: `) and how many entries are finished.
pub trait BuildMonitor: runs::Monitor {
    /// `done` of `total` entries are finished and `running` are being run now.
    fn entries(&self, done: usize, total: usize, running: usize);
}

/// What to build, and how.
#[derive(Clone, Copy, Debug)]
pub struct BuildOptions<'a> {
    /// The sweep file.
    pub sweep: &'a Path,
    /// The database folder: created, or continued if the same sweep started it.
    pub out: &'a Path,
    /// Entries run at once (default: the number of cores); each gets cores / jobs threads.
    pub jobs: Option<usize>,
    /// Run only this entry (e.g. `burst-f10-a0.11`, `tow-03`, `coast`): one task of a job array.
    pub case: Option<&'a str>,
    /// Stop every entry after this many steps, as a killed build would (for testing resumption).
    pub stop_after: Option<u64>,
}

/// Makes `dir` a database folder of `sweep` (or checks that it already is one).
fn prepare(dir: &Path, sweep: &Sweep, text: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(DatabaseError::Refused(format!(
            "--out {}: exists and is not a directory",
            dir.display()
        )));
    }
    let copy = dir.join(SWEEP_FILE);
    if copy.exists() {
        let theirs = Sweep::load(&copy)?;
        if theirs.hash()? != sweep.hash()? {
            return Err(DatabaseError::Refused(format!(
                "--out {}: was started by a different sweep ({}); choose another directory",
                dir.display(),
                copy.display()
            )));
        }
        return Ok(());
    }
    let holds_files = dir.exists()
        && std::fs::read_dir(dir)
            .context(|| format!("cannot read {}", dir.display()))?
            .next()
            .is_some();
    if holds_files {
        return Err(DatabaseError::Refused(format!(
            "--out {}: exists, is not empty and holds no database; choose another directory",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir.join(CASES))
        .context(|| format!("cannot create {}", dir.display()))?;
    write_sweep_copy(dir, sweep, text)
}

/// Shared state of one build.
struct Build<'a> {
    dir: &'a Path,
    sweep: &'a Sweep,
    threads: usize,
    stop_after: Option<u64>,
    monitor: &'a dyn BuildMonitor,
    total: usize,
    finished: Mutex<usize>,
    running: AtomicUsize,
    failures: Mutex<Vec<String>>,
}

/// Counts an entry as running while it lives, shown on the build's progress line.
struct Running<'a> {
    build: &'a Build<'a>,
}

impl<'a> Running<'a> {
    fn start(build: &'a Build<'a>) -> Self {
        build.running.fetch_add(1, Ordering::SeqCst);
        build.show();
        Self { build }
    }
}

impl Drop for Running<'_> {
    fn drop(&mut self) {
        self.build.running.fetch_sub(1, Ordering::SeqCst);
        self.build.show();
    }
}

impl<'b> Build<'b> {
    /// Runs one entry into its folder; records done or failed. Returns whether it finished.
    fn run_entry(&'b self, entry: Entry, case: &SwimCase) -> Result<bool> {
        let name = entry.name();
        let dir = entry_dir(self.dir, entry);
        let mut current = state(&dir, Some(&case.hash()));
        if let State::Done(_) = current {
            if complete(&dir, entry, self.sweep)? {
                return Ok(true);
            }
            current = State::Corrupt("no series.csv and no samples.csv to derive it from".into());
        }
        match current {
            State::Running(who) => {
                self.log(&format!("{name}: skipped, being run by {who}"));
                return Ok(false);
            }
            State::Corrupt(why) => {
                self.log(&format!("{name}: rebuilt ({why})"));
                std::fs::remove_dir_all(&dir)
                    .context(|| format!("cannot remove {}", dir.display()))?;
            }
            _ => {}
        }
        let case_file = dir.join("case.toml");
        if case_file.exists()
            && SwimCase::load(&case_file).map(|c| c.hash()).ok() != Some(case.hash())
        {
            std::fs::remove_dir_all(&dir).context(|| format!("cannot remove {}", dir.display()))?;
        }
        std::fs::create_dir_all(&dir).context(|| format!("cannot create {}", dir.display()))?;
        let Some(_mark) = Mark::take(&dir)? else {
            self.log(&format!("{name}: skipped, being run by another build"));
            return Ok(false);
        };
        let _running = Running::start(self);
        let _ = std::fs::remove_file(dir.join("failed.txt"));
        let text = toml::to_string(&stored_case(self.sweep, case))
            .map_err(|e| DatabaseError::Data(format!("entry {name}: {e}")))?;
        write_atomic(
            &case_file,
            format!(
                "# entry {name} of database {}\n{text}",
                self.sweep.database.name
            )
            .as_bytes(),
        )?;
        let started = Instant::now();
        let label = format!("{name:<18}");
        let run = SwimRun {
            case,
            case_path: Path::new("case.toml"),
            out: &dir,
            resume: true,
            stop_after: self.stop_after,
            glide: None,
            monitor: self.monitor,
            label: &label,
        };
        let outcome = run_case(&run);
        match outcome {
            Ok(Outcome::Summary(_)) => {
                let done = Done {
                    case_hash: case.hash(),
                    summary_sha256: sha256_file(&dir.join("summary.json"))?,
                    samples_sha256: sha256_file(&dir.join("samples.csv"))?,
                    series_sha256: write_series(&dir, entry, self.sweep)?,
                    wall_s: started.elapsed().as_secs_f64(),
                    version: env!("CARGO_PKG_VERSION").into(),
                };
                write_done(&dir, &done)?;
                let mut n = self
                    .finished
                    .lock()
                    .map_err(|_| DatabaseError::Data("a build thread panicked".into()))?;
                *n += 1;
                let finished = *n;
                drop(n);
                self.show();
                self.log(&format!(
                    "{name}: done in {:.1} s ({finished}/{} entries)",
                    done.wall_s, self.total
                ));
                Ok(true)
            }
            Ok(_) => Ok(false),
            Err(e) => {
                let msg = e.to_string().replace('\n', " ");
                write_atomic(&dir.join("failed.txt"), format!("{msg}\n").as_bytes())?;
                self.log(&format!("{name}: failed: {msg}"));
                self.failures
                    .lock()
                    .map_err(|_| DatabaseError::Data("a build thread panicked".into()))?
                    .push(format!("{name}: {msg}"));
                Ok(false)
            }
        }
    }

    /// A note about an entry.
    fn log(&self, line: &str) {
        self.monitor.note(&format!("database: {line}"));
    }

    /// Tells the monitor how many entries are finished and running.
    fn show(&self) {
        let done = self.finished.lock().map_or(0, |n| *n);
        self.monitor
            .entries(done, self.total, self.running.load(Ordering::SeqCst));
    }

    /// Runs `entries` on `jobs` workers, each in its own thread pool.
    fn run_all(&'b self, entries: &[Entry], jobs: usize) -> Result<()> {
        let queue = Mutex::new(entries.iter().rev().copied().collect::<Vec<_>>());
        let worker = || -> Result<()> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .build()
                .map_err(|e| DatabaseError::Data(format!("cannot start a thread pool: {e}")))?;
            loop {
                let next = queue
                    .lock()
                    .map_err(|_| DatabaseError::Data("a build thread panicked".into()))?
                    .pop();
                let Some(entry) = next else {
                    return Ok(());
                };
                let case = self.sweep.case(entry);
                pool.install(|| self.run_entry(entry, &case))?;
            }
        };
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..jobs.max(1)).map(|_| s.spawn(worker)).collect();
            for h in handles {
                h.join()
                    .map_err(|_| DatabaseError::Data("a build thread panicked".into()))??;
            }
            Ok(())
        })
    }
}

/// The running mark of an entry, removed when dropped.
struct Mark {
    path: PathBuf,
}

impl Mark {
    /// Takes the entry in `dir` for this process; `None` if a live process holds it.
    fn take(dir: &Path) -> Result<Option<Self>> {
        let path = dir.join("running.json");
        let body = serde_json::to_string(&RunningMark {
            pid: std::process::id(),
            host: host(),
        })
        .map_err(|e| DatabaseError::Data(format!("running.json: {e}")))?;
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write as _;
                    f.write_all(body.as_bytes())
                        .context(|| format!("{}: cannot write", path.display()))?;
                    return Ok(Some(Self { path }));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    if mark_is_live(&path).is_some() {
                        return Ok(None);
                    }
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(DatabaseError::Refused(format!(
                        "{}: cannot create: {e}",
                        path.display()
                    )));
                }
            }
        }
        Ok(None)
    }
}

impl Drop for Mark {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Builds the database of a sweep (or one entry of it): `Some` with the summary of the assembled
/// database once every entry is done, `None` when entries are left (a single entry, or runs stopped
/// early); an error lists the entries that failed.
pub fn build(args: &BuildOptions, monitor: &dyn BuildMonitor) -> Result<Option<serde_json::Value>> {
    let (sweep, text) = Sweep::read(args.sweep)?;
    if args.jobs == Some(0) {
        return Err(DatabaseError::Refused(
            "--jobs: 0 is not allowed; expected at least 1 entry at a time".into(),
        ));
    }
    let only = args.case.map(|n| sweep.entry(n)).transpose()?;
    prepare(args.out, &sweep, &text)?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = args.jobs.unwrap_or(cores);
    let entries = sweep.entries();
    let done_now = entries
        .iter()
        .filter(|&&e| matches!(state(&entry_dir(args.out, e), None), State::Done(_)))
        .count();
    let b = Build {
        dir: args.out,
        sweep: &sweep,
        threads: (cores / jobs.min(entries.len()).max(1)).max(1),
        stop_after: args.stop_after,
        monitor,
        total: entries.len(),
        finished: Mutex::new(done_now),
        running: AtomicUsize::new(0),
        failures: Mutex::new(Vec::new()),
    };
    b.show();
    match only {
        Some(Entry::Coast) => {
            let case = coast_case(&sweep, args.out)?;
            b.run_entry(Entry::Coast, &case)?;
        }
        Some(e) => b.run_all(&[e], 1)?,
        None => {
            let first: Vec<Entry> = entries
                .iter()
                .copied()
                .filter(|e| *e != Entry::Coast)
                .collect();
            b.run_all(&first, jobs)?;
            if let Ok(case) = coast_case(&sweep, args.out) {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(cores)
                    .build()
                    .map_err(|e| DatabaseError::Data(format!("cannot start a thread pool: {e}")))?;
                pool.install(|| b.run_entry(Entry::Coast, &case))?;
            }
        }
    }
    let failures = b
        .failures
        .into_inner()
        .map_err(|_| DatabaseError::Data("a build thread panicked".into()))?;
    if !failures.is_empty() {
        return Err(DatabaseError::Unfinished(format!(
            "{} entr{} failed (see `database status {}`): {}",
            failures.len(),
            if failures.len() == 1 { "y" } else { "ies" },
            args.out.display(),
            failures.join("; ")
        )));
    }
    let left: Vec<String> = entries
        .iter()
        .filter(|&&e| !matches!(state(&entry_dir(args.out, e), None), State::Done(_)))
        .map(Entry::name)
        .collect();
    if left.is_empty() {
        return Ok(Some(crate::assemble::assemble(&sweep, args.out)?));
    }
    if only.is_none() && args.stop_after.is_none() {
        return Err(DatabaseError::Unfinished(format!(
            "{} entries are not finished ({}); run the build again",
            left.len(),
            left.join(", ")
        )));
    }
    Ok(None)
}

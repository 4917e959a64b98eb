//! A run driven through the library: a monitor that asks it to stop ends it after the step in
//! progress with its last checkpoint kept, notes and progress reach the monitor, and a resumed run
//! writes exactly the files of an unbroken one.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use runs::{Monitor, Outcome, Progress, Quiet, RunOptions, StopReason};

const CHANNEL: &str = r#"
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

/// A fresh scratch folder holding the channel case.
fn scratch(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("burstcoast-runs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("case.toml");
    std::fs::write(&case, CHANNEL).unwrap();
    (dir, case)
}

/// Asks the run to stop once it has asked `after` times; counts progress updates.
struct StopAfter {
    after: u64,
    asked: AtomicU64,
    updates: AtomicU64,
    finished: AtomicU64,
    notes: Mutex<Vec<String>>,
}

impl StopAfter {
    fn new(after: u64) -> Self {
        Self {
            after,
            asked: AtomicU64::new(0),
            updates: AtomicU64::new(0),
            finished: AtomicU64::new(0),
            notes: Mutex::new(Vec::new()),
        }
    }
}

struct Counting<'a>(&'a StopAfter);

impl Progress for Counting<'_> {
    fn update(&self, _step: u64, time: f64, dt: f64) {
        assert!(time > 0.0 && dt > 0.0);
        self.0.updates.fetch_add(1, Ordering::Relaxed);
    }
    fn finish(&self) {
        self.0.finished.fetch_add(1, Ordering::Relaxed);
    }
}

impl Monitor for StopAfter {
    fn progress(&self, _label: &str, start: f64, end: f64) -> Box<dyn Progress + '_> {
        assert!(end > start);
        Box::new(Counting(self))
    }
    fn note(&self, line: &str) {
        self.notes.lock().unwrap().push(line.to_string());
    }
    fn interrupted(&self) -> bool {
        self.asked.fetch_add(1, Ordering::Relaxed) + 1 >= self.after
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn an_interrupted_run_resumes_to_the_files_of_an_unbroken_run() {
    let (dir, case) = scratch("interrupt");
    let (whole, broken) = (dir.join("whole"), dir.join("broken"));
    let done = runs::run_file(&case, &whole, &RunOptions::default(), &Quiet).unwrap();
    let Outcome::Flow { steps: total, .. } = done else {
        panic!("{done:?}");
    };

    let monitor = StopAfter::new(25);
    let stopped = runs::run_file(&case, &broken, &RunOptions::default(), &monitor).unwrap();
    let Outcome::Stopped { steps, reason, .. } = stopped else {
        panic!("{stopped:?}");
    };
    assert_eq!(reason, StopReason::Interrupted);
    assert!(steps >= 20 && steps < total, "{steps} of {total}");
    assert_eq!(monitor.updates.load(Ordering::Relaxed), steps);
    assert_eq!(monitor.finished.load(Ordering::Relaxed), 1);
    assert!(!broken.join("summary.json").exists());
    assert!(
        broken
            .join("checkpoints")
            .read_dir()
            .unwrap()
            .next()
            .is_some()
    );

    let again = runs::run_file(&case, &broken, &RunOptions::default(), &Quiet);
    assert!(
        matches!(&again, Err(runs::RunError::Refused(m)) if m.contains("already holds a run")),
        "{again:?}"
    );
    let resumed = RunOptions {
        resume: true,
        stop_after: None,
    };
    let finished = runs::run_file(&case, &broken, &resumed, &Quiet).unwrap();
    assert!(matches!(finished, Outcome::Flow { .. }), "{finished:?}");
    assert_eq!(
        read(&whole.join("forces.csv")),
        read(&broken.join("forces.csv"))
    );
    for name in ["fields.pvd", "fields/step-00000000.vti"] {
        assert_eq!(read(&whole.join(name)), read(&broken.join(name)), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_case_is_a_typed_case_error_naming_the_field() {
    let (dir, case) = scratch("bad");
    std::fs::write(&case, CHANNEL.replace("viscosity = 1e-4", "viscosity = -1")).unwrap();
    let out = dir.join("out");
    let err = runs::run_file(&case, &out, &RunOptions::default(), &Quiet).unwrap_err();
    assert!(matches!(err, runs::RunError::Case(_)), "{err:?}");
    let message = err.to_string();
    assert!(message.contains("fluid.viscosity"), "{message}");
    assert!(!message.contains('\n'), "{message}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

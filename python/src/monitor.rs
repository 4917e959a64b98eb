//! The monitor of a run started from Python: no progress display, notes kept for the caller, and
//! Ctrl-C (Python's signal handlers) checked a few times a second.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pyo3::prelude::*;

/// How often the run asks Python whether a signal arrived.
const SIGNAL_INTERVAL: Duration = Duration::from_millis(200);

/// Keeps the run's notes and stops it when Python has a pending signal (Ctrl-C).
pub struct Signals {
    /// The notes so far.
    notes: Mutex<Vec<String>>,
    /// When signals were last checked.
    checked: Mutex<Instant>,
    /// Whether a signal asked the run to stop.
    stop: AtomicBool,
}

impl Default for Signals {
    fn default() -> Self {
        Self {
            notes: Mutex::new(Vec::new()),
            checked: Mutex::new(Instant::now()),
            stop: AtomicBool::new(false),
        }
    }
}

impl Signals {
    /// The notes the run made, in order.
    pub fn notes(&self) -> Vec<String> {
        self.notes.lock().map(|n| n.clone()).unwrap_or_default()
    }
}

/// A progress display that shows nothing.
struct Silent;

impl runs::Progress for Silent {
    fn update(&self, _step: u64, _time: f64, _dt: f64) {}
    fn finish(&self) {}
}

impl runs::Monitor for Signals {
    fn progress(&self, _label: &str, _start: f64, _end: f64) -> Box<dyn runs::Progress + '_> {
        Box::new(Silent)
    }

    fn note(&self, line: &str) {
        if let Ok(mut notes) = self.notes.lock() {
            notes.push(line.to_string());
        }
    }

    fn interrupted(&self) -> bool {
        if self.stop.load(Ordering::Relaxed) {
            return true;
        }
        let due = self.checked.lock().is_ok_and(|mut last| {
            let due = last.elapsed() >= SIGNAL_INTERVAL;
            if due {
                *last = Instant::now();
            }
            due
        });
        if due && Python::attach(|py| py.check_signals().is_err()) {
            self.stop.store(true, Ordering::Relaxed);
        }
        self.stop.load(Ordering::Relaxed)
    }
}

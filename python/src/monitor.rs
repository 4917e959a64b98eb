//! The monitor of a run started from Python: no progress display, notes kept for the caller, and a
//! few times a second, Python's pending signals (Ctrl-C; main thread only) and an optional cancel
//! event checked.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use pyo3::prelude::*;

/// How often the run asks Python whether to stop.
const CHECK_INTERVAL: Duration = Duration::from_millis(200);

/// Why a run was asked to stop.
pub enum Stop {
    /// A signal handler raised this exception (KeyboardInterrupt for Ctrl-C).
    Signal(PyErr),
    /// The cancel event was set.
    Cancelled,
    /// The interpreter is shutting down.
    Finalizing,
}

/// Keeps the run's notes and stops it on a signal or a set cancel event.
pub struct Watch {
    /// Whether the run was started from the main thread (only there do signal handlers run).
    signals: bool,
    /// An object with `is_set()` (a `threading.Event`) that asks the run to stop.
    cancel: Option<Py<PyAny>>,
    /// The notes so far.
    notes: Mutex<Vec<String>>,
    /// When Python was last asked.
    checked: Mutex<Instant>,
    /// Whether the run must stop.
    stopping: AtomicBool,
    /// Why it must stop.
    stop: Mutex<Option<Stop>>,
}

/// The guarded value, poisoned or not (a panic elsewhere must not silence the run's notes).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Watch {
    /// A monitor that checks signals when `signals` and the `cancel` event when given.
    pub fn new(signals: bool, cancel: Option<Py<PyAny>>) -> Self {
        Self {
            signals,
            cancel,
            notes: Mutex::new(Vec::new()),
            checked: Mutex::new(Instant::now()),
            stopping: AtomicBool::new(false),
            stop: Mutex::new(None),
        }
    }

    /// The notes the run made, in order.
    pub fn notes(&self) -> Vec<String> {
        lock(&self.notes).clone()
    }

    /// Why the run was asked to stop, if it was.
    pub fn take_stop(&self) -> Option<Stop> {
        lock(&self.stop).take()
    }

    /// Asks Python whether the run must stop.
    fn ask(&self) -> Option<Stop> {
        let asked = Python::try_attach(|py| {
            if self.signals
                && let Err(e) = py.check_signals()
            {
                return Some(Stop::Signal(e));
            }
            let cancel = self.cancel.as_ref()?;
            match cancel.bind(py).call_method0("is_set") {
                Ok(set) if set.is_truthy().unwrap_or(true) => Some(Stop::Cancelled),
                Ok(_) => None,
                Err(e) => Some(Stop::Signal(e)),
            }
        });
        asked.unwrap_or(Some(Stop::Finalizing))
    }
}

/// A progress display that shows nothing.
struct Silent;

impl runs::Progress for Silent {
    fn update(&self, _step: u64, _time: f64, _dt: f64) {}
    fn finish(&self) {}
}

impl runs::Monitor for Watch {
    fn progress(&self, _label: &str, _start: f64, _end: f64) -> Box<dyn runs::Progress + '_> {
        Box::new(Silent)
    }

    fn note(&self, line: &str) {
        lock(&self.notes).push(line.to_string());
    }

    fn interrupted(&self) -> bool {
        if self.stopping.load(Ordering::Relaxed) {
            return true;
        }
        if !self.signals && self.cancel.is_none() {
            return false;
        }
        {
            let mut last = lock(&self.checked);
            if last.elapsed() < CHECK_INTERVAL {
                return false;
            }
            *last = Instant::now();
        }
        if let Some(stop) = self.ask() {
            *lock(&self.stop) = Some(stop);
            self.stopping.store(true, Ordering::Relaxed);
        }
        self.stopping.load(Ordering::Relaxed)
    }
}

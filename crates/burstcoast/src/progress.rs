//! The run's progress bar: step, simulated time and an estimate of the wall time left.
//!
//! Drawn on standard error only when that is a terminal, so logs and pipes stay clean.

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::io::IsTerminal as _;

/// Resolution of the bar: its length in ticks.
const TICKS: u64 = 10_000;

/// Progress through simulated time towards an end time.
pub struct Progress {
    bar: ProgressBar,
    end: f64,
}

impl Progress {
    /// A bar from simulated time `start` to `end` (s), hidden when standard error is no terminal.
    pub fn new(start: f64, end: f64) -> Self {
        Self::in_group(None, "", start, end)
    }

    /// A bar labelled `label` inside `group` (one line of a multi-bar display, e.g. one case of a
    /// database build), or standalone when `group` is `None`.
    pub fn in_group(group: Option<&MultiProgress>, label: &str, start: f64, end: f64) -> Self {
        let bar = if !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else if let Some(g) = group {
            g.add(ProgressBar::new(TICKS))
        } else {
            ProgressBar::new(TICKS)
        };
        let template = format!(
            "{label}{}[{{elapsed_precise}}] {{wide_bar}} {{percent:>3}}% {{msg}} · ETA {{eta}}",
            if label.is_empty() { "" } else { " " }
        );
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style);
        }
        let p = Self { bar, end };
        p.bar.set_position(p.ticks(start));
        p.bar.reset_eta();
        p
    }

    fn ticks(&self, t: f64) -> u64 {
        ((t / self.end).clamp(0.0, 1.0) * TICKS as f64) as u64
    }

    /// Shows the state after a step: step number, simulated time and the last Δt (s).
    pub fn update(&self, step: u64, time: f64, dt: f64) {
        self.bar.set_position(self.ticks(time));
        self.bar.set_message(format!(
            "step {step} · t {time:.4}/{:.4} s · Δt {dt:.1e} s",
            self.end
        ));
    }

    /// Removes the bar (before the final message is printed).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

//! Runs of burstcoast case files into an output folder, with everything a run writes: a flow case
//! ([`flow_run`]: `forces.csv`, VTK snapshots, checkpoints, `summary.json`) or a swimming case
//! ([`swim_run`]: `samples.csv`, `summary.json`, the Fig. 4 plots, vorticity pictures and a GIF, VTK
//! fields, checkpoints), or a tow sweep. A killed run continues from its last checkpoint and writes
//! exactly what an unbroken run would have. Progress, notes and interruptions go through a
//! [`Monitor`]. Formats: `docs/OUTPUTS.md`.

pub mod bench;
pub mod checkpoint;
pub mod error;
pub mod flow_run;
pub mod forces_log;
pub mod gait_outputs;
pub mod monitor;
pub mod swim_outputs;
pub mod swim_run;

use std::path::{Path, PathBuf};

pub use error::{Result, RunError};
pub use monitor::{Monitor, Progress, Quiet};

/// How to run a case.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Continue the run in the output folder from its last good checkpoint (or from the start if it
    /// has none); without it, a folder that holds a run is refused.
    pub resume: bool,
    /// Stop after this many steps without a final checkpoint or summary, as a killed run would
    /// (for testing resumes).
    pub stop_after: Option<u64>,
}

/// Why a run stopped before its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// [`RunOptions::stop_after`] steps were taken.
    StepLimit,
    /// The [`Monitor`] asked the run to stop.
    Interrupted,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A flow case reached its end time.
    Flow {
        /// Steps taken by this call.
        steps: u64,
        /// Simulated time reached, s.
        time: f64,
        /// Wall time of this call, s.
        wall: f64,
        /// The output folder.
        out: PathBuf,
        /// The content of `summary.json`.
        summary: serde_json::Value,
    },
    /// A swimming case reached its end (the content of `summary.json`), or a tow sweep finished (the
    /// content of `glide_fit.json`).
    Summary(serde_json::Value),
    /// The run stopped before its end; it can be resumed.
    Stopped {
        /// Steps taken by this call.
        steps: u64,
        /// Simulated time reached, s.
        time: f64,
        /// Why.
        reason: StopReason,
    },
}

/// Runs the case file at `case` (a flow case, or a swimming case when it has a `[fish]` table) into
/// the folder `out`.
pub fn run_file(
    case: &Path,
    out: &Path,
    options: &RunOptions,
    monitor: &dyn Monitor,
) -> Result<Outcome> {
    if let Ok(text) = std::fs::read_to_string(case)
        && cases::SwimCase::is_swimming(&text)
    {
        let swim = cases::SwimCase::load(case)?;
        return swim_run::run(&swim, case, out, options, monitor);
    }
    let flow = cases::Case::load(case)?;
    flow_run::run(flow, case, out, options, monitor)
}

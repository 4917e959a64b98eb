//! Typed errors of the flow solver.

use thiserror::Error;

/// What can go wrong in setting up or advancing a flow.
#[derive(Debug, Error)]
pub enum FlowError {
    /// A configuration value is outside what the solver accepts.
    #[error("{field}: {value} is not allowed; expected {allowed}")]
    Invalid {
        /// Dotted name of the offending field, as in the case file.
        field: String,
        /// What the field accepts.
        allowed: String,
        /// The value given.
        value: String,
    },
    /// The solution stopped being finite or exceeded the stability bound.
    #[error("the flow diverged at step {step}, t = {time:.6e}: {what} at x = {position:?}")]
    Diverged {
        /// Step number at which it was detected.
        step: u64,
        /// Simulated time at that step.
        time: f64,
        /// What was found (NaN velocity, CFL blow-up, ...).
        what: String,
        /// Position of the worst cell.
        position: Vec<f64>,
    },
    /// A pressure solve stopped at its V-cycle cap with the divergence above the tolerance, and
    /// the settings say a step must not go on with an unconverged pressure
    /// ([`crate::simulation::Unconverged::Fail`]).
    #[error(
        "numerics.pressure_tolerance: the pressure solve of stage {stage} of step {step} (t = {time:.6e}) stopped after {cycles} V-cycles at a divergence of {divergence:.3e}, above the tolerance {tolerance:.3e}; raise the tolerance, or set numerics.pressure_unconverged = \"warn\" to go on and count such solves"
    )]
    Unconverged {
        /// The step that was being taken (1 for the first).
        step: u64,
        /// Simulated time at its start.
        time: f64,
        /// Which projection of the step: 1 (predictor) or 2 (corrector).
        stage: usize,
        /// V-cycles performed.
        cycles: usize,
        /// The dimensionless divergence `max|∇·u| h / U` left after the solve.
        divergence: f64,
        /// The tolerance on it.
        tolerance: f64,
    },
    /// The grid needs more memory than the machine has available.
    #[error(
        "grid.cells: {cells} needs about {needed_gib:.1} GiB of memory for the flow fields and the pressure solver, and {available_gib:.1} GiB are available"
    )]
    OutOfMemory {
        /// The cells per direction, as text.
        cells: String,
        /// Estimated bytes the simulation needs, in GiB.
        needed_gib: f64,
        /// Bytes available, in GiB.
        available_gib: f64,
    },
    /// A body is not inside the domain clear of its sides by the kernel width (at set-up, or because
    /// it moved there), or its bounds are not finite; periodic sides count too, since a body that
    /// crossed one would lose the part beyond it.
    #[error(
        "bodies[{body}]: at step {step}, t = {time:.6e}, its extent {extent} in {axis} is not inside the {region} [{low}, {high}] clear of its sides by the kernel width (a body may not leave the box nor cross a periodic side)"
    )]
    BodyOutside {
        /// Index of the body.
        body: usize,
        /// Steps taken when it was found outside.
        step: u64,
        /// Simulated time.
        time: f64,
        /// The axis (x, y or z).
        axis: String,
        /// The body's extent along it, as text.
        extent: String,
        /// Low end of the domain along it.
        low: f64,
        /// High end.
        high: f64,
        /// What it must lie in: the domain, or the finest refined box.
        region: &'static str,
    },
}

impl FlowError {
    /// An [`FlowError::Invalid`] for a numeric value.
    pub fn invalid(field: &str, allowed: &str, value: f64) -> Self {
        Self::Invalid {
            field: field.to_string(),
            allowed: allowed.to_string(),
            value: format!("{value}"),
        }
    }

    /// An [`FlowError::Invalid`] for a value shown as text.
    pub fn invalid_text(field: &str, allowed: &str, value: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.to_string(),
            allowed: allowed.to_string(),
            value: value.into(),
        }
    }
}

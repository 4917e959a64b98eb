//! Typed errors of the swimmer crate.

use thiserror::Error;

/// What can go wrong in building a fish: a parameter outside the range the model accepts.
#[derive(Debug, Error)]
pub enum SwimmerError {
    /// A configuration value is outside what the model accepts.
    #[error("{field}: {value} is not allowed; expected {allowed}")]
    Invalid {
        /// Dotted name of the offending field, as in a case file (e.g. `kinematics.alpha`).
        field: String,
        /// What the field accepts.
        allowed: String,
        /// The value given.
        value: f64,
    },
    /// A fish that has swum towards a side of its window needs refined boxes beyond it.
    #[error(
        "window: at t = {time:.4} s the fish (centroid at x = {x:.3} L, y = {y:.3} L in the window, heading {heading:.3} rad) needs refined boxes the window cannot hold; widen it (window.half_height, window.ahead, window.behind, in 3D window.half_depth): {reason}"
    )]
    BoxesOutsideWindow {
        /// Simulated time, s.
        time: f64,
        /// Centroid in the window, body lengths.
        x: f64,
        /// Centroid in the window, body lengths.
        y: f64,
        /// Heading, rad.
        heading: f64,
        /// What the boxes could not do.
        reason: String,
    },
    /// The flow solver refused the set-up or failed (e.g. diverged).
    #[error(transparent)]
    Flow(#[from] flow::FlowError),
}

impl SwimmerError {
    /// An [`SwimmerError::Invalid`] for `field` holding `value` where `allowed` was expected.
    pub fn invalid(field: &str, allowed: &str, value: f64) -> Self {
        Self::Invalid {
            field: field.to_string(),
            allowed: allowed.to_string(),
            value,
        }
    }
}

/// `Ok(())` when `ok` holds, otherwise the [`SwimmerError::Invalid`] for `field`.
pub(crate) fn require(
    ok: bool,
    field: &str,
    allowed: &str,
    value: f64,
) -> Result<(), SwimmerError> {
    if ok {
        Ok(())
    } else {
        Err(SwimmerError::invalid(field, allowed, value))
    }
}

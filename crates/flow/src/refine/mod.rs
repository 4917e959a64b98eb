//! Local refinement: nested levels of cells half the size of their parent's, placed around the
//! bodies, and the composite-grid operators that couple them conservatively (docs/METHOD.md,
//! "Refinement").

pub mod coarse_fine;
pub mod composite_poisson;
pub mod faces;
pub mod hierarchy;
pub(crate) mod levels;
pub mod reflux;
pub(crate) mod regrid;

pub use composite_poisson::CompositePoisson;
pub use hierarchy::{Hierarchy, MARGIN, Placement};

//! Incompressible Navier–Stokes solver on a uniform staggered (MAC) grid, written once for 2D and 3D.
//!
//! The dimension is the const parameter `D` of every type: the same kernels serve `D = 2` and `D = 3`.
//! Bodies enter through the [`body::Body`] trait (signed distance + velocity) and are blended into
//! the flow by the boundary data immersion method (BDIM); see `docs/METHOD.md` for the numerics.

// Stencil code indexes several arrays by the same direction `d in 0..D`; iterator rewrites of those
// loops obscure the mathematics without making them safer.
#![allow(clippy::needless_range_loop)]

pub mod bdim;
pub mod body;
pub mod boundary;
pub mod error;
pub mod forces;
pub mod grid;
pub mod interpolate;
pub mod kernels;
pub mod memory;
pub mod momentum;
pub mod multigrid;
pub mod refine;
pub mod rigid;
pub mod sample;
pub mod simulation;
pub mod validation;

pub use body::{Ball, Body, Translation};
pub use boundary::{Boundaries, Inflow, Side};
pub use error::FlowError;
pub use grid::Grid;
pub use rigid::{Freedom, RigidVelocity};
pub use simulation::{FlowSettings, Simulation, StepStats, Unconverged};

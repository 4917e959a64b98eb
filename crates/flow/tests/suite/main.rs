//! The flow solver's integration tests, one binary (the solver's generic kernels are compiled once
//! for all of them).

mod edge_flux_forces;
mod failures;
mod free_body;
mod free_ellipsoid;
mod immersed_couette;
mod multigrid;
mod refinement;
mod solver;
mod surface_traction;

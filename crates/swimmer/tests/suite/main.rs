//! The swimmer's integration tests, one binary (the solver's generic kernels are compiled once for
//! all of them).

mod coast_power;
mod conservation;
mod controller;
mod fish;
mod fish3d;
mod window;

//! The command line's integration tests, one binary.

mod cli;
mod common;
mod database_cli;
mod fit_cli;
mod gait_cli;
mod report_cli;
mod run_errors;
mod run_outputs;
mod swim_3d_cli;
mod swim_cli;
mod synthetic;

//! `burstcoast database`: build a burst database from our own simulations (resumable, parallel over
//! cases), report its state, write SLURM job arrays, merge partial builds, and fit the paper's
//! Fig. 5 laws to it.

use anyhow::Result;
use clap::{Args, Subcommand};

/// Build, inspect, distribute and fit a database of burst, coast and tow simulations.
#[derive(Args)]
pub struct DatabaseArgs {
    #[command(subcommand)]
    command: DatabaseCommand,
}

#[derive(Subcommand)]
enum DatabaseCommand {
    /// Fit the paper's Fig. 5 laws to a database with burst time series; CSV, JSON and plots.
    Fit(crate::fit_cmd::FitArgs),
}

/// Runs a `database` subcommand.
pub fn run(args: DatabaseArgs) -> Result<()> {
    match args.command {
        DatabaseCommand::Fit(a) => crate::fit_cmd::run(&a),
    }
}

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
    /// Run every burst, tow and the coast of a sweep (resumable, parallel) and assemble the database.
    Build(crate::database_build::BuildArgs),
    /// List which entries of a database folder are done, running, failed, interrupted or missing.
    Status(crate::database_build::StatusArgs),
    /// Write a SLURM job array that builds the database one entry per task.
    Jobs(crate::database_jobs::JobsArgs),
    /// Join database folders of one sweep (partial builds) into one.
    Merge(crate::database_jobs::MergeArgs),
    /// Fit the paper's Fig. 5 laws to a database with burst time series; CSV, JSON and plots.
    Fit(crate::fit_cmd::FitArgs),
}

/// Runs a `database` subcommand.
pub fn run(args: DatabaseArgs) -> Result<()> {
    match args.command {
        DatabaseCommand::Build(a) => crate::database_build::build(&a),
        DatabaseCommand::Status(a) => crate::database_build::status(&a),
        DatabaseCommand::Jobs(a) => crate::database_jobs::jobs(&a),
        DatabaseCommand::Merge(a) => crate::database_jobs::merge(&a),
        DatabaseCommand::Fit(a) => crate::fit_cmd::run(&a),
    }
}

//! `burstcoast`: the command line over the project's libraries (`runs`, `database`, `reports`,
//! `flow`'s validation cases): argument parsing, progress bars and printing.

mod bench_cmd;
mod database_cmd;
mod fish_mesh_cmd;
mod gait_cmd;
mod progress;
mod run_cmd;
mod validate_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Simulate self-propelled undulating swimmers and optimise burst-and-coast gaits.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The top-level commands.
#[derive(Subcommand)]
enum Command {
    /// Run a case file: forces, fields, checkpoints and a summary into an output directory.
    Run(run_cmd::RunArgs),
    /// Run a built-in validation case against its published reference.
    Validate(validate_cmd::ValidateArgs),
    /// Measure the solver's cost in ns per cell per time step.
    Bench(bench_cmd::BenchArgs),
    /// Burst-and-coast and continuous gait optimisation from a database of bursts and a coast.
    Gait(gait_cmd::GaitArgs),
    /// Build, inspect, distribute and fit a database of our own burst, coast and tow simulations.
    Database(database_cmd::DatabaseArgs),
    /// Write the built-in 3D fish's straight body as a closed STL surface (to start a fish of one's own from).
    FishMesh(fish_mesh_cmd::FishMeshArgs),
    /// One self-contained HTML page of a database: contents, Fig. 4 panels, Fig. 5 fits, Figs. 6–7 gaits.
    Report(reports::page::ReportArgs),
}

/// Runs the command. Exit status: 0 success, 1 a validation check failed, 2 an error (printed as one
/// line, its causes joined by `: `).
fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Run(args) => run_cmd::run(&args).map(|()| true),
        Command::Validate(args) => validate_cmd::run(args),
        Command::Bench(args) => bench_cmd::run(args).map(|()| true),
        Command::Gait(args) => gait_cmd::run(args).map(|()| true),
        Command::Database(args) => database_cmd::run(args).map(|()| true),
        Command::FishMesh(args) => fish_mesh_cmd::run(&args).map(|()| true),
        Command::Report(args) => reports::page::run(&args)
            .map(|said| print_said(&said))
            .map_err(Into::into),
    };
    match outcome {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(2)
        }
    }
}

/// Prints what a command said: its notes on standard error, its results on standard output.
/// Returns `true` (the command succeeded).
fn print_said(said: &reports::Said) -> bool {
    eprint!("{}", said.stderr);
    print!("{}", said.stdout);
    true
}

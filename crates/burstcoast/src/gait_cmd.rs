//! `burstcoast gait`: the library's gait commands (optimise, speed, assemble, continuous, export) and
//! `gait swim`, which runs the optimal gaits in the solver with progress bars.

use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Gait assembly and optimisation from a database of bursts and a coast, and the optimal gaits swum.
#[derive(Args)]
pub struct GaitArgs {
    #[command(subcommand)]
    command: GaitSub,
}

#[derive(Subcommand)]
enum GaitSub {
    #[command(flatten)]
    Library(Box<reports::gait_command::GaitCommand>),
    /// Swim each speed's optimal burst-and-coast gait in the solver (closed loop, the database's own
    /// fish and numerics) and compare it with the assembled gait: the assembly error.
    Swim(SwimArgs),
}

/// Arguments of `gait swim`.
#[derive(Args)]
struct SwimArgs {
    /// Database folder built by `database build` (it holds the sweep.toml the runs use).
    #[arg(long)]
    database: PathBuf,
    /// Target mean speeds, L/s, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    speeds: Vec<f64>,
    /// Output folder: one resumable entry per speed, comparison.json/csv and the velocity figures.
    #[arg(long)]
    out: PathBuf,
    /// Bouts swum after the first burst from rest and its coast; the last one is compared.
    #[arg(long, default_value_t = 3)]
    bouts: usize,
    /// Optimiser of the gaits.
    #[arg(long, value_enum, default_value = "scan")]
    method: reports::gait_files::MethodArg,
    /// Speeds run at once (default: the number of cores); each gets cores / jobs threads.
    #[arg(long)]
    jobs: Option<usize>,
    /// Stop every run after this many steps, as a killed one would (for testing resumption).
    #[arg(long, value_name = "STEPS", hide = true)]
    stop_after: Option<u64>,
}

/// Runs a `gait` subcommand.
pub fn run(args: GaitArgs) -> Result<()> {
    match args.command {
        GaitSub::Library(command) => {
            crate::print_said(&reports::gait_command::run(*command)?);
        }
        GaitSub::Swim(a) => {
            let monitor = crate::progress::Terminal::new();
            let options = database::gait_swim::SwimOptions {
                database: &a.database,
                speeds: &a.speeds,
                out: &a.out,
                jobs: a.jobs,
                bouts: a.bouts,
                method: a.method.method(),
                stop_after: a.stop_after,
            };
            match database::gait_swim::swim(&options, &monitor)? {
                Some(comparison) => println!("{}", serde_json::to_string(&comparison)?),
                None => eprintln!(
                    "gait swim: runs stopped before their end; run the same command again to continue"
                ),
            }
        }
    }
    Ok(())
}

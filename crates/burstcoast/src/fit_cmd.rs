//! `burstcoast database fit`: the paper's Fig. 5 fits on a database's burst time series.

use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `database fit`.
#[derive(Args)]
pub struct FitArgs {
    /// Database folder (manifest.json with a burst_series table).
    pub database: PathBuf,
    /// Output folder (default: DATABASE/fit).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Fits and writes the Fig. 5 analogues.
pub fn run(args: &FitArgs) -> Result<()> {
    bail!("database fit {}: not built yet", args.database.display())
}

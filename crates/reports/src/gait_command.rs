//! The `burstcoast gait` subcommands and their dispatch: optimise, the cruising speed, assemble one
//! gait, the continuous optimum, export a database.

use crate::error::{Result, Said};

/// The `gait` subcommands.
#[cfg_attr(feature = "cli", derive(clap::Subcommand))]
pub enum GaitCommand {
    /// Cheapest and worst burst-and-coast gaits and the cheapest continuous gait at each target speed.
    Optimize(crate::gait_files::OptimizeArgs),
    /// Optimal gaits over a range of mean speeds: the speed of least (metabolic) cost of transport for each
    /// gait type and where burst-and-coast is cheaper.
    Speed(crate::speed::SpeedArgs),
    /// Assemble one burst-and-coast gait and write its time series and figures.
    Assemble(crate::gait_files::AssembleArgs),
    /// Cheapest continuous gait (paper Eq. 12) at each target speed.
    Continuous(crate::gait_files::ContinuousArgs),
    /// Write a database (e.g. the built-in `paper`) as manifest and CSV tables, a template to edit.
    Export(crate::gait_files::ExportArgs),
}

/// Runs `burstcoast gait …`.
pub fn run(command: GaitCommand) -> Result<Said> {
    match command {
        GaitCommand::Optimize(a) => crate::gait_files::optimize(a),
        GaitCommand::Speed(a) => crate::speed::run(a),
        GaitCommand::Assemble(a) => crate::gait_files::assemble(a),
        GaitCommand::Continuous(a) => crate::gait_files::continuous(a),
        GaitCommand::Export(a) => crate::gait_files::export(a),
    }
}

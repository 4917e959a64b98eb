//! The case and sweep files of burstcoast, parsed strictly (unknown keys refused) and checked in full
//! before anything runs: flow cases ([`flow_case`]), swimming cases ([`swim_case`], a `[fish]` table
//! marks one) and database sweeps ([`sweep`]), with their conversion to the `flow` and `swimmer`
//! set-ups. SI units at every key; the layouts are in `docs/OUTPUTS.md` and `docs/DATABASE.md`.

pub mod error;
pub mod flow_case;
pub mod mesh_file;
pub mod sweep;
pub mod swim_case;
mod toml_text;

pub use error::{CaseError, Result};
pub use flow_case::Case;
pub use sweep::{Entry, Sweep};
pub use swim_case::SwimCase;

//! The database pipeline of burstcoast: a sweep's 40 bursts, tows and coast run in parallel into a
//! database folder, each entry resumable from its checkpoints and checked by checksums before it is
//! read ([`build`], [`layout`], [`status`]), each keeping the small series the assembly reads
//! ([`series`]); SLURM job arrays and merges of partial builds ([`jobs`]);
//! and the assembly of the finished entries into the gait database of `docs/DATABASE.md`
//! ([`assemble`]).

pub mod assemble;
pub mod build;
pub mod error;
pub mod gait_swim;
pub mod jobs;
pub mod layout;
pub mod series;
pub mod status;

pub use build::{BuildMonitor, BuildOptions, build};
pub use error::{DatabaseError, Result};
pub use status::{Status, status};

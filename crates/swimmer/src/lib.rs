//! A self-propelled carangiform fish on top of the `flow` solver (paper Sec. II, the direct method).
//!
//! Lengths in the kinematics are in body lengths and times in seconds unless a name says otherwise;
//! the swimming run works in SI (metres, seconds, kilograms per unit depth in 2D).

pub mod controller;
pub mod error;
pub mod filter;
pub mod fish;
pub mod glide;
pub mod kinematics;
pub mod mesh_body;
pub mod profile;
mod quadrature;
pub mod section;
pub mod series;
pub mod swim;

pub use controller::{Bout, Ended, GaitController, GaitRule, Phase, Reading, SpeedEstimate};
pub use error::SwimmerError;
pub use fish::{Deformation, Fish, FishShape, MaterialPoint, Pose};
pub use kinematics::{Envelope, Midline, MidlinePoint, Undulation};
pub use profile::{CaudalFin, Height, Profile};
pub use swim::{
    FlowFields, Fluid, Motion, Numerics, Sample, SwimSetup, Swimmer, Window, WindowRefinement,
};

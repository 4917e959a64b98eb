//! The output files of burstcoast, independent of the solver and the gait method: atomic writes and
//! staged multi-file outputs ([`files`], [`staged`]), line charts as PNG and SVG with an embedded font
//! ([`plot`]), vorticity pictures and animated GIFs ([`vorticity`]), 3D views of vortex cores
//! ([`vortex_cores`]), VTK image data and ParaView
//! collections ([`vtk`]), and the building blocks of the self-contained HTML report ([`html`]).

pub mod error;
pub mod files;
pub mod html;
pub mod plot;
pub mod staged;
pub mod vortex_cores;
pub mod vorticity;
pub mod vtk;

pub use error::{RenderError, Result};
pub use files::{temp_path, write_atomic};
pub use staged::Staged;

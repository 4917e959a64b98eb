//! The swimmer's integration tests, one binary (the solver's generic kernels are compiled once for
//! all of them).

mod coast_power;
mod conservation;
mod controller;
mod fish;
mod fish3d;
mod window;

use swimmer::{FishShape, Height, Profile, Undulation};

/// The bout's 2 cm carangiform fish (f = 10 Hz, α = 0.11) on `segments` midline intervals, with
/// the stefan height profile in 3D (`D = 3`).
fn bout_fish<const D: usize>(segments: usize) -> FishShape {
    let shape = FishShape::new(
        Profile::carangiform(),
        Undulation::continuous(10.0, 0.11).unwrap(),
        0.02,
        segments,
    )
    .unwrap();
    if D == 3 {
        shape.with_height(Height::carangiform()).unwrap()
    } else {
        shape
    }
}

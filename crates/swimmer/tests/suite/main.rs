//! The swimmer's integration tests, one binary (the solver's generic kernels are compiled once for
//! all of them).

mod coast_power;
mod conservation;
mod controller;
mod fish;
mod fish3d;
mod mesh_fish;
mod window;

use swimmer::{FishShape, Height, MaterialPoint, Profile, Undulation};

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

/// The net horizontal momentum of the deformation's material points (per unit density) and the sum
/// of their momenta's magnitudes, the scale it is small against when the deformation carries none.
fn deformation_momentum(points: &[MaterialPoint]) -> ([f64; 2], f64) {
    let net = points.iter().fold([0.0; 2], |s, m| {
        [
            s[0] + m.rest_measure * m.velocity[0],
            s[1] + m.rest_measure * m.velocity[1],
        ]
    });
    let scale = points
        .iter()
        .map(|m| m.rest_measure * m.velocity[0].hypot(m.velocity[1]))
        .sum();
    (net, scale)
}

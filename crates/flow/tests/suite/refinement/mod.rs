//! Local refinement: the composite-grid Poisson solver and flows on nested refined boxes.

mod bodies;
mod composite_flow;
mod composite_poisson;
mod moving_boxes;

use flow::Grid;
use flow::refine::Hierarchy;

/// `levels` levels on `[0, length]^D` with `n` base cells per direction: every box covers half of
/// its parent per direction (so every level has `n` cells per direction), shifted by `d/16` of it
/// along direction `d` so that the boxes are not symmetric about the centre.
fn nested<const D: usize>(n: usize, levels: usize, length: f64) -> Hierarchy<D> {
    let base = Grid::<D>::new([n; D], length / n as f64, [0.0; D]).unwrap();
    let lo = std::array::from_fn(|d| n / 4 + d * n / 16);
    let hi = std::array::from_fn(|d| n / 4 + d * n / 16 + n / 2);
    Hierarchy::new(base, &vec![(lo, hi); levels - 1]).unwrap()
}

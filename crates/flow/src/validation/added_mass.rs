//! A circle accelerated from rest in still fluid: the force approaches the potential-flow added-mass
//! force `−ρ π R² a`.

use crate::body::{Ball, Body, Translation};
use crate::boundary::{Boundaries, Side};
use crate::error::FlowError;
use crate::forces::{sum_elements, surface_elements};
use crate::grid::Grid;
use crate::simulation::{FlowSettings, Simulation};

/// Mean in-line force over `t ∈ [t_end/4, t_end]` divided by `ρπR²a`, for a circle of radius 0.5
/// with `cells_per_diameter` cells across, accelerating at a = 1 in a slip-walled box 32 R wide
/// (ν = 1e-4, so viscous forces are small), and the number of samples averaged.
pub fn force_ratio(cells_per_diameter: usize, t_end: f64) -> Result<f64, FlowError> {
    let radius = 0.5;
    let width = 32.0 * radius;
    let h = 2.0 * radius / cells_per_diameter as f64;
    let n = (width / h).round() as usize;
    let grid = Grid::new([n, n], h, [-0.5 * width; 2])?;
    let bc = Boundaries {
        sides: [[Side::Slip, Side::Slip], [Side::Slip, Side::Slip]],
    };
    let a = 1.0;
    let mut s = FlowSettings::new(1e-4, a * t_end, h);
    s.dt_max = 0.25 * h / (a * t_end);
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [-0.25 * width, 0.0],
        radius,
        motion: Translation::Accelerating {
            acceleration: [a, 0.0],
        },
    });
    let mut sim = Simulation::new(grid, bc, s, vec![body], true)?;
    let mut sum = 0.0;
    let mut weight = 0.0;
    while sim.time() < t_end - 1e-12 {
        let dt = sim.step()?.dt;
        if sim.time() > 0.25 * t_end {
            let f = sum_elements(&surface_elements(&sim, 0), [0.0; 2]).total();
            sum += f[0] * dt;
            weight += dt;
        }
    }
    let ideal = -std::f64::consts::PI * radius * radius * a;
    Ok(sum / weight / ideal)
}

/// The `added-mass` validation case: the force ratio within 5 % of one.
pub fn report(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let ratio = force_ratio(cells_per_diameter, 0.1)?;
    Ok(super::Report {
        case: "added-mass",
        resolution: cells_per_diameter,
        checks: vec![super::Check::new(
            "force_over_rho_pi_r2_a",
            ratio,
            0.95,
            1.05,
        )],
        extra: vec![],
    })
}

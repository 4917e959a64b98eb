//! A circle accelerated from rest in still fluid: the force approaches the potential-flow added-mass
//! force `−ρ π R² a`.

use crate::body::{Ball, Body, Translation};
use crate::boundary::{Boundaries, Side};
use crate::error::FlowError;
use crate::forces::{sum_elements, surface_elements};
use crate::grid::Grid;
use crate::refine::Hierarchy;
use crate::simulation::{FlowSettings, Simulation};

/// The force ratio of a run and its size.
#[derive(Clone, Copy, Debug)]
pub struct AddedMass {
    /// Mean in-line force over `t ∈ [t_end/4, t_end]` divided by `ρπR²a`.
    pub ratio: f64,
    /// Cells of all levels.
    pub cells: usize,
    /// Steps taken.
    pub steps: u64,
}

/// Mean in-line force over `t ∈ [t_end/4, t_end]` divided by `ρπR²a`, for a circle of radius 0.5
/// with `cells_per_diameter` cells across, accelerating at a = 1 in a slip-walled box 32 R wide
/// (ν = 1e-4, so viscous forces are small).
pub fn force_ratio(cells_per_diameter: usize, t_end: f64) -> Result<AddedMass, FlowError> {
    let hierarchy = Hierarchy::new(box_grid(cells_per_diameter)?, &[])?;
    force_ratio_on(hierarchy, t_end)
}

/// [`force_ratio`] on a base grid of a quarter of `cells_per_diameter` (a multiple of 4) with two
/// refined levels that hold the circle's whole path (it moves `t_end²/2`), the finest with 8 of its
/// cells to spare, the middle one 8 of its own around that.
pub fn refined_force_ratio(cells_per_diameter: usize, t_end: f64) -> Result<AddedMass, FlowError> {
    let travel = 0.5 * t_end * t_end;
    let hierarchy = super::refined_around(
        cells_per_diameter,
        8,
        super::REFINED_PER_DIAMETER,
        box_grid,
        [START - RADIUS, -RADIUS],
        [START + travel + RADIUS, RADIUS],
    )?;
    force_ratio_on(hierarchy, t_end)
}

/// The circle's radius.
const RADIUS: f64 = 0.5;
/// The box's width: 32 radii.
const WIDTH: f64 = 32.0 * RADIUS;
/// The circle's starting abscissa.
const START: f64 = -0.25 * WIDTH;

/// The square box at `cells_per_diameter`.
fn box_grid(cells_per_diameter: usize) -> Result<Grid<2>, FlowError> {
    let h = 2.0 * RADIUS / cells_per_diameter as f64;
    let n = (WIDTH / h).round() as usize;
    Grid::new([n, n], h, [-0.5 * WIDTH; 2])
}

/// The force ratio of the circle on `hierarchy` (its finest cells set the step).
fn force_ratio_on(hierarchy: Hierarchy<2>, t_end: f64) -> Result<AddedMass, FlowError> {
    let h = hierarchy.grid(hierarchy.levels() - 1).h;
    let bc = Boundaries {
        sides: [[Side::Slip, Side::Slip], [Side::Slip, Side::Slip]],
    };
    let a = 1.0;
    let mut s = FlowSettings::new(1e-4, a * t_end, h);
    // 400 steps, so the average over t ∈ [t_end/4, t_end] is a resolved one: the convective limit
    // alone (0.25 h/(a t_end)) leaves 1–3 steps and the ratio of an impulsive start.
    s.dt_max = t_end / 400.0;
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [START, 0.0],
        radius: RADIUS,
        motion: Translation::Accelerating {
            acceleration: [a, 0.0],
        },
    });
    let mut sim = Simulation::refined(hierarchy, bc, s, vec![body], true)?;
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
    let ideal = -std::f64::consts::PI * RADIUS * RADIUS * a;
    Ok(AddedMass {
        ratio: sum / weight / ideal,
        cells: sim.hierarchy().cells(),
        steps: sim.steps(),
    })
}

/// The `added-mass` validation case: the force ratio within 5 % of one.
pub fn report(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    report_on(
        force_ratio(cells_per_diameter, 0.1)?,
        "added-mass",
        cells_per_diameter,
    )
}

/// [`report`] with two refined levels around the circle's path ([`refined_force_ratio`]).
pub fn report_refined(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let run = refined_force_ratio(cells_per_diameter, 0.1)?;
    report_on(run, "added-mass-refined", cells_per_diameter)
}

fn report_on(
    run: AddedMass,
    case: &'static str,
    cells_per_diameter: usize,
) -> Result<super::Report, FlowError> {
    Ok(super::Report {
        case,
        resolution: cells_per_diameter,
        checks: vec![super::Check::new(
            "force_over_rho_pi_r2_a",
            run.ratio,
            0.95,
            1.05,
        )],
        extra: vec![
            ("cells".into(), run.cells as f64),
            ("steps".into(), run.steps as f64),
        ],
    })
}

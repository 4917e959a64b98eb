//! A circular cylinder at Re = U D/ν = 100 in a wide box: uniform inflow, convective outflow, slip
//! sides. Box `[−16D, 24D] × [−12D, 12D]` (blockage D/24 ≈ 4 %). The inflow sits 16 D upstream: at
//! 8 D it raised St by 1.9 % and c_D by 2.7 %, where halving the blockage changed both by 0.2 %
//! (docs/VALIDATION.md).

use crate::body::{Ball, Body, Translation};
use crate::boundary::{Boundaries, Inflow, Side};
use crate::error::FlowError;
use crate::forces::{ControlVolume, sum_elements, surface_elements};
use crate::grid::Grid;
use crate::refine::Hierarchy;
use crate::simulation::{FlowSettings, Simulation};

/// Coefficient samples `(t, c_D, c_L)`, one per step.
pub type Series = Vec<[f64; 3]>;

/// Coefficient samples `(t, c_D, c_L)` with time in D/U after `t_sample`, for a unit cylinder at
/// `cells_per_diameter` run to `t_end`, from the control-volume balance and from the surface stress.
pub fn coefficients(
    cells_per_diameter: usize,
    t_end: f64,
    t_sample: f64,
) -> Result<(Simulation<2>, Series, Series), FlowError> {
    let hierarchy = Hierarchy::new(box_grid(cells_per_diameter)?, &[])?;
    coefficients_on(hierarchy, None, t_end, t_sample)
}

/// The finest box of the refined cylinder (D), before its padding: the control volume `[−1, 1]²`
/// and 3 D of near wake behind the centre.
pub const REFINED_REGION: ([f64; 2], [f64; 2]) = ([-1.0, -1.0], [3.0, 1.0]);

/// [`coefficients`] on a base grid of a quarter of `cells_per_diameter` (a multiple of 4) with two
/// refined levels, the finest holding [`REFINED_REGION`] with 8 of its cells to spare, the middle
/// one 8 of its own cells around that; the pressure solved to [`super::REFINED_TOLERANCE`].
pub fn refined_coefficients(
    cells_per_diameter: usize,
    t_end: f64,
    t_sample: f64,
) -> Result<(Simulation<2>, Series, Series), FlowError> {
    let (lo, hi) = REFINED_REGION;
    let allowed = super::REFINED_PER_DIAMETER;
    let hierarchy = super::refined_around(cells_per_diameter, 8, allowed, box_grid, lo, hi)?;
    coefficients_on(hierarchy, Some(super::REFINED_TOLERANCE), t_end, t_sample)
}

/// The box `[−16D, 24D] × [−12D, 12D]` at `cells_per_diameter`.
fn box_grid(cells_per_diameter: usize) -> Result<Grid<2>, FlowError> {
    let h = 1.0 / cells_per_diameter as f64;
    let n = [40 * cells_per_diameter, 24 * cells_per_diameter];
    Grid::new(n, h, [-16.0, -12.0])
}

/// The coefficient samples of the cylinder on `hierarchy` with the pressure solved to `tolerance`
/// (`None`: the solver's default; the finest cells set the step; the control volume is clipped
/// to the finest level).
fn coefficients_on(
    hierarchy: Hierarchy<2>,
    tolerance: Option<f64>,
    t_end: f64,
    t_sample: f64,
) -> Result<(Simulation<2>, Series, Series), FlowError> {
    let h = hierarchy.grid(hierarchy.levels() - 1).h;
    let bc = Boundaries {
        sides: [
            [
                Side::Inflow(Inflow::Uniform {
                    velocity: [1.0, 0.0],
                }),
                Side::Outflow,
            ],
            [Side::Slip, Side::Slip],
        ],
    };
    let mut s = FlowSettings::new(0.01, 1.0, h);
    s.pressure_tolerance = tolerance.unwrap_or(s.pressure_tolerance);
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [0.0, 0.0],
        radius: 0.5,
        motion: Translation::Fixed,
    });
    let mut sim = Simulation::refined(hierarchy, bc, s, vec![body], false)?;
    // Uniform stream with an antisymmetric kick in the near wake, to start shedding early.
    sim.set_velocity(|a, x| {
        let bump = (-((x[0] - 1.5).powi(2) + x[1].powi(2))).exp();
        if a == 0 { 1.0 } else { 0.3 * bump }
    });
    let cv = ControlVolume::around(sim.grid(), [-1.0, -1.0], [1.0, 1.0]);
    let mut prev = cv.balance(&sim);
    let (mut volume, mut surface) = (Vec::new(), Vec::new());
    while sim.time() < t_end {
        let dt = sim.step()?.dt;
        let now = cv.balance(&sim);
        if sim.time() >= t_sample {
            let f = sum_elements(&surface_elements(&sim, 0), [0.0; 2]).total();
            surface.push([sim.time(), 2.0 * f[0], 2.0 * f[1]]);
            let fcv = prev.force_until(&now, dt);
            volume.push([sim.time(), 2.0 * fcv[0], 2.0 * fcv[1]]);
        }
        prev = now;
    }
    Ok((sim, volume, surface))
}

/// Strouhal number, mean drag and lift amplitude of a coefficient series.
fn statistics(series: &[[f64; 3]]) -> (f64, f64, f64) {
    let samples: Vec<super::dfg::DfgSample> = series
        .iter()
        .map(|s| super::dfg::DfgSample {
            time: s[0],
            cd: s[1],
            cl: s[2],
            cd_cv: f64::NAN,
            cl_cv: f64::NAN,
            dp: f64::NAN,
        })
        .collect();
    let st = super::dfg::strouhal(&samples, 1.0, 1.0).unwrap_or(f64::NAN);
    let cd_mean = series.iter().map(|s| s[1]).sum::<f64>() / series.len().max(1) as f64;
    let cl_amp = series.iter().map(|s| s[2].abs()).fold(0.0, f64::max);
    (st, cd_mean, cl_amp)
}

/// The `cylinder` case: St and mean c_D over t ∈ [60, 100] D/U, from the control-volume forces and
/// from the surface-stress forces, each checked.
pub fn report(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let run = coefficients(cells_per_diameter, 100.0, 60.0)?;
    report_on(run, "cylinder", cells_per_diameter)
}

/// [`report`] with two refined levels around the cylinder and its near wake
/// ([`refined_coefficients`]; `cells_per_diameter` at the body).
pub fn report_refined(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let run = refined_coefficients(cells_per_diameter, 100.0, 60.0)?;
    report_on(run, "cylinder-refined", cells_per_diameter)
}

fn report_on(
    (sim, volume, surface): (Simulation<2>, Series, Series),
    case: &'static str,
    cells_per_diameter: usize,
) -> Result<super::Report, FlowError> {
    let (st, cd_mean, cl_amp) = statistics(&volume);
    let (st_s, cd_s, cl_s) = statistics(&surface);
    Ok(super::Report {
        case,
        resolution: cells_per_diameter,
        checks: vec![
            super::Check::new("st", st, 0.164, 0.167),
            super::Check::new("cd_mean", cd_mean, 1.33, 1.35),
            super::Check::new("st_surface_stress", st_s, 0.164, 0.167),
            super::Check::new("cd_mean_surface_stress", cd_s, 1.33, 1.35),
        ],
        extra: vec![
            ("cl_amplitude".into(), cl_amp),
            (
                "cd_mean_surface_minus_cv_relative".into(),
                (cd_s - cd_mean) / cd_mean,
            ),
            ("cl_amplitude_surface_stress".into(), cl_s),
            ("cells".into(), sim.hierarchy().cells() as f64),
            ("steps".into(), sim.steps() as f64),
        ],
    })
}

//! Schäfer & Turek (1996) "flow around a cylinder" benchmarks 2D-1 (steady, Re 20) and 2D-2
//! (periodic, Re 100): channel `[0, 2.2] × [0, 0.41]` m, cylinder of diameter 0.1 m at (0.2, 0.2),
//! ν = 1e-3 m²/s, ρ = 1, parabolic inflow, convective outflow, no-slip walls.

use crate::body::{Ball, Body, Translation};
use crate::boundary::{Boundaries, Inflow, Side};
use crate::error::FlowError;
use crate::forces::{ControlVolume, sum_elements, surface_elements};
use crate::grid::Grid;
use crate::refine::Hierarchy;
use crate::simulation::{FlowSettings, Simulation};

/// Cylinder diameter (m).
pub const DIAMETER: f64 = 0.1;
/// Cylinder centre (m).
pub const CENTRE: [f64; 2] = [0.2, 0.2];

/// Force coefficients and pressure difference at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DfgSample {
    /// Time (s).
    pub time: f64,
    /// Drag coefficient from the surface stress.
    pub cd: f64,
    /// Lift coefficient from the surface stress.
    pub cl: f64,
    /// Drag coefficient from the control-volume momentum balance.
    pub cd_cv: f64,
    /// Lift coefficient from the control-volume momentum balance.
    pub cl_cv: f64,
    /// Pressure difference p(0.15, 0.2) − p(0.25, 0.2) (Pa, ρ = 1).
    pub dp: f64,
}

/// The channel flow with `m` refinements of the base spacing 0.01 m (`D/h = 10 m`), peak inflow `um`.
pub fn simulation(m: usize, um: f64, cfl: f64) -> Result<Simulation<2>, FlowError> {
    simulation_with(m, um, settings(m, um, cfl))
}

/// The channel's numerical settings at refinement `m`, peak inflow `um` (m/s) and Courant number
/// `cfl`: ν = 1e-3 m²/s, velocity scale the mean inflow, 0.8 of the viscous limit, the rest the
/// defaults of [`FlowSettings::new`].
pub fn settings(m: usize, um: f64, cfl: f64) -> FlowSettings {
    let mean = 2.0 * um / 3.0;
    let mut s = FlowSettings::new(1e-3, mean, 0.01 / m as f64);
    s.cfl = cfl;
    s.viscous_limit = 0.8;
    s
}

/// [`simulation`] with other `settings` (for example a tighter pressure tolerance).
pub fn simulation_with(m: usize, um: f64, s: FlowSettings) -> Result<Simulation<2>, FlowError> {
    simulation_on(Hierarchy::new(base_grid(m)?, &[])?, um, s)
}

/// The channel on base cells of `0.01/(m/4)` m with two refined levels, so `m` (a multiple of 4)
/// refinements of 0.01 m at the body: the finest level holds the cylinder and the near wake to
/// 2.5 D behind its centre (`[0.15, 0.45] × [0.15, 0.25]` m) with 8 of its cells to spare, the
/// middle level 8 of its own cells around that. The pressure is solved to
/// [`super::REFINED_TOLERANCE`].
pub fn refined_simulation(m: usize, um: f64, cfl: f64) -> Result<Simulation<2>, FlowError> {
    let mut s = settings(m, um, cfl);
    s.pressure_tolerance = super::REFINED_TOLERANCE;
    refined_simulation_with(m, um, s)
}

/// [`refined_simulation`] with other `settings` (for example a tighter pressure tolerance).
pub fn refined_simulation_with(
    m: usize,
    um: f64,
    s: FlowSettings,
) -> Result<Simulation<2>, FlowError> {
    let allowed =
        "a multiple of 4 cells per 0.01 m at the body (the base grid has a quarter of them)";
    let hierarchy = super::refined_around(m, 4, allowed, base_grid, [0.15, 0.15], [0.45, 0.25])?;
    simulation_on(hierarchy, um, s)
}

/// The channel grid at `m` refinements of 0.01 m.
fn base_grid(m: usize) -> Result<Grid<2>, FlowError> {
    Grid::new([220 * m, 41 * m], 0.01 / m as f64, [0.0, 0.0])
}

/// The channel flow on `hierarchy`, started from the inflow profile everywhere.
fn simulation_on(
    hierarchy: Hierarchy<2>,
    um: f64,
    s: FlowSettings,
) -> Result<Simulation<2>, FlowError> {
    let bc = Boundaries {
        sides: [
            [Side::Inflow(Inflow::Parabolic { peak: um }), Side::Outflow],
            [Side::NoSlip, Side::NoSlip],
        ],
    };
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: CENTRE,
        radius: 0.5 * DIAMETER,
        motion: Translation::Fixed,
    });
    let mut sim = Simulation::refined(hierarchy, bc, s, vec![body], false)?;
    // Start from the inflow profile everywhere so the channel need not fill from rest.
    sim.set_velocity(|a, x| {
        if a == 0 {
            let r = x[1] / 0.41;
            um * 4.0 * r * (1.0 - r)
        } else {
            0.0
        }
    });
    Ok(sim)
}

/// Pressure (kinematic, bilinear in cell centres) at `x`.
pub fn pressure_at(sim: &Simulation<2>, x: [f64; 2]) -> f64 {
    let g = sim.grid();
    let p = sim.pressure();
    let fx = (x[0] - g.origin[0]) / g.h - 0.5;
    let fy = (x[1] - g.origin[1]) / g.h - 0.5;
    let (i, j) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - i, fy - j);
    let c = |a: f64, b: f64| p[g.cell([a as usize, b as usize])];
    (1.0 - tx) * (1.0 - ty) * c(i, j)
        + tx * (1.0 - ty) * c(i + 1.0, j)
        + (1.0 - tx) * ty * c(i, j + 1.0)
        + tx * ty * c(i + 1.0, j + 1.0)
}

/// Runs the channel until `t_end`, sampling coefficients every step after `t_sample`.
pub fn run(
    sim: &mut Simulation<2>,
    um: f64,
    t_end: f64,
    t_sample: f64,
    mut on_step: impl FnMut(&Simulation<2>),
) -> Result<Vec<DfgSample>, FlowError> {
    let mean = 2.0 * um / 3.0;
    let scale = 2.0 / (mean * mean * DIAMETER);
    let cv = ControlVolume::around(sim.grid(), [0.1, 0.08], [0.3, 0.32]);
    let mut prev = cv.balance(sim);
    let mut out = Vec::new();
    while sim.time() < t_end - 1e-12 {
        let dt = sim.step()?.dt;
        let now = cv.balance(sim);
        on_step(sim);
        if sim.time() >= t_sample {
            let f = sum_elements(&surface_elements(sim, 0), CENTRE).total();
            let fcv = prev.force_until(&now, dt);
            out.push(DfgSample {
                time: sim.time(),
                cd: f[0] * scale,
                cl: f[1] * scale,
                cd_cv: fcv[0] * scale,
                cl_cv: fcv[1] * scale,
                dp: pressure_at(sim, [0.15, 0.2]) - pressure_at(sim, [0.25, 0.2]),
            });
        }
        prev = now;
    }
    Ok(out)
}

/// The `dfg-2d1` case (U_m = 0.3, Re 20): coefficients at t = 5 s, from an initial parabolic field.
///
/// Both force estimates are checked against the reference intervals: the control-volume balance
/// (the force the fluid exchanges with the immersed body, which converges steadily with the grid)
/// and the surface-stress integral (the one the fish's thrust/drag split uses), and their relative
/// difference is reported.
pub fn report_2d1(m: usize) -> Result<super::Report, FlowError> {
    report_2d1_on(simulation(m, 0.3, 0.5)?, "dfg-2d1", m)
}

/// [`report_2d1`] with two refined levels around the cylinder and its near wake
/// ([`refined_simulation`]; `m` refinements at the body).
pub fn report_2d1_refined(m: usize) -> Result<super::Report, FlowError> {
    report_2d1_on(refined_simulation(m, 0.3, 0.5)?, "dfg-2d1-refined", m)
}

fn report_2d1_on(
    mut sim: Simulation<2>,
    case: &'static str,
    m: usize,
) -> Result<super::Report, FlowError> {
    let um = 0.3;
    let t_end = 5.0;
    let samples = run(&mut sim, um, t_end, t_end - 1.0, |_| {})?;
    let last = samples.last().copied().ok_or_else(|| {
        FlowError::invalid_text("duration", "a run long enough to sample", "no samples")
    })?;
    let first = samples[0];
    Ok(super::Report {
        case,
        resolution: m,
        checks: vec![
            super::Check::new("cd", last.cd_cv, 5.57, 5.59),
            super::Check::new("cl", last.cl_cv, 0.0104, 0.0110),
            super::Check::new("dp", last.dp, 0.1172, 0.1176),
            super::Check::new("cd_surface_stress", last.cd, 5.57, 5.59),
            super::Check::new("cl_surface_stress", last.cl, 0.0104, 0.0110),
        ],
        extra: vec![
            (
                "cd_surface_minus_cv_relative".into(),
                (last.cd - last.cd_cv) / last.cd_cv,
            ),
            ("cd_change_last_second".into(), last.cd - first.cd),
            ("cells".into(), sim.hierarchy().cells() as f64),
            ("steps".into(), sim.steps() as f64),
        ],
    })
}

/// Strouhal number `f D / Ū` from the mean period between upward zero crossings of `c_L − mean`.
pub fn strouhal(samples: &[DfgSample], diameter: f64, mean_velocity: f64) -> Option<f64> {
    let mean = samples.iter().map(|s| s.cl).sum::<f64>() / samples.len() as f64;
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].cl < mean && w[1].cl >= mean)
        .map(|w| {
            let s = (mean - w[0].cl) / (w[1].cl - w[0].cl);
            w[0].time + s * (w[1].time - w[0].time)
        })
        .collect();
    if crossings.len() < 3 {
        return None;
    }
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    Some(diameter / (period * mean_velocity))
}

/// The `dfg-2d2` case (U_m = 1.5, Re 100): St, max c_D, max c_L over t ∈ [6, 8] s, from the
/// control-volume forces and from the surface-stress forces, each checked.
pub fn report_2d2(m: usize) -> Result<super::Report, FlowError> {
    report_2d2_on(simulation(m, 1.5, 0.5)?, "dfg-2d2", m)
}

/// [`report_2d2`] with two refined levels around the cylinder and its near wake
/// ([`refined_simulation`]; `m` refinements at the body).
pub fn report_2d2_refined(m: usize) -> Result<super::Report, FlowError> {
    report_2d2_on(refined_simulation(m, 1.5, 0.5)?, "dfg-2d2-refined", m)
}

fn report_2d2_on(
    mut sim: Simulation<2>,
    case: &'static str,
    m: usize,
) -> Result<super::Report, FlowError> {
    let um = 1.5;
    let samples = run(&mut sim, um, 8.0, 6.0, |_| {})?;
    // Shedding frequency from the control-volume lift (the checked estimate, as in 2D-1).
    let cv: Vec<DfgSample> = samples
        .iter()
        .map(|s| DfgSample { cl: s.cl_cv, ..*s })
        .collect();
    let st = strouhal(&cv, DIAMETER, 1.0).unwrap_or(f64::NAN);
    let st_surface = strouhal(&samples, DIAMETER, 1.0).unwrap_or(f64::NAN);
    let max = |f: fn(&DfgSample) -> f64| samples.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    Ok(super::Report {
        case,
        resolution: m,
        checks: vec![
            super::Check::new("st", st, 0.295, 0.305),
            super::Check::new("cd_max", max(|s| s.cd_cv), 3.22, 3.24),
            super::Check::new("cl_max", max(|s| s.cl_cv), 0.99, 1.01),
            super::Check::new("st_surface_stress", st_surface, 0.295, 0.305),
            super::Check::new("cd_max_surface_stress", max(|s| s.cd), 3.22, 3.24),
            super::Check::new("cl_max_surface_stress", max(|s| s.cl), 0.99, 1.01),
        ],
        extra: vec![
            (
                "cd_max_surface_minus_cv_relative".into(),
                (max(|s| s.cd) - max(|s| s.cd_cv)) / max(|s| s.cd_cv),
            ),
            ("dp_max".into(), max(|s| s.dp)),
            ("cells".into(), sim.hierarchy().cells() as f64),
            ("steps".into(), sim.steps() as f64),
        ],
    })
}

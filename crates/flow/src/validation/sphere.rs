//! A sphere in a uniform stream: Re = U D/ν = 100 (steady, axisymmetric wake) and Re = 300
//! (periodic shedding with a plane of symmetry and a mean lift).
//!
//! Unit sphere (D = 1) at the origin in the box `[−3D, 9D] × [−3D, 3D]²`: uniform inflow U = 1 at
//! x = −3 D, convective outflow at x = 9 D, slip sides. Blockage `(π/4) D² / (6D)² ≈ 2.2 %`; a box
//! 9 D wide lowered both drag estimates by ≈ 0.8 % at Re 100, a wake 15 D long instead of 9 D changed
//! nothing to four digits (docs/VALIDATION.md). Control volume: the cells covering `[−1, 1]³` D.
//!
//! Numerics are the defaults of [`FlowSettings::new`] except the BDIM kernel half-width, one cell
//! instead of two: the swimmers' setting (docs/METHOD.md, "Free bodies"), and the one the 3D fish
//! will run at. The flow's error follows ε/R (docs/VALIDATION.md), so at the resolutions this case
//! affords a half-width of two cells mostly measures the widened body.
//!
//! References (unbounded sphere). Re 100: C_D = 1.087 (Johnson & Patel 1999, J. Fluid Mech. 378,
//! 19–70; the same in Kim, Kim & Choi 2001, J. Comput. Phys. 171, 132–150; the Clift, Grace & Weber
//! correlation gives 1.087), 1.085 (Fornberg 1988, J. Fluid Mech. 190, 471–489). Re 300:
//! St = 0.137, C_D = 0.656, C_L = 0.069 (Johnson & Patel 1999); St = 0.134, C_D = 0.657,
//! C_L = 0.067 (Kim, Kim & Choi 2001). The bands span those values, the Re 300 ones with their lower
//! ends taken a little lower (St 0.133, C_D 0.655, C_L 0.065) for the spread among other simulations
//! of this flow; every band is narrower than the effects of blockage and resolution measured here.

use crate::body::{Ball, Body, Translation};
use crate::boundary::{Boundaries, Inflow, Side};
use crate::error::FlowError;
use crate::forces::{ControlVolume, sum_elements, surface_elements};
use crate::grid::Grid;
use crate::simulation::{FlowSettings, Simulation};

/// Blockage of the box: the sphere's frontal area over the box's cross-section.
pub const BLOCKAGE: f64 = std::f64::consts::PI / 4.0 / 36.0;

/// Force coefficients of the sphere at one instant, `F / (½ ρ U² π D²/4)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereSample {
    /// Time (D/U).
    pub time: f64,
    /// Surface-element coefficients along x (drag), y and z (lift).
    pub surface: [f64; 3],
    /// Control-volume coefficients along x, y and z.
    pub volume: [f64; 3],
}

/// A sphere run: its settings and what it sampled.
pub struct SphereRun {
    /// The flow at the end of the run.
    pub sim: Simulation<3>,
    /// One sample per step from `t_sample` on.
    pub samples: Vec<SphereSample>,
}

/// The sphere's flow at Reynolds number `re` with `cells_per_diameter` cells across the sphere and a
/// BDIM kernel half-width of `kernel_width` cells, started from the uniform stream; a lateral
/// velocity bump in the near wake (`kick`, in U, along y) breaks the symmetry for the Re 300 wake.
pub fn simulation(
    cells_per_diameter: usize,
    re: f64,
    kernel_width: f64,
    kick: f64,
) -> Result<Simulation<3>, FlowError> {
    let n = cells_per_diameter;
    let h = 1.0 / n as f64;
    let grid = Grid::new([12 * n, 6 * n, 6 * n], h, [-3.0, -3.0, -3.0])?;
    let bc = Boundaries {
        sides: [
            [
                Side::Inflow(Inflow::Uniform {
                    velocity: [1.0, 0.0, 0.0],
                }),
                Side::Outflow,
            ],
            [Side::Slip, Side::Slip],
            [Side::Slip, Side::Slip],
        ],
    };
    let mut s = FlowSettings::new(1.0 / re, 1.0, h);
    s.kernel_width = kernel_width;
    let body: Box<dyn Body<3>> = Box::new(Ball {
        centre: [0.0; 3],
        radius: 0.5,
        motion: Translation::Fixed,
    });
    let mut sim = Simulation::new(grid, bc, s, vec![body], false)?;
    sim.set_velocity(|a, x| {
        let bump = (-((x[0] - 1.5).powi(2) + x[1].powi(2) + x[2].powi(2))).exp();
        match a {
            0 => 1.0,
            1 => kick * bump,
            _ => 0.0,
        }
    });
    Ok(sim)
}

/// Runs `sim` (a [`simulation`]) to `t_end`, sampling both force estimates every step from
/// `t_sample` on.
pub fn run(mut sim: Simulation<3>, t_end: f64, t_sample: f64) -> Result<SphereRun, FlowError> {
    let scale = 8.0 / std::f64::consts::PI;
    let cv = ControlVolume::around(sim.grid(), [-1.0; 3], [1.0; 3]);
    let mut prev = cv.balance(&sim);
    let mut samples = Vec::new();
    while sim.time() < t_end - 1e-12 {
        let dt = sim.step()?.dt;
        let now = cv.balance(&sim);
        if sim.time() >= t_sample {
            let f = sum_elements(&surface_elements(&sim, 0), [0.0; 3]).total();
            let fcv = prev.force_until(&now, dt);
            samples.push(SphereSample {
                time: sim.time(),
                surface: f.map(|c| c * scale),
                volume: fcv.map(|c| c * scale),
            });
        }
        prev = now;
    }
    Ok(SphereRun { sim, samples })
}

/// Mean of `pick` over the samples with `from ≤ t ≤ to`, by the trapezoid rule on the actual steps
/// (the step adapts); NaN without samples there.
pub fn mean_over(
    samples: &[SphereSample],
    from: f64,
    to: f64,
    pick: impl Fn(&SphereSample) -> f64,
) -> f64 {
    let kept: Vec<&SphereSample> = samples
        .iter()
        .filter(|s| s.time >= from && s.time <= to)
        .collect();
    let (mut sum, mut span) = (0.0, 0.0);
    for w in kept.windows(2) {
        let dt = w[1].time - w[0].time;
        sum += 0.5 * dt * (pick(w[0]) + pick(w[1]));
        span += dt;
    }
    if span > 0.0 {
        sum / span
    } else {
        kept.first().map_or(f64::NAN, |s| pick(s))
    }
}

/// Final time of the Re 100 run (D/U): the drag is steady to a few tenths of a percent by then.
const STEADY_END: f64 = 20.0;

/// The `sphere-re100` case: C_D from both estimates, averaged over the last 2 D/U of a run to
/// t = 20 D/U from the uniform stream.
pub fn report_re100(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let sim = simulation(cells_per_diameter, 100.0, 1.0, 0.0)?;
    let out = run(sim, STEADY_END, STEADY_END - 6.0)?;
    let mean = |from: f64, to: f64, c: usize, surface: bool| {
        mean_over(&out.samples, from, to, |s| {
            if surface { s.surface[c] } else { s.volume[c] }
        })
    };
    let (tail, end) = (STEADY_END - 2.0, STEADY_END);
    let (cd, cd_s) = (mean(tail, end, 0, false), mean(tail, end, 0, true));
    // The drift of the drag: its mean over the last 2 D/U against the 2 D/U four units earlier.
    let earlier = mean(tail - 4.0, end - 4.0, 0, false);
    let lift = |surface: bool| mean(tail, end, 1, surface).hypot(mean(tail, end, 2, surface));
    Ok(super::Report {
        case: "sphere-re100",
        resolution: cells_per_diameter,
        checks: vec![
            super::Check::new("cd", cd, 1.085, 1.09),
            super::Check::new("cd_surface_stress", cd_s, 1.085, 1.09),
        ],
        extra: vec![
            ("cd_surface_minus_cv_relative".into(), (cd_s - cd) / cd),
            ("cd_change_last_4_d_over_u".into(), cd - earlier),
            ("cl_magnitude".into(), lift(false)),
            ("cl_magnitude_surface_stress".into(), lift(true)),
            ("blockage".into(), BLOCKAGE),
            ("kernel_half_width_cells".into(), 1.0),
            ("cells".into(), out.sim.grid().cells() as f64),
            ("steps".into(), out.sim.steps() as f64),
        ],
    })
}

/// Final time of the Re 300 run and the start of its statistics (D/U).
const PERIODIC_END: f64 = 120.0;
/// Start of the Re 300 statistics (D/U).
const PERIODIC_SAMPLE: f64 = 80.0;

/// St, mean drag, mean lift (the magnitude of the mean lateral force) and lift amplitude about the
/// mean, of a run's samples, from the surface elements or the control volume.
pub fn periodic_statistics(samples: &[SphereSample], surface: bool) -> (f64, f64, f64, f64) {
    let pick = |s: &SphereSample| if surface { s.surface } else { s.volume };
    let all = |c: usize| mean_over(samples, f64::NEG_INFINITY, f64::INFINITY, |s| pick(s)[c]);
    let (cd, cy, cz) = (all(0), all(1), all(2));
    // The shedding frequency from the lift along the mean lift's direction.
    let norm = cy.hypot(cz);
    let (ey, ez) = if norm > 0.0 {
        (cy / norm, cz / norm)
    } else {
        (1.0, 0.0)
    };
    let along: Vec<super::dfg::DfgSample> = samples
        .iter()
        .map(|s| super::dfg::DfgSample {
            time: s.time,
            cd: pick(s)[0],
            cl: pick(s)[1] * ey + pick(s)[2] * ez,
            cd_cv: f64::NAN,
            cl_cv: f64::NAN,
            dp: f64::NAN,
        })
        .collect();
    let st = super::dfg::strouhal(&along, 1.0, 1.0).unwrap_or(f64::NAN);
    let amplitude = along
        .iter()
        .map(|s| (s.cl - norm).abs())
        .fold(0.0, f64::max);
    (st, cd, norm, amplitude)
}

/// The `sphere-re300` case: St, mean C_D and mean C_L over t ∈ [80, 120] D/U from both estimates,
/// the wake started by a lateral kick of 0.3 U in y.
pub fn report_re300(cells_per_diameter: usize) -> Result<super::Report, FlowError> {
    let sim = simulation(cells_per_diameter, 300.0, 1.0, 0.3)?;
    let out = run(sim, PERIODIC_END, PERIODIC_SAMPLE)?;
    let (st, cd, cl, amp) = periodic_statistics(&out.samples, false);
    let (st_s, cd_s, cl_s, amp_s) = periodic_statistics(&out.samples, true);
    Ok(super::Report {
        case: "sphere-re300",
        resolution: cells_per_diameter,
        checks: vec![
            super::Check::new("st", st, 0.133, 0.137),
            super::Check::new("cd_mean", cd, 0.655, 0.657),
            super::Check::new("cl_mean", cl, 0.065, 0.069),
            super::Check::new("st_surface_stress", st_s, 0.133, 0.137),
            super::Check::new("cd_mean_surface_stress", cd_s, 0.655, 0.657),
            super::Check::new("cl_mean_surface_stress", cl_s, 0.065, 0.069),
        ],
        extra: vec![
            ("cd_mean_surface_minus_cv_relative".into(), (cd_s - cd) / cd),
            ("cl_amplitude".into(), amp),
            ("cl_amplitude_surface_stress".into(), amp_s),
            ("blockage".into(), BLOCKAGE),
            ("kernel_half_width_cells".into(), 1.0),
            ("cells".into(), out.sim.grid().cells() as f64),
            ("steps".into(), out.sim.steps() as f64),
        ],
    })
}

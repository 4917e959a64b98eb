//! Schäfer–Turek 2D-1 (the `dfg-2d1` validation case) with a pressure tolerance and a time step of
//! your choice: how much of a coefficient is the grid, how much is where the pressure solve stops,
//! and how much is the step.
//!
//! ```sh
//! RAYON_NUM_THREADS=1 cargo run --release -p flow --example dfg_tolerance -- 8 1e-6
//! RAYON_NUM_THREADS=1 cargo run --release -p flow --example dfg_tolerance -- 2 1e-6 0.2
//! RAYON_NUM_THREADS=1 cargo run --release -p flow --example dfg_tolerance -- 8 1e-6 0.8 refined
//! ```
//! Arguments: the refinement m (cell size 0.01/m m at the body; default 4), the pressure tolerance
//! on max|∇·u| h/U (default 1e-4, the solver's default), the viscous fraction `f_ν` of the step
//! limit `f_ν h²/(4ν)` (default 0.8, the case's; from m = 2 on it sets the step) and `refined` for
//! the grid of `dfg-2d1-refined` (two refined levels, m a multiple of 4). Prints the
//! coefficients at t = 5 s, the surface-stress drag split into its pressure and viscous parts, their
//! mean and standard deviation over the last tenth of a second, and the V-cycles per step.

use flow::forces::{sum_elements, surface_elements};
use flow::validation::dfg::{self, DfgSample};
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let m: usize = match args.next() {
        Some(a) => a
            .parse()
            .map_err(|_| format!("refinement m: a whole number ≥ 1, not {a:?}"))?,
        None => 4,
    };
    let tolerance: f64 = match args.next() {
        Some(a) => a
            .parse()
            .map_err(|_| format!("pressure tolerance: a number in (0, 1), not {a:?}"))?,
        None => 1e-4,
    };
    let viscous: f64 = match args.next() {
        Some(a) => a
            .parse()
            .map_err(|_| format!("viscous fraction: a number in (0, 1], not {a:?}"))?,
        None => 0.8,
    };
    let refined = match args.next().as_deref() {
        None | Some("uniform") => false,
        Some("refined") => true,
        Some(other) => return Err(format!("grid: uniform or refined, not {other:?}").into()),
    };
    if m == 0 {
        return Err("refinement m: a whole number ≥ 1, not 0".into());
    }
    let um = 0.3;
    let mut settings = dfg::settings(m, um, 0.5);
    settings.pressure_tolerance = tolerance;
    settings.viscous_limit = viscous;
    let mut sim = if refined {
        dfg::refined_simulation_with(m, um, settings)?
    } else {
        dfg::simulation_with(m, um, settings)?
    };
    let (t_end, window) = (5.0, 0.1);
    let mut cycles = 0;
    let start = std::time::Instant::now();
    let samples = dfg::run(&mut sim, um, t_end, t_end - window, |s| {
        let last = s.last_step();
        cycles += last.pressure[0].cycles + last.pressure[1].cycles;
    })?;
    let last = samples.last().ok_or("no samples")?;
    let spread = |f: fn(&DfgSample) -> f64| {
        let n = samples.len() as f64;
        let mean = samples.iter().map(f).sum::<f64>() / n;
        let var = samples.iter().map(|s| (f(s) - mean).powi(2)).sum::<f64>() / n;
        format!("{mean:.5} ± {:.5}", var.sqrt())
    };
    println!(
        "m {m} ({}), pressure tolerance {tolerance:e}, viscous fraction {viscous}: {} steps (last Δt {:.4e} s), {:.2} V-cycles per step, {:.0} s",
        if refined { "refined" } else { "uniform" },
        sim.steps(),
        sim.last_step().dt,
        cycles as f64 / sim.steps() as f64,
        start.elapsed().as_secs_f64()
    );
    println!(
        "t = {:.3} s: c_D (CV) {:.5}, c_L (CV) {:.5}, Δp {:.5}, c_D (surface) {:.5}, c_L (surface) {:.5}",
        last.time, last.cd_cv, last.cl_cv, last.dp, last.cd, last.cl
    );
    let mean = 2.0 * um / 3.0;
    let scale = 2.0 / (mean * mean * dfg::DIAMETER);
    let surface = sum_elements(&surface_elements(&sim, 0), dfg::CENTRE);
    println!(
        "surface c_D = {:.4} (pressure) + {:.4} (viscous)",
        surface.pressure[0] * scale,
        surface.viscous[0] * scale
    );
    println!(
        "t ∈ [{:.1}, {t_end:.1}] s, {} steps: c_D (CV) {}, c_L (CV) {}, Δp {}",
        t_end - window,
        samples.len(),
        spread(|s| s.cd_cv),
        spread(|s| s.cl_cv),
        spread(|s| s.dp)
    );
    Ok(())
}

//! The sphere of the `sphere-re100` and `sphere-re300` validation cases at a resolution, Reynolds
//! number, kernel width and duration of your choice, printing both force estimates as it goes: for
//! resolution and kernel-width studies, and to see when a wake has settled.
//!
//! ```sh
//! RAYON_NUM_THREADS=1 cargo run --release -p flow --example sphere -- 12 100 2 20
//! RAYON_NUM_THREADS=1 cargo run --release -p flow --example sphere -- 12 300 1 120 0.3
//! ```
//! Arguments: cells per diameter (default 12), Re (100), BDIM kernel half-width in cells (1), final
//! time in D/U (20), lateral kick in U (0; the Re 300 case uses 0.3). Prints
//! `t, C_x, C_y, C_z` from the surface elements and from the control volume every 0.5 D/U, then
//! the means over the last 2 D/U (and the Re 300 statistics over the second half of the run), the
//! surface drag split into its pressure and viscous parts, the cells, steps and wall time.

use flow::forces::{sum_elements, surface_elements};
use flow::validation::sphere::{self, SphereSample};
use std::error::Error;

/// The `k`-th argument parsed as a number, or `default` when it is absent.
fn arg<T: std::str::FromStr>(
    args: &[String],
    k: usize,
    what: &str,
    default: T,
) -> Result<T, String> {
    match args.get(k) {
        Some(a) => a
            .parse()
            .map_err(|_| format!("{what}: not a valid number: {a:?}")),
        None => Ok(default),
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cells: usize = arg(&args, 0, "cells per diameter", 12)?;
    let re: f64 = arg(&args, 1, "Reynolds number", 100.0)?;
    let kernel: f64 = arg(&args, 2, "kernel half-width", 1.0)?;
    let t_end: f64 = arg(&args, 3, "final time", 20.0)?;
    let kick: f64 = arg(&args, 4, "kick", 0.0)?;
    let positive = |v: f64, least: f64| v.is_finite() && v > least;
    if cells < 4 || !positive(re, 0.0) || !positive(t_end, 2.0) {
        return Err("need at least 4 cells per diameter, Re > 0 and a final time > 2 D/U".into());
    }
    let started = std::time::Instant::now();
    let sim = sphere::simulation(cells, re, kernel, kick)?;
    let out = sphere::run(sim, t_end, 0.0)?;
    println!("t,cx_surface,cy_surface,cz_surface,cx_cv,cy_cv,cz_cv");
    let mut next = 0.5;
    for s in &out.samples {
        if s.time >= next {
            let (a, b) = (s.surface, s.volume);
            println!(
                "{:.3},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
                s.time, a[0], a[1], a[2], b[0], b[1], b[2]
            );
            next += 0.5;
        }
    }
    let mean =
        |pick: fn(&SphereSample) -> f64| sphere::mean_over(&out.samples, t_end - 2.0, t_end, pick);
    println!(
        "mean over the last 2 D/U: surface C_x {:.4} C_y {:.4} C_z {:.4}; control volume C_x {:.4} C_y {:.4} C_z {:.4}",
        mean(|s| s.surface[0]),
        mean(|s| s.surface[1]),
        mean(|s| s.surface[2]),
        mean(|s| s.volume[0]),
        mean(|s| s.volume[1]),
        mean(|s| s.volume[2]),
    );
    let second_half: Vec<SphereSample> = out
        .samples
        .iter()
        .copied()
        .filter(|s| s.time >= 0.5 * t_end)
        .collect();
    for (name, surface) in [("control volume", false), ("surface", true)] {
        let (st, cd, cl, amp) = sphere::periodic_statistics(&second_half, surface);
        println!(
            "{name}, t ≥ {:.1}: St {st:.4}, mean C_D {cd:.4}, mean C_L {cl:.4}, C_L amplitude {amp:.4}",
            0.5 * t_end
        );
    }
    let f = sum_elements(&surface_elements(&out.sim, 0), [0.0; 3]);
    let scale = 8.0 / std::f64::consts::PI;
    println!(
        "surface C_x at the end: pressure {:.4} + viscous {:.4} = {:.4}",
        f.pressure[0] * scale,
        f.viscous[0] * scale,
        f.total()[0] * scale
    );
    println!(
        "cells {}, steps {}, wall {:.0} s",
        out.sim.grid().cells(),
        out.sim.steps(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

//! The solver's benchmark cases (`burstcoast bench`): fixed simulations timed WaterLily-style, the
//! wall time of N steps after a warm-up divided by cells and steps, with the process's peak resident
//! memory per cell.

use flow::validation::taylor_green::simulation_3d;
use flow::{Ball, Body, Boundaries, FlowSettings, Grid, Inflow, Side, Simulation, Translation};
use serde_json::json;
use std::time::Instant;

use crate::error::{Result, RunError};
use swimmer::{
    FishShape, Fluid, Height, Motion, Numerics, Profile, SwimSetup, Swimmer, Undulation, Window,
    WindowRefinement,
};

/// A benchmark case: a name and how to build its simulation.
pub struct BenchCase {
    /// The case's name, as `--only` selects it.
    pub name: &'static str,
    build: fn() -> Result<Sim>,
}

/// The simulations the benchmark cases use.
enum Sim {
    Two(Box<Simulation<2>>),
    Three(Box<Simulation<3>>),
    Fish2(Box<Swimmer<2>>),
    Fish3(Box<Swimmer<3>>),
}

impl Sim {
    fn step(&mut self) -> Result<()> {
        match self {
            Sim::Two(s) => s.step().map(|_| ())?,
            Sim::Three(s) => s.step().map(|_| ())?,
            Sim::Fish2(s) => s.step().map(|_| ())?,
            Sim::Fish3(s) => s.step().map(|_| ())?,
        }
        Ok(())
    }
    /// Cells of every level.
    fn cells(&self) -> usize {
        match self {
            Sim::Two(s) => s.hierarchy().cells(),
            Sim::Three(s) => s.hierarchy().cells(),
            Sim::Fish2(s) => s.simulation().hierarchy().cells(),
            Sim::Fish3(s) => s.simulation().hierarchy().cells(),
        }
    }
}

/// Every benchmark case.
pub const CASES: [BenchCase; 10] = [
    BenchCase {
        name: "taylor-green-3d-128",
        build: || Ok(Sim::Three(Box::new(simulation_3d(128, 1.0 / 1600.0, 0.5)?))),
    },
    BenchCase {
        name: "fish-3d-L64",
        build: || fish_3d(64, None, 0.5),
    },
    BenchCase {
        name: "fish-3d-refined-L16x4",
        build: || {
            fish_3d(
                16,
                Some(WindowRefinement {
                    levels: 2,
                    band: 8,
                    margin: 0.1,
                }),
                0.8,
            )
        },
    },
    BenchCase {
        name: "sphere-16x6x6-D16",
        build: sphere,
    },
    BenchCase {
        name: "dfg-2d2-m4",
        build: || {
            Ok(Sim::Two(Box::new(flow::validation::dfg::simulation(
                4, 1.5, 0.5,
            )?)))
        },
    },
    BenchCase {
        name: "dfg-2d2-m8",
        build: || {
            Ok(Sim::Two(Box::new(flow::validation::dfg::simulation(
                8, 1.5, 0.5,
            )?)))
        },
    },
    BenchCase {
        name: "dfg-2d2-refined-m8",
        // The uniform cases' pressure tolerance (the validation case solves to a tighter one), so
        // the two grids' costs per cell-step compare.
        build: || {
            let dfg = flow::validation::dfg::settings(8, 1.5, 0.5);
            Ok(Sim::Two(Box::new(
                flow::validation::dfg::refined_simulation_with(8, 1.5, dfg)?,
            )))
        },
    },
    BenchCase {
        name: "moving-circle-2d-D64",
        build: moving_circle,
    },
    BenchCase {
        name: "fish-2d-L128",
        build: || fish_2d(128, None),
    },
    BenchCase {
        name: "fish-2d-refined-L32x4",
        build: || {
            fish_2d(
                32,
                Some(WindowRefinement {
                    levels: 2,
                    band: 8,
                    margin: 0.1,
                }),
            )
        },
    },
];

/// Sphere of D = 16 cells in a 16D × 6D × 6D box at Re 3700: uniform inflow, convective outlet,
/// slip sides.
fn sphere() -> Result<Sim> {
    let d = 16;
    let h = 1.0 / d as f64;
    let grid = Grid::new([16 * d, 6 * d, 6 * d], h, [-4.0, -3.0, -3.0])?;
    let inflow = Side::Inflow(Inflow::Uniform {
        velocity: [1.0, 0.0, 0.0],
    });
    let bc = Boundaries {
        sides: [
            [inflow, Side::Outflow],
            [Side::Slip, Side::Slip],
            [Side::Slip, Side::Slip],
        ],
    };
    let body: Box<dyn Body<3>> = Box::new(Ball {
        centre: [0.0; 3],
        radius: 0.5,
        motion: Translation::Fixed,
    });
    let mut sim = Simulation::new(
        grid,
        bc,
        FlowSettings::new(1.0 / 3700.0, 1.0, h),
        vec![body],
        false,
    )?;
    sim.set_velocity(|a, _| if a == 0 { 1.0 } else { 0.0 });
    Ok(Sim::Three(Box::new(sim)))
}

/// The 3D fish of `examples/bout-3d.toml` (f = 10 Hz, α = 0.11, L = 2 cm in water) swimming freely
/// from rest at `cells` per length in a 5 L × 2 L window `2 half_depth` L deep (at 64 cells/L and
/// ±0.5 L, 320 × 128 × 64 cells, about the sphere case's size), with `refinement` around it (the
/// refined case's boxes need more depth for their bands): every step rebuilds and re-measures the
/// bending body.
fn fish_3d(cells: usize, refinement: Option<WindowRefinement>, half_depth: f64) -> Result<Sim> {
    let shape = FishShape::new(
        Profile::carangiform(),
        Undulation::continuous(10.0, 0.11)?,
        0.02,
        128,
    )?
    .with_height(Height::carangiform())?;
    let setup = free_in_water(
        shape,
        Window {
            cells_per_length: cells,
            ahead: 1.0,
            behind: 3.0,
            half_height: 1.0,
            half_depth,
            refinement,
        },
    );
    Ok(Sim::Fish3(Box::new(Swimmer::<3>::new(setup)?)))
}

/// The 2D fish of `examples/bout.toml` (f = 10 Hz, α = 0.11, L = 2 cm in water) swimming freely
/// from rest in a 5 L × 2 L window at `cells` per length, with `refinement` around it (the
/// refined case's finest level matches the uniform case's cells: the same body, fewer cells).
fn fish_2d(cells: usize, refinement: Option<WindowRefinement>) -> Result<Sim> {
    let shape = FishShape::new(
        Profile::carangiform(),
        Undulation::continuous(10.0, 0.11)?,
        0.02,
        128,
    )?;
    let setup = free_in_water(
        shape,
        Window {
            cells_per_length: cells,
            ahead: 1.0,
            behind: 3.0,
            half_height: 1.0,
            half_depth: 0.0,
            refinement,
        },
    );
    Ok(Sim::Fish2(Box::new(Swimmer::<2>::new(setup)?)))
}

/// A free fish of `shape` in water in `window`, at the swimming cases' default numerics (CFL
/// 0.125, kernel half-width 1).
fn free_in_water(shape: FishShape, window: Window) -> SwimSetup {
    SwimSetup {
        shape,
        fluid: Fluid::water(),
        window,
        numerics: Numerics::default(),
        motion: Motion::Free,
    }
}

/// Circle of D = 64 cells oscillating across a 9D × 6D box of fluid at rest (slip walls), Re 1000
/// on its peak speed: the body is re-measured every step.
fn moving_circle() -> Result<Sim> {
    let d = 64;
    let h = 1.0 / d as f64;
    let grid = Grid::new([9 * d, 6 * d], h, [-4.5, -3.0])?;
    let bc = Boundaries {
        sides: [[Side::Slip, Side::Slip], [Side::Slip, Side::Slip]],
    };
    let motion = Translation::Oscillating {
        amplitude: [0.0, 0.5],
        frequency: 1.0 / std::f64::consts::PI,
    };
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [0.0; 2],
        radius: 0.5,
        motion,
    });
    let sim = Simulation::new(grid, bc, FlowSettings::new(1e-3, 1.0, h), vec![body], true)?;
    Ok(Sim::Two(Box::new(sim)))
}

/// Peak resident memory of this process (bytes), from /proc; 0 where unavailable.
fn peak_resident_bytes() -> usize {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<usize>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// Builds `case`, takes `warmup` untimed steps, then times `steps` steps on the current thread pool:
/// `name`, `cells`, `steps`, `threads`, `ns_per_cell_step` and `bytes_per_cell` (peak RSS of the
/// process over cells; measure each case in a fresh process for it to be the case's own).
pub fn measure(case: &BenchCase, steps: usize, warmup: usize) -> Result<serde_json::Value> {
    let threads = rayon::current_num_threads();
    {
        let diverged =
            |e: RunError| RunError::Data(format!("benchmark case {} diverged: {e}", case.name));
        let mut sim = (case.build)()?;
        for _ in 0..warmup {
            sim.step().map_err(diverged)?;
        }
        let start = Instant::now();
        for _ in 0..steps {
            sim.step().map_err(diverged)?;
        }
        let wall = start.elapsed().as_secs_f64();
        let cells = sim.cells();
        Ok(json!({
            "name": case.name,
            "cells": cells,
            "steps": steps,
            "threads": threads,
            "ns_per_cell_step": wall * 1e9 / (cells * steps) as f64,
            "bytes_per_cell": peak_resident_bytes() as f64 / cells as f64,
        }))
    }
}

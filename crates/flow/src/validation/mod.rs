//! Built-in validation cases against analytic solutions and published benchmarks.
//!
//! Each case runs at a resolution (its meaning depends on the case, see [`Case::resolution`]) and
//! returns a [`Report`] of measured values, each checked against a reference interval.

pub mod added_mass;
pub mod cavity;
pub mod cylinder;
pub mod dfg;
pub mod sphere;
pub mod taylor_green;

use crate::error::FlowError;

/// One measured quantity and the interval the reference allows.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// Short name, e.g. `cd`.
    pub name: String,
    /// Measured value.
    pub value: f64,
    /// Lowest accepted value.
    pub low: f64,
    /// Highest accepted value.
    pub high: f64,
}

impl Check {
    /// A check of `value` against `[low, high]`.
    pub fn new(name: &str, value: f64, low: f64, high: f64) -> Self {
        Self {
            name: name.to_string(),
            value,
            low,
            high,
        }
    }

    /// Whether the value lies inside the interval.
    pub fn pass(&self) -> bool {
        self.value >= self.low && self.value <= self.high
    }
}

/// The outcome of one validation run.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Case name.
    pub case: &'static str,
    /// Resolution it ran at.
    pub resolution: usize,
    /// Checked quantities.
    pub checks: Vec<Check>,
    /// Further measured quantities, not checked (cells, steps, secondary estimates).
    pub extra: Vec<(String, f64)>,
}

impl Report {
    /// Whether every check passed.
    pub fn pass(&self) -> bool {
        self.checks.iter().all(Check::pass)
    }
}

/// A built-in validation case.
pub struct Case {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line on what it checks and against what.
    pub description: &'static str,
    /// What the resolution number means.
    pub resolution: &'static str,
    /// Resolution used when none is given.
    pub default_resolution: usize,
    /// Smallest resolution the case accepts.
    pub min_resolution: usize,
    /// Runs the case.
    pub run: fn(usize) -> Result<Report, FlowError>,
}

/// All built-in cases.
pub fn cases() -> &'static [Case] {
    &CASES
}

/// The case called `name`.
pub fn find(name: &str) -> Option<&'static Case> {
    CASES.iter().find(|c| c.name == name)
}

impl Case {
    /// Runs at `resolution`, after checking it is allowed.
    pub fn run_at(&self, resolution: usize) -> Result<Report, FlowError> {
        if resolution < self.min_resolution {
            return Err(FlowError::invalid(
                "--resolution",
                &format!("at least {} ({})", self.min_resolution, self.resolution),
                resolution as f64,
            ));
        }
        (self.run)(resolution)
    }
}

/// Pressure tolerance of the refined validation cases (dimensionless divergence `max|∇·u| h/U`):
/// at the solver's default 1e-4 their fine-level forces move with where the solves stop (DFG 2D-1
/// at m = 8: c_D ± 0.016 over the last 0.1 s; the cylinder at 64 cells per D: a lift whose zero
/// crossings no longer give the shedding frequency), at 1e-6 they are steady (docs/VALIDATION.md).
pub const REFINED_TOLERANCE: f64 = 1e-6;

/// What the refined cases measured in cells per diameter allow as `--resolution`.
const REFINED_PER_DIAMETER: &str = "a multiple of 4 cells per diameter at the body, at least 8 (the base grid has a quarter of them)";

/// The levels of a refined validation case at `at_body` cells per unit at the body: the base grid
/// `base(at_body / 4)` with two refined levels around `[lo, hi]`, the finest holding it with 8 of
/// its cells to spare, the middle one 8 of its own around that. `at_body` must be a multiple of 4
/// and at least `least`; else the `--resolution` error says `allowed`.
fn refined_around(
    at_body: usize,
    least: usize,
    allowed: &str,
    base: impl FnOnce(usize) -> Result<crate::grid::Grid<2>, FlowError>,
    lo: [f64; 2],
    hi: [f64; 2],
) -> Result<crate::refine::Hierarchy<2>, FlowError> {
    if at_body < least || !at_body.is_multiple_of(4) {
        return Err(FlowError::invalid("--resolution", allowed, at_body as f64));
    }
    crate::refine::Hierarchy::around(base(at_body / 4)?, 2, lo, hi, 8)
}

static CASES: [Case; 13] = [
    Case {
        name: "taylor-green",
        description: "2D Taylor–Green vortex, ν = 0.01, t = 1: L2 velocity error at n/4, n/2, n; observed order ≥ 1.9",
        resolution: "cells per side of the finest grid",
        default_resolution: 128,
        min_resolution: 16,
        run: taylor_green::report_2d,
    },
    Case {
        name: "taylor-green-3d",
        description: "3D Taylor–Green vortex, ν = 0.1 (Re 10), t = 0.5: energy decay rate vs the Stokes rate 6ν within 1 %",
        resolution: "cells per side",
        default_resolution: 32,
        min_resolution: 8,
        run: taylor_green::report_3d,
    },
    Case {
        name: "dfg-2d1",
        description: "Schäfer–Turek 2D-1 (Re 20, steady): c_D, c_L (control volume and surface stress), Δp inside the reference intervals",
        resolution: "refinement m: cell size 0.01/m m, m·10 cells per diameter",
        default_resolution: 4,
        min_resolution: 1,
        run: dfg::report_2d1,
    },
    Case {
        name: "dfg-2d2",
        description: "Schäfer–Turek 2D-2 (Re 100, periodic): St, max c_D, max c_L (control volume and surface stress) inside the reference intervals",
        resolution: "refinement m: cell size 0.01/m m, m·10 cells per diameter",
        default_resolution: 4,
        min_resolution: 1,
        run: dfg::report_2d2,
    },
    Case {
        name: "dfg-2d1-refined",
        description: "dfg-2d1 on a base grid of a quarter of the resolution with two refined levels around the cylinder and its near wake",
        resolution: "refinement m at the body, a multiple of 4: finest cells 0.01/m m, base cells 0.04/m m",
        default_resolution: 8,
        min_resolution: 4,
        run: dfg::report_2d1_refined,
    },
    Case {
        name: "dfg-2d2-refined",
        description: "dfg-2d2 on a base grid of a quarter of the resolution with two refined levels around the cylinder and its near wake",
        resolution: "refinement m at the body, a multiple of 4: finest cells 0.01/m m, base cells 0.04/m m",
        default_resolution: 8,
        min_resolution: 4,
        run: dfg::report_2d2_refined,
    },
    Case {
        name: "cavity",
        description: "Lid-driven cavity at Re 100: centre-line u and v within 2 % of Ghia et al. (1982); extrema beside Marchi et al. (2009)",
        resolution: "cells per side",
        default_resolution: 128,
        min_resolution: 16,
        run: cavity::report,
    },
    Case {
        name: "cylinder",
        description: "Circular cylinder at Re 100 in a wide box (slip sides): Strouhal number and mean c_D (control volume and surface stress)",
        resolution: "cells per diameter",
        default_resolution: 16,
        min_resolution: 8,
        run: cylinder::report,
    },
    Case {
        name: "cylinder-refined",
        description: "cylinder on a base grid of a quarter of the resolution with two refined levels around the cylinder, the control volume and 3 D of near wake",
        resolution: "cells per diameter at the body, a multiple of 4: base cells 4/N D",
        default_resolution: 32,
        min_resolution: 8,
        run: cylinder::report_refined,
    },
    Case {
        name: "sphere-re100",
        description: "Sphere at Re 100 (steady) in a 12 D × 6 D × 6 D slip box, kernel half-width 1 cell: C_D (control volume and surface elements) against Johnson & Patel (1999), Fornberg (1988)",
        resolution: "cells per diameter",
        default_resolution: 12,
        min_resolution: 6,
        run: sphere::report_re100,
    },
    Case {
        name: "sphere-re300",
        description: "Sphere at Re 300 (periodic) in a 12 D × 6 D × 6 D slip box, kernel half-width 1 cell: St, mean C_D, mean C_L (control volume and surface elements) against Johnson & Patel (1999), Kim, Kim & Choi (2001)",
        resolution: "cells per diameter",
        default_resolution: 12,
        min_resolution: 6,
        run: sphere::report_re300,
    },
    Case {
        name: "added-mass",
        description: "Circle accelerated from rest in still fluid: force vs −ρπR²a within 5 %",
        resolution: "cells per diameter",
        default_resolution: 32,
        min_resolution: 8,
        run: added_mass::report,
    },
    Case {
        name: "added-mass-refined",
        description: "added-mass on a base grid of a quarter of the resolution with two refined levels around the circle's path",
        resolution: "cells per diameter at the body, a multiple of 4: base cells 4/N D",
        default_resolution: 128,
        min_resolution: 8,
        run: added_mass::report_refined,
    },
];

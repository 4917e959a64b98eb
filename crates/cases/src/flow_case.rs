//! Case files: the TOML description of one flow run, parsed strictly and checked in full before
//! anything is written.
//!
//! Every quantity is in SI units (m, s, kg); the layout is documented in `docs/OUTPUTS.md` and the
//! examples in `examples/`. Errors are one line that starts with the dotted path of the offending
//! field, e.g. `fluid.viscosity: -1 is not allowed; expected a viscosity ≥ 0`.

use flow::boundary::AXIS;
use flow::refine::Hierarchy;
use flow::{Ball, Body, Boundaries, FlowError, FlowSettings, Grid, Inflow, Side, Translation};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

use crate::error::{CaseError, Result};
use crate::toml_text::deserialize;

/// A whole case file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Number of space dimensions, 2 or 3.
    pub dimension: usize,
    /// The fluid's properties.
    pub fluid: Fluid,
    /// The grid of cubic cells.
    pub grid: GridSpec,
    /// What each side of the box is.
    pub boundaries: BoundarySpec,
    /// Immersed bodies (none for an empty box).
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Solver settings; every one has a default.
    #[serde(default)]
    pub numerics: Numerics,
    /// Simulated time at which the run ends (s).
    pub end_time: f64,
    /// What to write and how often.
    #[serde(default)]
    pub output: OutputSpec,
    /// The velocity at t = 0.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Scales for force coefficients in the summary (optional).
    pub reference: Option<Reference>,
    /// Nested refined boxes around the bodies (optional; a uniform grid without it).
    pub refinement: Option<RefinementSpec>,
}

/// Local refinement: `levels` boxes, each of cells half the size of the one below it, around the
/// bodies (or a given region). The bodies, their forces and the snapshots' finest level live on
/// the finest box.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RefinementSpec {
    /// Refined levels above the grid, 1 to 6; the finest cells are `grid.cell_size / 2^levels`.
    pub levels: usize,
    /// Cells of each level around what the next finer level covers (the finest: around the
    /// region), at least 2; 8 by default.
    pub band: Option<usize>,
    /// Low corner of the region the finest level holds (m); by default the bounds of the bodies
    /// over the whole run.
    pub region_low: Option<Vec<f64>>,
    /// High corner of that region (m), given with `region_low`.
    pub region_high: Option<Vec<f64>>,
}

/// [`RefinementSpec`] checked and in positions of dimension `D`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement<const D: usize> {
    /// Refined levels above the grid.
    pub levels: usize,
    /// Cells of each level around the next finer one.
    pub band: usize,
    /// Low corner of the region the finest level holds (m).
    pub low: [f64; D],
    /// High corner of that region (m).
    pub high: [f64; D],
}

/// Fluid properties.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Kinematic viscosity ν (m²/s).
    pub viscosity: f64,
}

/// The grid: cells per direction and either the cell size or the domain extent.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Cells per direction.
    pub cells: Vec<usize>,
    /// Side of the cubic cells (m).
    pub cell_size: Option<f64>,
    /// Domain size per direction (m); must give cubic cells.
    pub extent: Option<Vec<f64>>,
    /// Low corner of the domain (m); zero by default.
    pub origin: Option<Vec<f64>>,
}

/// One side of the box.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SideSpec {
    /// The kind of side.
    #[serde(rename = "type")]
    pub kind: SideKind,
    /// Inflow velocity vector (m/s), for `type = "inflow"`.
    pub velocity: Option<Vec<f64>>,
    /// Centre-line inflow speed (m/s), for `type = "parabolic_inflow"`.
    pub peak: Option<f64>,
}

/// The kinds of side (see [`flow::Side`]).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SideKind {
    /// Wraps to the opposite side.
    Periodic,
    /// Wall at rest.
    NoSlip,
    /// Frictionless wall.
    Slip,
    /// Uniform prescribed velocity.
    Inflow,
    /// Parabolic channel inflow.
    ParabolicInflow,
    /// Convective outflow.
    Outflow,
}

/// The sides of the box; `z_low`/`z_high` only in 3D.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Side at the low end of x.
    pub x_low: SideSpec,
    /// Side at the high end of x.
    pub x_high: SideSpec,
    /// Side at the low end of y.
    pub y_low: SideSpec,
    /// Side at the high end of y.
    pub y_high: SideSpec,
    /// Side at the low end of z (3D only).
    pub z_low: Option<SideSpec>,
    /// Side at the high end of z (3D only).
    pub z_high: Option<SideSpec>,
}

/// Shapes of bodies the case file offers.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A circle (2D).
    Circle,
    /// A sphere (3D).
    Sphere,
}

/// One immersed body.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Its shape.
    pub shape: Shape,
    /// Centre at t = 0 (m).
    pub centre: Vec<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Prescribed motion; fixed by default.
    #[serde(default)]
    pub motion: MotionSpec,
}

/// Kinds of prescribed rigid motion (see [`flow::Translation`]).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Never moves.
    #[default]
    Fixed,
    /// Constant velocity.
    Uniform,
    /// Constant acceleration from rest.
    Accelerating,
    /// Harmonic oscillation `x = A sin(2π f t)`.
    Oscillating,
}

/// A body's motion and its parameters.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// The kind of motion.
    #[serde(rename = "type")]
    pub kind: MotionKind,
    /// Velocity vector (m/s), for `uniform`.
    pub velocity: Option<Vec<f64>>,
    /// Acceleration vector (m/s²), for `accelerating`.
    pub acceleration: Option<Vec<f64>>,
    /// Amplitude vector (m), for `oscillating`.
    pub amplitude: Option<Vec<f64>>,
    /// Frequency (Hz), for `oscillating`.
    pub frequency: Option<f64>,
}

/// Solver settings; absent ones take the defaults of [`FlowSettings::new`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// Convective Courant number, in (0, 1].
    pub cfl: Option<f64>,
    /// Fraction of the explicit viscous time-step limit, in (0, 1].
    pub viscous_limit: Option<f64>,
    /// Largest time step (s).
    pub dt_max: Option<f64>,
    /// Pressure solve tolerance on the dimensionless divergence.
    pub pressure_tolerance: Option<f64>,
    /// BDIM kernel half-width (cells).
    pub kernel_width: Option<f64>,
    /// Velocity scale of the problem (m/s); by default the fastest inflow, initial or body speed.
    pub velocity_scale: Option<f64>,
    /// What a step does when a pressure solve stops at its V-cycle cap above the tolerance:
    /// `"error"` (the default: the run stops with the step, time and divergence) or `"warn"` (the
    /// run goes on, warns and counts such solves in `forces.csv` and `summary.json`).
    pub pressure_unconverged: Option<UnconvergedSpec>,
}

/// The case-file names of [`flow::Unconverged`].
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum UnconvergedSpec {
    /// Stop the run.
    Error,
    /// Go on, warn and count.
    Warn,
}

impl From<UnconvergedSpec> for flow::Unconverged {
    fn from(s: UnconvergedSpec) -> Self {
        match s {
            UnconvergedSpec::Error => Self::Fail,
            UnconvergedSpec::Warn => Self::Warn,
        }
    }
}

/// The case-file name of a policy, for summaries.
pub fn unconverged_name(policy: flow::Unconverged) -> &'static str {
    match policy {
        flow::Unconverged::Fail => "error",
        flow::Unconverged::Warn => "warn",
    }
}

/// Output intervals.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Simulated time between VTK snapshots (s); none when absent.
    pub field_interval: Option<f64>,
    /// Steps between checkpoints; none when absent.
    pub checkpoint_interval: Option<u64>,
}

/// Kinds of initial condition.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InitialKind {
    /// Fluid at rest.
    #[default]
    Rest,
    /// The same velocity everywhere.
    Uniform,
}

/// The initial condition.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// The kind of initial field.
    #[serde(rename = "type")]
    pub kind: InitialKind,
    /// Velocity vector (m/s), for `uniform`.
    pub velocity: Option<Vec<f64>>,
}

/// Reference scales for force coefficients `C = F / (½ ρ U² A)`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Reference velocity U (m/s).
    pub velocity: f64,
    /// Reference length L (m), e.g. a diameter; the area per unit depth in 2D.
    pub length: f64,
    /// Reference area A (m²) in 3D; π L²/4 (a disc of diameter L) when absent.
    pub area: Option<f64>,
    /// Start of the averaging window for mean/max coefficients (s); half the end time by default.
    pub average_from: Option<f64>,
}

/// The parts of a case that define the physical problem, hashed to tie checkpoints to their case.
#[derive(Serialize)]
struct Physics<'a> {
    dimension: usize,
    fluid: &'a Fluid,
    grid: &'a GridSpec,
    boundaries: &'a BoundarySpec,
    bodies: &'a [BodySpec],
    initial: &'a InitialSpec,
    #[serde(skip_serializing_if = "Option::is_none")]
    refinement: &'a Option<RefinementSpec>,
}

/// A validated case, converted to the solver's types for dimension `D`.
pub struct Problem<const D: usize> {
    /// The grid.
    pub grid: Grid<D>,
    /// The boundary conditions.
    pub boundaries: Boundaries<D>,
    /// The solver settings (density and viscosity included).
    pub settings: FlowSettings,
    /// The bodies.
    pub bodies: Vec<Ball<D>>,
    /// Initial velocity (m/s).
    pub initial: [f64; D],
    /// End time (s).
    pub end_time: f64,
    /// Simulated time between snapshots (s).
    pub field_interval: Option<f64>,
    /// Steps between checkpoints.
    pub checkpoint_interval: Option<u64>,
    /// Force-coefficient scales: velocity (m/s), area (m² or m per unit depth), averaging start (s).
    pub reference: Option<ReferenceScales>,
    /// Refined boxes, if any.
    pub refinement: Option<Refinement<D>>,
}

/// Reference scales after defaults are applied.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReferenceScales {
    /// Reference velocity (m/s).
    pub velocity_m_per_s: f64,
    /// Reference length (m).
    pub length_m: f64,
    /// Reference area (m²; m per unit depth in 2D).
    pub area: f64,
    /// Start of the averaging window (s).
    pub average_from_s: f64,
    /// Reynolds number `U L / ν`.
    pub reynolds_number: f64,
}

impl<const D: usize> Problem<D> {
    /// Builds the simulation (at rest, or with the uniform initial velocity); the flow crate checks
    /// the settings and that every body lies inside the domain.
    pub fn simulation(&self) -> Result<flow::Simulation<D>, FlowError> {
        let bodies: Vec<Box<dyn Body<D>>> = self
            .bodies
            .iter()
            .map(|b| Box::new(*b) as Box<dyn Body<D>>)
            .collect();
        let moving = self.bodies.iter().any(|b| b.motion.is_moving());
        let hierarchy = match &self.refinement {
            Some(r) => Hierarchy::around(self.grid.clone(), r.levels, r.low, r.high, r.band)?,
            None => Hierarchy::new(self.grid.clone(), &[])?,
        };
        let mut sim = flow::Simulation::refined(
            hierarchy,
            self.boundaries.clone(),
            self.settings.clone(),
            bodies,
            moving,
        )?;
        if self.initial.iter().any(|&v| v != 0.0) {
            let v = self.initial;
            sim.set_velocity(|a, _| v[a]);
        }
        Ok(sim)
    }
}

impl Case {
    /// Reads and validates a case file; the error is one line naming the field.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Read {
            path: path.to_path_buf(),
            what: "case",
            error,
        })?;
        Self::parse(&text).map_err(|e| e.in_file(path))
    }

    /// Parses and validates case text.
    pub fn parse(text: &str) -> Result<Self> {
        let case: Case = deserialize(text)?;
        case.validate()?;
        Ok(case)
    }

    /// Checks everything short of building the simulation (which checks the numerics' ranges and
    /// that bodies lie inside the domain; see [`Problem::simulation`]).
    fn validate(&self) -> Result<(), FlowError> {
        match self.dimension {
            2 => self.problem::<2>().map(drop),
            3 => self.problem::<3>().map(drop),
            d => Err(FlowError::invalid("dimension", "2 or 3", d as f64)),
        }
    }

    /// SHA-256 of the physical problem (dimension, fluid, grid, boundaries, bodies, initial
    /// condition), as hex; end time, numerics, outputs and reference scales may change between
    /// resumes of one run.
    pub fn hash(&self) -> String {
        let physics = Physics {
            dimension: self.dimension,
            fluid: &self.fluid,
            grid: &self.grid,
            boundaries: &self.boundaries,
            bodies: &self.bodies,
            initial: &self.initial,
            refinement: &self.refinement,
        };
        let json = serde_json::to_vec(&physics).unwrap_or_default();
        Sha256::digest(json)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// The case in the solver's types for dimension `D` (which must equal `self.dimension`).
    pub fn problem<const D: usize>(&self) -> Result<Problem<D>, FlowError> {
        positive("end_time", "an end time > 0 s", self.end_time)?;
        let fluid = &self.fluid;
        let grid = self.grid_of::<D>()?;
        let boundaries = self.boundaries_of::<D>()?;
        let mut bodies = Vec::new();
        for (k, b) in self.bodies.iter().enumerate() {
            bodies.push(body_of::<D>(b, &format!("bodies[{k}]"))?);
        }
        let initial = match self.initial.kind {
            InitialKind::Rest => {
                unused("initial.velocity", self.initial.velocity.is_some(), "rest")?;
                [0.0; D]
            }
            InitialKind::Uniform => vector::<D>("initial.velocity", &self.initial.velocity)?,
        };
        let reference = self.reference_of::<D>()?;
        let n = &self.numerics;
        let speed = n.velocity_scale.unwrap_or_else(|| {
            let mut u = boundaries.inflow_speed().max(norm(&initial));
            for b in &bodies {
                u = u.max(motion_speed(&b.motion, self.end_time));
            }
            reference.map_or(u, |r| u.max(r.velocity_m_per_s))
        });
        if !(speed.is_finite() && speed > 0.0) {
            return Err(match n.velocity_scale {
                Some(v) => {
                    FlowError::invalid("numerics.velocity_scale", "a velocity scale > 0 m/s", v)
                }
                None => FlowError::invalid_text(
                    "numerics.velocity_scale",
                    "a velocity scale > 0 m/s when nothing in the case moves",
                    "missing",
                ),
            });
        }
        let refinement = self.refinement_of::<D>(&bodies)?;
        let finest = grid.h / (1u64 << refinement.map_or(0, |r| r.levels)) as f64;
        let mut settings = FlowSettings::new(fluid.viscosity, speed, finest);
        settings.density = fluid.density;
        settings.cfl = n.cfl.unwrap_or(settings.cfl);
        settings.viscous_limit = n.viscous_limit.unwrap_or(settings.viscous_limit);
        settings.dt_max = n.dt_max.unwrap_or(settings.dt_max);
        settings.pressure_tolerance = n.pressure_tolerance.unwrap_or(settings.pressure_tolerance);
        settings.kernel_width = n.kernel_width.unwrap_or(settings.kernel_width);
        if let Some(p) = n.pressure_unconverged {
            settings.on_unconverged = p.into();
        }
        if let Some(i) = self.output.field_interval {
            positive("output.field_interval", "an interval > 0 s", i)?;
        }
        if self.output.checkpoint_interval == Some(0) {
            return Err(FlowError::invalid(
                "output.checkpoint_interval",
                "at least 1 step",
                0.0,
            ));
        }
        Ok(Problem {
            grid,
            boundaries,
            settings,
            bodies,
            initial,
            end_time: self.end_time,
            field_interval: self.output.field_interval,
            checkpoint_interval: self.output.checkpoint_interval,
            reference,
            refinement,
        })
    }

    /// The refinement in positions: its region given, or the bounds of the bodies over the run
    /// (sampled at 256 instants of their prescribed motion).
    fn refinement_of<const D: usize>(
        &self,
        bodies: &[Ball<D>],
    ) -> Result<Option<Refinement<D>>, FlowError> {
        let Some(r) = &self.refinement else {
            return Ok(None);
        };
        if !(1..=6).contains(&r.levels) {
            return Err(FlowError::invalid(
                "refinement.levels",
                "1 to 6 refined levels",
                r.levels as f64,
            ));
        }
        let band = r.band.unwrap_or(8);
        // A body is kept clear of the finest box's sides by the kernel width and two cells.
        let kernel = self
            .numerics
            .kernel_width
            .unwrap_or(flow::simulation::KERNEL_WIDTH);
        let least = kernel.ceil().max(0.0) as usize + 2;
        if band < least {
            return Err(FlowError::invalid_text(
                "refinement.band",
                &format!("at least {least} cells (the blending kernel's width and two cells)"),
                band.to_string(),
            ));
        }
        let (low, high) = match (&r.region_low, &r.region_high) {
            (Some(_), Some(_)) => {
                let low = vector::<D>("refinement.region_low", &r.region_low)?;
                let high = vector::<D>("refinement.region_high", &r.region_high)?;
                if let Some(d) = (0..D)
                    .find(|&d| high[d].partial_cmp(&low[d]) != Some(std::cmp::Ordering::Greater))
                {
                    return Err(FlowError::invalid_text(
                        "refinement.region_high",
                        "a corner above refinement.region_low in every direction",
                        format!("{} ≤ {} along {}", high[d], low[d], AXIS[d]),
                    ));
                }
                (low, high)
            }
            (None, None) => {
                if bodies.is_empty() {
                    return Err(FlowError::invalid_text(
                        "refinement.region_low",
                        "a region (region_low and region_high) when the case has no bodies",
                        "missing",
                    ));
                }
                let (mut low, mut high) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
                for b in bodies {
                    for k in 0..=256 {
                        let (lo, hi) = b.bounds(self.end_time * k as f64 / 256.0);
                        for d in 0..D {
                            low[d] = low[d].min(lo[d]);
                            high[d] = high[d].max(hi[d]);
                        }
                    }
                }
                (low, high)
            }
            (Some(_), None) => {
                return Err(FlowError::invalid_text(
                    "refinement.region_high",
                    "given with refinement.region_low",
                    "missing",
                ));
            }
            (None, Some(_)) => {
                return Err(FlowError::invalid_text(
                    "refinement.region_low",
                    "given with refinement.region_high",
                    "missing",
                ));
            }
        };
        let refinement = Refinement {
            levels: r.levels,
            band,
            low,
            high,
        };
        Hierarchy::around(self.grid_of::<D>()?, r.levels, low, high, band)?;
        Ok(Some(refinement))
    }

    fn grid_of<const D: usize>(&self) -> Result<Grid<D>, FlowError> {
        let g = &self.grid;
        if g.cells.len() != D {
            return Err(length_error("grid.cells", D, g.cells.len()));
        }
        let cells: [usize; D] = std::array::from_fn(|d| g.cells[d]);
        let h = match (g.cell_size, &g.extent) {
            (Some(h), None) => positive("grid.cell_size", "a cell size > 0 m", h)?,
            (None, Some(_)) => {
                let extent = vector::<D>("grid.extent", &g.extent)?;
                for (d, &e) in extent.iter().enumerate() {
                    positive(&format!("grid.extent[{d}]"), "an extent > 0 m", e)?;
                }
                let h = extent[0] / cells[0].max(1) as f64;
                for d in 1..D {
                    let hd = extent[d] / cells[d].max(1) as f64;
                    if (hd - h).abs() > 1e-9 * h {
                        return Err(FlowError::invalid_text(
                            "grid.extent",
                            "cubic cells: extent / cells the same in every direction",
                            format!("{extent:?} over {cells:?}"),
                        ));
                    }
                }
                h
            }
            (Some(_), Some(_)) => {
                return Err(FlowError::invalid_text(
                    "grid.cell_size",
                    "either grid.cell_size or grid.extent, not both",
                    "both given",
                ));
            }
            (None, None) => {
                return Err(FlowError::invalid_text(
                    "grid.cell_size",
                    "grid.cell_size or grid.extent",
                    "missing",
                ));
            }
        };
        let origin = match &g.origin {
            Some(_) => vector::<D>("grid.origin", &g.origin)?,
            None => [0.0; D],
        };
        Grid::new(cells, h, origin)
    }

    fn boundaries_of<const D: usize>(&self) -> Result<Boundaries<D>, FlowError> {
        let b = &self.boundaries;
        let all = [
            Some(&b.x_low),
            Some(&b.x_high),
            Some(&b.y_low),
            Some(&b.y_high),
            b.z_low.as_ref(),
            b.z_high.as_ref(),
        ];
        let mut sides = [[Side::Periodic; 2]; D];
        for (k, spec) in all.iter().enumerate() {
            let (d, s) = (k / 2, k % 2);
            let name = format!("boundaries.{}_{}", AXIS[d], ["low", "high"][s]);
            match (spec, d < D) {
                (Some(spec), true) => sides[d][s] = side_of::<D>(spec, &name)?,
                (None, true) => {
                    return Err(FlowError::invalid_text(
                        &name,
                        "a side in a 3D case",
                        "missing",
                    ));
                }
                (Some(_), false) => {
                    return Err(FlowError::invalid_text(
                        &name,
                        "no z sides in a 2D case",
                        "given",
                    ));
                }
                (None, false) => {}
            }
        }
        let boundaries = Boundaries { sides };
        boundaries.validate()?;
        Ok(boundaries)
    }

    fn reference_of<const D: usize>(&self) -> Result<Option<ReferenceScales>, FlowError> {
        let Some(r) = &self.reference else {
            return Ok(None);
        };
        let velocity = positive("reference.velocity", "a velocity > 0 m/s", r.velocity)?;
        let length = positive("reference.length", "a length > 0 m", r.length)?;
        let area = match (D, r.area) {
            (2, Some(_)) => {
                return Err(FlowError::invalid_text(
                    "reference.area",
                    "no area in 2D (reference.length is the area per unit depth)",
                    "given",
                ));
            }
            (2, None) => length,
            (_, Some(a)) => positive("reference.area", "an area > 0 m²", a)?,
            (_, None) => std::f64::consts::PI * length * length / 4.0,
        };
        let average_from = r.average_from.unwrap_or(0.5 * self.end_time);
        if !(average_from.is_finite() && (0.0..self.end_time).contains(&average_from)) {
            return Err(FlowError::invalid(
                "reference.average_from",
                "a time in [0, end_time) s",
                average_from,
            ));
        }
        Ok(Some(ReferenceScales {
            velocity_m_per_s: velocity,
            length_m: length,
            area,
            average_from_s: average_from,
            reynolds_number: velocity * length / self.fluid.viscosity,
        }))
    }
}

/// The flow-crate side for one side spec.
fn side_of<const D: usize>(spec: &SideSpec, name: &str) -> Result<Side<D>, FlowError> {
    let kind = spec.kind;
    let label = serde_json::to_string(&kind).unwrap_or_default();
    let needs_velocity = kind == SideKind::Inflow;
    let needs_peak = kind == SideKind::ParabolicInflow;
    unused(
        &format!("{name}.velocity"),
        spec.velocity.is_some() && !needs_velocity,
        &label,
    )?;
    unused(
        &format!("{name}.peak"),
        spec.peak.is_some() && !needs_peak,
        &label,
    )?;
    Ok(match kind {
        SideKind::Periodic => Side::Periodic,
        SideKind::NoSlip => Side::NoSlip,
        SideKind::Slip => Side::Slip,
        SideKind::Outflow => Side::Outflow,
        SideKind::Inflow => Side::Inflow(Inflow::Uniform {
            velocity: vector::<D>(&format!("{name}.velocity"), &spec.velocity)?,
        }),
        SideKind::ParabolicInflow => {
            let field = format!("{name}.peak");
            let peak = spec
                .peak
                .ok_or_else(|| FlowError::invalid_text(&field, "a speed in m/s", "missing"))?;
            Side::Inflow(Inflow::Parabolic {
                peak: positive(&field, "a speed > 0 m/s", peak)?,
            })
        }
    })
}

/// The ball for one body spec.
fn body_of<const D: usize>(b: &BodySpec, name: &str) -> Result<Ball<D>, FlowError> {
    let shape = if D == 2 { Shape::Circle } else { Shape::Sphere };
    if b.shape != shape {
        let want = serde_json::to_string(&shape).unwrap_or_default();
        let got = serde_json::to_string(&b.shape).unwrap_or_default();
        return Err(FlowError::invalid_text(
            &format!("{name}.shape"),
            &format!("{want} in a {D}D case"),
            got,
        ));
    }
    let centre = vector::<D>(&format!("{name}.centre"), &Some(b.centre.clone()))?;
    let radius = positive(&format!("{name}.radius"), "a radius > 0 m", b.radius)?;
    let m = &b.motion;
    let field = |f: &str| format!("{name}.motion.{f}");
    let label = serde_json::to_string(&m.kind).unwrap_or_default();
    let uses = |f: &str| match m.kind {
        MotionKind::Fixed => false,
        MotionKind::Uniform => f == "velocity",
        MotionKind::Accelerating => f == "acceleration",
        MotionKind::Oscillating => f == "amplitude" || f == "frequency",
    };
    for (f, given) in [
        ("velocity", m.velocity.is_some()),
        ("acceleration", m.acceleration.is_some()),
        ("amplitude", m.amplitude.is_some()),
        ("frequency", m.frequency.is_some()),
    ] {
        unused(&field(f), given && !uses(f), &label)?;
    }
    let motion = match m.kind {
        MotionKind::Fixed => Translation::Fixed,
        MotionKind::Uniform => Translation::Uniform {
            velocity: vector::<D>(&field("velocity"), &m.velocity)?,
        },
        MotionKind::Accelerating => Translation::Accelerating {
            acceleration: vector::<D>(&field("acceleration"), &m.acceleration)?,
        },
        MotionKind::Oscillating => Translation::Oscillating {
            amplitude: vector::<D>(&field("amplitude"), &m.amplitude)?,
            frequency: positive(
                &field("frequency"),
                "a frequency > 0 Hz",
                m.frequency.ok_or_else(|| {
                    FlowError::invalid_text(&field("frequency"), "a frequency in Hz", "missing")
                })?,
            )?,
        },
    };
    Ok(Ball {
        centre,
        radius,
        motion,
    })
}

/// The largest speed a motion reaches before `end` (m/s).
fn motion_speed<const D: usize>(m: &Translation<D>, end: f64) -> f64 {
    match *m {
        Translation::Fixed => 0.0,
        Translation::Uniform { velocity } => norm(&velocity),
        Translation::Accelerating { acceleration } => norm(&acceleration) * end,
        Translation::Oscillating {
            amplitude,
            frequency,
        } => norm(&amplitude) * 2.0 * std::f64::consts::PI * frequency,
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `v` if it is finite and positive, otherwise the error for `field`.
fn positive(field: &str, allowed: &str, v: f64) -> Result<f64, FlowError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FlowError::invalid(field, allowed, v))
    }
}

/// An error if `field` is given although the kind `label` does not use it.
fn unused(field: &str, given: bool, label: &str) -> Result<(), FlowError> {
    if given {
        Err(FlowError::invalid_text(
            field,
            &format!("nothing here for type {label}"),
            "given",
        ))
    } else {
        Ok(())
    }
}

/// A required vector of `D` finite components.
fn vector<const D: usize>(field: &str, v: &Option<Vec<f64>>) -> Result<[f64; D], FlowError> {
    let v = v.as_ref().ok_or_else(|| {
        FlowError::invalid_text(field, &format!("a vector of {D} numbers"), "missing")
    })?;
    if v.len() != D {
        return Err(length_error(field, D, v.len()));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(FlowError::invalid(field, "finite numbers", *x));
    }
    Ok(std::array::from_fn(|d| v[d]))
}

fn length_error(field: &str, want: usize, got: usize) -> FlowError {
    FlowError::invalid_text(
        field,
        &format!("{want} entries, one per direction"),
        format!("{got} entries"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
dimension = 2
end_time = 1.0
[fluid]
density = 1000.0
viscosity = 1e-3
[grid]
cells = [32, 16]
cell_size = 0.1
[boundaries]
x_low = { type = "inflow", velocity = [1.0, 0.0] }
x_high = { type = "outflow" }
y_low = { type = "slip" }
y_high = { type = "slip" }
[[bodies]]
shape = "circle"
centre = [1.0, 0.8]
radius = 0.25
"#;

    /// The error for `GOOD` with `from` replaced by `to`, from parsing or building the simulation.
    fn error(from: &str, to: &str) -> String {
        assert!(GOOD.contains(from), "{from}");
        let case = match Case::parse(&GOOD.replacen(from, to, 1)) {
            Ok(case) => case,
            Err(e) => return e.to_string(),
        };
        let built = match case.dimension {
            2 => case.problem::<2>().and_then(|p| p.simulation()).map(drop),
            _ => case.problem::<3>().and_then(|p| p.simulation()).map(drop),
        };
        match built {
            Ok(()) => panic!("accepted {to}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_good_case_parses_and_hashes_its_physics_only() {
        let case = Case::parse(GOOD).unwrap();
        let p = case.problem::<2>().unwrap();
        assert_eq!(p.grid.n, [32, 16]);
        assert_eq!(p.settings.velocity_scale, 1.0);
        let longer = Case::parse(&GOOD.replace("end_time = 1.0", "end_time = 2.0")).unwrap();
        assert_eq!(case.hash(), longer.hash());
        let other = Case::parse(&GOOD.replace("radius = 0.25", "radius = 0.3")).unwrap();
        assert_ne!(case.hash(), other.hash());
    }

    #[test]
    fn every_error_is_one_line_that_names_its_field() {
        let cases = [
            (
                "viscosity = 1e-3",
                "viscosity = -1",
                "fluid.viscosity: -1 is not allowed; expected a viscosity ≥ 0",
            ),
            ("density = 1000.0", "density = 0.0", "fluid.density:"),
            (
                "viscosity = 1e-3",
                "viscosity = 1e-3\ncolour = 3",
                "fluid.colour: unknown key",
            ),
            ("density = 1000.0\n", "", "fluid.density: missing"),
            (
                "end_time = 1.0",
                "end_time = -2.0",
                "end_time: -2 is not allowed",
            ),
            ("end_time = 1.0", "", "end_time: missing"),
            (
                "dimension = 2",
                "dimension = 4",
                "dimension: 4 is not allowed",
            ),
            (
                "dimension = 2",
                "dimension = \"two\"",
                "dimension: invalid type",
            ),
            (
                "cells = [32, 16]",
                "cells = [32]",
                "grid.cells: 1 entries is not allowed",
            ),
            (
                "cells = [32, 16]",
                "cells = [32, 2]",
                "grid.cells: 2 is not allowed",
            ),
            ("cells = [32, 16]", "cells = [32, -16]", "grid.cells[1]:"),
            (
                "cell_size = 0.1",
                "extent = [3.2, 2.0]",
                "grid.extent: [3.2, 2.0] over [32, 16] is not allowed; expected cubic cells",
            ),
            ("cell_size = 0.1", "", "grid.cell_size: missing"),
            (
                "{ type = \"slip\" }",
                "{ type = \"sticky\" }",
                "boundaries.y_low.type: unknown variant `sticky`",
            ),
            (
                "x_high = { type = \"outflow\" }",
                "x_high = { type = \"periodic\" }",
                "boundaries.x:",
            ),
            (
                "velocity = [1.0, 0.0] }",
                "velocity = [1.0] }",
                "boundaries.x_low.velocity: 1 entries",
            ),
            (
                "{ type = \"inflow\", velocity = [1.0, 0.0] }",
                "{ type = \"no_slip\" }",
                "boundaries.x_high: outflow without inflow is not allowed",
            ),
            (
                "y_high = { type = \"slip\" }",
                "y_high = { type = \"slip\" }\nz_low = { type = \"slip\" }",
                "boundaries.z_low: given is not allowed",
            ),
            (
                "{ type = \"slip\" }",
                "{ type = \"slip\", peak = 2.0 }",
                "boundaries.y_low.peak: given is not allowed",
            ),
            ("radius = 0.25", "radius = -0.25", "bodies[0].radius:"),
            (
                "centre = [1.0, 0.8]",
                "centre = [0.1, 0.8]",
                "bodies[0]: at step 0, t = 0.000000e0, its extent",
            ),
            (
                "shape = \"circle\"",
                "shape = \"sphere\"",
                "bodies[0].shape: \"sphere\" is not allowed; expected \"circle\" in a 2D case",
            ),
            (
                "radius = 0.25",
                "radius = 0.25\nmotion = { type = \"oscillating\", amplitude = [0.1, 0.0] }",
                "bodies[0].motion.frequency: missing",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[numerics]\ncfl = 1.5",
                "numerics.cfl: 1.5 is not allowed",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[numerics]\nkernel_width = 9.0",
                "numerics.kernel_width:",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[output]\ncheckpoint_interval = 0",
                "output.checkpoint_interval:",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[output]\nfield_interval = -1.0",
                "output.field_interval:",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[reference]\nvelocity = 1.0\nlength = 0.5\narea = 1.0",
                "reference.area:",
            ),
            (
                "end_time = 1.0",
                "end_time = 1.0\n[initial]\ntype = \"uniform\"",
                "initial.velocity: missing",
            ),
            ("end_time = 1.0", "end_time = [", "line"),
        ];
        let mut wrong = Vec::new();
        for (from, to, want) in cases {
            let e = error(from, to);
            let named = e.starts_with(want) || (want == "line" && e.contains(" (line "));
            if !named || e.contains('\n') {
                wrong.push(format!("{to:?}: got {e:?}, want {want:?}"));
            }
        }
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }

    #[test]
    fn nothing_moving_needs_a_velocity_scale() {
        let still = GOOD
            .replace(
                "{ type = \"inflow\", velocity = [1.0, 0.0] }",
                "{ type = \"no_slip\" }",
            )
            .replace("{ type = \"outflow\" }", "{ type = \"no_slip\" }");
        let e = Case::parse(&still).err().unwrap().to_string();
        assert!(e.starts_with("numerics.velocity_scale: missing"), "{e}");
        let scaled = still.replace(
            "end_time = 1.0",
            "end_time = 1.0\n[numerics]\nvelocity_scale = 0.5",
        );
        assert!(Case::parse(&scaled).is_ok());
    }
}
